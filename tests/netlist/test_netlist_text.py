"""What reaches a deck: free text only in comments, only the project's models included, and random valid trees
give checked netlists."""

import csv
import math
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT, rewrite_column
from generator import cli
from generator.model import data
from generator.model.model import Model
from generator.model.options import Options
from generator.netlist import assemble
from generator.netlist import circuit
from generator.netlist import text as netlist
from simulators import require_ngspice


EXAMPLES = 40  # per property: fixed budget so the suite stays fast (docs/input-checks.md)


HOSTILE = ['x\n.control\nshell touch {marker}\n.endc', '.include /etc/passwd', 'a"b\'c;d', 'ünïcødé ✓ \u202e',
           '\r\n* fake\n.tran 1 1', 'x\x7fy\x1b[31m']




@pytest.mark.simulator
def test_free_text_reaches_the_deck_only_as_comments_and_runs_nothing(data_copy, tmp_path):
    require_ngspice()
    marker = tmp_path / "pwned"
    texts = [h.format(marker=marker) for h in HOSTILE]
    for name in ("vessels.csv", "topology.csv", "blocks.csv", "valve_sets.csv", "ventricle_sources.csv",
                 "model.csv", "blood.csv"):
        rewrite_column(data_copy / name, "source", texts)
    ds = data.load(data_copy)
    clean = netlist.write(assemble.build(Model(data.load()))[0])
    c, _ = assemble.build(Model(ds))
    circuit.check(c)
    deck = netlist.write(c)
    # the deck has exactly the cards of the clean model: only comment lines differ
    strip = lambda text: [l for l in text.splitlines() if not l.startswith("*")]
    assert strip(deck) == strip(clean)
    for line in deck.splitlines():
        assert "\r" not in line and "\x00" not in line and "\x1b" not in line
        assert all(32 <= ord(ch) < 127 for ch in line), line
    cards = [l for l in deck.splitlines() if l.startswith(".")]
    assert [c.split()[0] for c in cards] == [".include", ".options", ".ic", ".tran", ".end"]
    (tmp_path / "deck.cir").write_text(deck.replace("../models/diodes.lib", str(ROOT / "models" / "diodes.lib")))
    proc = subprocess.run(["ngspice", "-b", "-r", "out.raw", "deck.cir"], cwd=tmp_path, capture_output=True,
                          text=True, timeout=120)
    assert proc.returncode == 0
    assert not marker.exists()


NAMES = [f"v{i}" for i in range(8)]


@st.composite
def trees(draw):
    n = draw(st.integers(2, 8))
    parents = [None] + [draw(st.integers(0, i - 1)) for i in range(1, n)]
    rows = []
    for i in range(n):
        area = draw(st.floats(0.01, 10.0))
        rows.append(dict(area=area, length=draw(st.floats(0.5, 50.0)), thickness=draw(st.floats(0.01, 0.3)),
                         modulus=draw(st.floats(0.1, 5.0)), parent=parents[i]))
    return rows


def write_tree(folder: Path, rows) -> None:
    names = ["asc_aorta"] + NAMES[1:len(rows)]
    v = ["vessel,table1_row,paper_name,area_cm2,length_cm,thickness_cm,radius_cm,youngs_modulus_mpa,"
         "paper_r_kohm,paper_c_uf,paper_l_uh,source"]
    t = ["vessel,parent,properties_of,source"]
    for i, r in enumerate(rows):
        radius = math.sqrt(r["area"] / math.pi)
        v.append(f"{names[i]},,,{r['area']!r},{r['length']!r},{r['thickness']!r},{radius!r},{r['modulus']!r},,,,random")
        parent = "" if r["parent"] is None else names[r["parent"]]
        t.append(f"{names[i]},{parent},{names[i]},random")
    (folder / "vessels.csv").write_text("\n".join(v) + "\n")
    (folder / "topology.csv").write_text("\n".join(t) + "\n")


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(rows=trees(), n=st.integers(1, 3))
def test_random_valid_trees_give_checked_netlists(tmp_path_factory, rows, n):
    folder = tmp_path_factory.mktemp("tree")
    for f in data.DATA_DIR.glob("*.csv"):
        shutil.copy(f, folder)
    write_tree(folder, rows)
    ds = data.load(folder)
    c, _ = assemble.build(Model(ds, Options(compartments=n)))
    circuit.check(c)
    kinds = [e.kind for e in c.elements()]
    k = len(rows)
    # R, L, C per vessel compartment, plus the periphery, heart and the pi-section C (as in test_netlist)
    assert kinds.count("R") == k * n + 9 and kinds.count("L") == k * n + 3 and kinds.count("C") == k * n + 13
    assert netlist.write(c).endswith(".end\n")


def test_netlist_includes_only_the_project_models(tmp_path):
    deep = tmp_path / "a" / "b" / "c" / "deck.cir"
    assert cli.main(["generate", "-o", str(deep)]) == 0
    includes = re.findall(r"^\.include (\S+)$", deep.read_text(), flags=re.M)
    assert len(includes) == 1
    assert (deep.parent / includes[0]).resolve() == (ROOT / "models" / "diodes.lib").resolve()
