"""What reaches a deck: free text only in comments, only the project's models included, and random valid trees
give checked netlists."""

import csv
import math
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT, rewrite_column
from generator import cli
from generator.errors import InputError
from generator.model import data
from generator.model.model import Model
from generator.model.options import Options
from generator.netlist import assemble
from generator.netlist import circuit
from generator.netlist import text as netlist
from simulators import gnucap_or_skip, require_ngspice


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
    assert includes == ["diodes.lib"]  # the project's library, copied beside the deck (assemble.deck_files)
    assert (deep.parent / includes[0]).read_bytes() == (ROOT / "models" / "diodes.lib").read_bytes()


# --- .include paths as people have them (spaces, non-ASCII letters) ---------------------------

def test_an_include_path_is_quoted_only_when_it_needs_it():
    # the committed decks' path stays bare (they stay byte-identical: test_committed_netlists_are_fresh)
    assert netlist.include_target("../models/diodes.lib") == "../models/diodes.lib"
    assert netlist.include_target("/opt/hemo-spice_1.0/models/diodes.lib") == "/opt/hemo-spice_1.0/models/diodes.lib"
    assert netlist.include_target("../my models ü/diodes.lib") == '"../my models ü/diodes.lib"'
    assert netlist.include_target("/home/zoë/日本/diodes.lib") == '"/home/zoë/日本/diodes.lib"'
    assert netlist.include_target("/a\tb/(x)=y,z/diodes.lib") == '"/a\tb/(x)=y,z/diodes.lib"'


@pytest.mark.parametrize("path, reason", [
    ('/my "models"/diodes.lib', "a double quote ends the quoted name"),
    ("/a;b/diodes.lib", "read ';' as the start of a comment"),
    ("/a\\b/diodes.lib", "gnucap reads '\\' inside a quoted name as an escape"),
    ("/my $HOME/diodes.lib", "reads '$' after a space as the start of a comment"),
    ("/a\nb/diodes.lib", "control characters or undecodable bytes (U+000A)"),
    ("/a\udcffb/diodes.lib", "control characters or undecodable bytes (U+DCFF)"),
])
def test_a_path_no_deck_can_name_is_refused_with_the_reason(path, reason, tmp_path, monkeypatch):
    with pytest.raises(InputError) as info:
        netlist.include_target(path)
    msg = str(info.value)
    assert msg.startswith("1 problem in the input:\n  - path of an .include in the deck: a SPICE deck cannot name this path")
    assert reason in msg and repr(path) in msg and "(move the folder, or rename it)" in msg
    # refused before any work: a deck for a folder whose path to the library has the character
    from generator import resources
    lib = tmp_path / "x;y" / "diodes.lib"
    lib.parent.mkdir()
    shutil.copyfile(resources.DIODE_LIBRARY, lib)
    monkeypatch.setattr(resources, "DIODE_LIBRARY", lib)
    with pytest.raises(InputError, match="read ';' as the start of a comment"):
        assemble.include_path(tmp_path / "deck")


FOLDERS = ["my models ü", "日本 語", "a (b)=c,d", "tab\there"]
KNOWN_GNUCAP = re.compile(r"bad parameter (IKF|ISR|NR) ignored|ic: no match")  # as in test_assemble.py


def _deck_beside_a_library_in(folder: str, tmp_path: Path, monkeypatch) -> Path:
    """The default model's one-beat deck in ``tmp_path/deck <folder>/``, its diode library copied
    to ``tmp_path/<folder>/`` (the .include from one to the other has the folder's characters)."""
    from generator import resources
    from generator.model.options import Experiment

    lib = tmp_path / folder / "diodes.lib"
    lib.parent.mkdir()
    shutil.copyfile(resources.DIODE_LIBRARY, lib)
    monkeypatch.setattr(resources, "DIODE_LIBRARY", lib)
    deck = tmp_path / f"deck {folder}" / "deck.cir"
    deck.parent.mkdir()
    deck.write_text(assemble.deck(Model.default(), Experiment(beats=1), deck.parent), encoding="utf-8")
    assert f'.include "../{folder}/diodes.lib"\n' in deck.read_text(encoding="utf-8")
    return deck


@pytest.mark.simulator
@pytest.mark.parametrize("folder", FOLDERS)
def test_ngspice_and_pyspice_read_the_library_from_a_folder_with_spaces_and_non_ascii(folder, tmp_path, monkeypatch):
    from generator.run import engines

    ngspice = require_ngspice()
    deck = _deck_beside_a_library_in(folder, tmp_path, monkeypatch)
    # from another folder: ngspice reads the relative .include against the deck's folder
    proc = subprocess.run([ngspice, "-b", "-r", str(tmp_path / "out.raw"), str(deck)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0 and not re.search(r"error|can't find|could not find", output, re.I), output
    raw = engines.run_cli(deck, tmp_path / "work ü", progress=False)
    assert raw["v(asc_aorta_out)"].max() > 100  # a beat was simulated: the diodes were found
    assert np.allclose(engines.run_pyspice(deck)["v(asc_aorta_out)"], raw["v(asc_aorta_out)"], atol=1e-6)


@pytest.mark.simulator
@pytest.mark.parametrize("folder", FOLDERS)
def test_gnucap_reads_the_library_from_a_folder_with_spaces_and_non_ascii(folder, tmp_path, monkeypatch):
    from generator.run import engines

    gnucap = gnucap_or_skip()
    deck = _deck_beside_a_library_in(folder, tmp_path, monkeypatch)
    # gnucap reads the .include against its working folder: run it from the deck's
    proc = subprocess.run([gnucap, "-b", deck.name], cwd=deck.parent, capture_output=True, text=True, timeout=300)
    complaints = [l for l in (proc.stdout + proc.stderr).splitlines() if "?" in l or "rror" in l or "No such" in l]
    assert [l for l in complaints if not KNOWN_GNUCAP.search(l)] == []
    # the adapter: its relative .include resolved against the deck's folder, its copy in a temporary
    # folder under a TMPDIR with a space and non-ASCII letters (gnucap cuts a -b argument at a space)
    tmpdir = tmp_path / "tmp dir ü"
    tmpdir.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmpdir))
    t, v, log = engines.run_gnucap(deck.read_text(encoding="utf-8"), ["asc_aorta_out"], folder=deck.parent)
    assert "No such file" not in log and v["asc_aorta_out"].max() > 100
