"""Hostile and malformed inputs: no injection into the netlist, our own clear errors for
every corruption (property-based, fixed example budget), limits, concurrent runs."""

import csv
import io
import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from generator.netlist import assemble
from generator.netlist import circuit
from generator import cli
from generator.netlist import compartments
from generator.model import data
from generator.netlist import text as netlist
from generator.errors import InputError
from generator.model.model import Model
from generator.model.options import Experiment, Options
from simulators import require_ngspice

EXAMPLES = 40  # per property: fixed budget so the suite stays fast (docs/input-checks.md)
HOSTILE = ['x\n.control\nshell touch {marker}\n.endc', '.include /etc/passwd', 'a"b\'c;d', 'ünïcødé ✓ \u202e',
           '\r\n* fake\n.tran 1 1', 'x\x7fy\x1b[31m']


def rewrite(path: Path, column: str, values) -> None:
    rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    for i, row in enumerate(rows):
        row[column] = values[i % len(values)]
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    path.write_text(out.getvalue(), encoding="utf-8")


@pytest.mark.simulator
def test_hostile_free_text_reaches_comments_only_and_ngspice_runs_nothing_extra(data_copy, tmp_path):
    require_ngspice()
    marker = tmp_path / "pwned"
    texts = [h.format(marker=marker) for h in HOSTILE]
    for name in ("vessels.csv", "topology.csv", "blocks.csv", "valve_sets.csv", "ventricle_sources.csv",
                 "model.csv", "blood.csv"):
        rewrite(data_copy / name, "source", texts)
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


def test_nul_bytes_are_refused(data_copy):
    rewrite(data_copy / "blocks.csv", "source", ["a\x00b"])
    with pytest.raises(InputError, match=r"blocks.csv: contains NUL bytes: not a text CSV file"):
        data.load(data_copy)


@pytest.mark.parametrize("name", ["a\n.control", "shell", "r;rm", "X_UPPER", "é", ".include", "1abc", "a" * 41])
def test_hostile_names_are_refused(data_copy, name):
    text = (data_copy / "topology.csv").read_text()
    (data_copy / "topology.csv").write_text(text.replace("coeliac,thoracic_aorta,coeliac,",
                                                         f'"{name}",thoracic_aorta,coeliac,'))
    if name == "shell":  # a valid identifier: accepted as a name, harmless as a node name
        ds = data.load(data_copy)
        assert "shell" in [v.name for v in ds.vessels]
        return
    with pytest.raises(InputError, match="not a valid name"):
        data.load(data_copy)


# --- property-based ------------------------------------------------------------------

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


CORRUPTIONS = ("blank", "text", "nan", "inf", "-0", "huge", "tiny", "rename", "duplicate", "truncate",
               "latin1", "empty")
FILES = ("vessels.csv", "topology.csv", "blocks.csv", "model.csv", "ventricle_sources.csv", "valve_sets.csv",
         "blood.csv")


def corrupt(path: Path, how: str, row: int, col: int) -> tuple[str, dict]:
    """Corrupt one file; returns the header name of the column touched and the row's cells."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    records = list(csv.reader(io.StringIO(text)))
    r = 1 + row % (len(records) - 1)
    c = col % len(records[0])
    touched = (records[0][c], dict(zip(records[0], records[r])))
    if how in ("blank", "text", "nan", "inf", "-0", "huge", "tiny"):
        records[r][c] = {"blank": "", "text": "abc", "nan": "nan", "inf": "inf", "-0": "-0", "huge": "1e308",
                         "tiny": "1e-300"}[how]
    elif how == "rename":
        records[0][c] = records[0][c] + "x"
    elif how == "duplicate":
        records.insert(r, list(records[r]))
    if how in ("truncate", "latin1", "empty"):
        raw = {"truncate": text[: len(text) // 2].encode(), "latin1": text.replace("a", "\u00e9").encode("latin-1"),
               "empty": b""}[how]
        path.write_bytes(raw)
        return touched
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows(records)
    path.write_text(out.getvalue(), encoding="utf-8")
    assert lines  # the file was not empty to start with
    return touched


SCHEMAS = {"vessels.csv": data.VESSEL_COLUMNS, "topology.csv": data.TOPOLOGY_COLUMNS, "blocks.csv": data.BLOCK_COLUMNS,
           "model.csv": data.PARAMETER_COLUMNS, "blood.csv": data.PARAMETER_COLUMNS,
           "ventricle_sources.csv": data.BEAT_COLUMNS, "valve_sets.csv": data.VALVE_COLUMNS}
VALUES = {"-0": -0.0, "huge": 1e308, "tiny": 1e-300}


def may_be_accepted(file: str, how: str, column: str, row: dict) -> bool:
    """Whether a loader may accept this corruption at all: an independent reading of the
    documented schema (docs/input-checks.md), not of the loader's code."""
    col = {c.name: c for c in SCHEMAS[file]}.get(column)
    if how == "truncate":
        # the tree lists parents before children, so a topology cut after any row is a smaller
        # valid tree; any other file cut in half loses rows the others need
        return file == "topology.csv"
    if col is None or how in ("latin1", "empty", "duplicate"):
        return False
    if how == "rename":
        return not col.required  # an optional column renamed is ignored (issue 13 refuses that)
    if how == "blank":
        return col.blank_ok
    if col.kind == "str":
        return True  # any text is a valid name or source cell (names are checked against the others)
    if how in ("text", "nan", "inf"):
        return False
    value = VALUES[how]
    if file in ("model.csv", "blood.csv") and column == "value":
        known = {**data.MODEL_PARAMETERS, **data.BLOOD_PARAMETERS}.get(row.get("parameter", ""))
        return known is not None and known[1] <= value <= known[2]
    low_ok = col.minimum is None or value > col.minimum or (value == col.minimum and col.minimum_inclusive)
    return low_ok and (col.maximum is None or value <= col.maximum)


@settings(max_examples=EXAMPLES * 3, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(file=st.sampled_from(FILES), how=st.sampled_from(CORRUPTIONS), row=st.integers(0, 100),
       col=st.integers(0, 20))
def test_corrupted_files_give_our_error_and_no_output(tmp_path_factory, file, how, row, col):
    folder = tmp_path_factory.mktemp("bad")
    for f in data.DATA_DIR.glob("*.csv"):
        shutil.copy(f, folder)
    column, cells = corrupt(folder / file, how, row, col)
    out = folder / "out" / "deck.cir"
    stderr = io.StringIO()
    old, sys.stderr = sys.stderr, stderr
    try:
        code = cli.main(["generate", "--data", str(folder), "-o", str(out)])  # never raises
    finally:
        sys.stderr = old
    if code == 0:  # some corruptions leave a valid file (a source cell edited, a huge but finite R)
        assert may_be_accepted(file, how, column, cells), f"{file}: {how} in column {column!r} was accepted"
        assert out.exists() and out.read_text().endswith(".end\n")
        return
    assert code == 2
    assert stderr.getvalue().startswith("hemospice: error:")
    assert not out.exists()
    if (folder / "out").exists():  # nothing half-written beside it either
        assert not list((folder / "out").iterdir())


# --- limits ----------------------------------------------------------------------------

@pytest.mark.parametrize("argv,message", [
    (["generate", "--compartments", "1000000"], "compartment count out of range (value '1000000'); allowed: 1 to 1000"),
    (["generate", "--beats", "100000"], "beats out of range (value '100000'); allowed: 1 to 10000"),
    (["generate", "--steps-per-beat", "1000000"], "time step below the limit"),
    (["simulate", "--compartments-for", "r_femoral=0"], "compartment count out of range (value '0')"),
])
def test_absurd_sizes_refused_before_running(argv, message, tmp_path, capsys):
    out = tmp_path / "x"
    assert cli.main(argv + (["-o", str(out)] if argv[0] == "generate" else ["--results", str(out)])) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "generator/" in err  # says where the limit is set, so it can be changed
    assert not out.exists()


@pytest.mark.parametrize("hz", ["0", "50"])
def test_heart_rate_limits(data_copy, hz):
    text = (data_copy / "model.csv").read_text()
    (data_copy / "model.csv").write_text(text.replace("heart_rate,1.219,Hz", f"heart_rate,{hz},Hz"))
    with pytest.raises(InputError, match=rf"'heart_rate' out of range \(value '{hz}' Hz\); allowed: 0.2 to 5 Hz"):
        data.load(data_copy)


# --- results are never lost --------------------------------------------------------

@pytest.mark.simulator
def test_two_runs_into_one_folder_do_not_interleave(tmp_path):
    require_ngspice()
    out = tmp_path / "shared"
    procs = [subprocess.Popen([sys.executable, "-m", "generator", "simulate", "--convention", conv, "--no-figures",
                               "--results", str(out)], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for conv in ("paper", "consistent")]
    for p in procs:
        assert p.wait(timeout=300) == 0, p.stderr.read()
    summary = json.loads((out / "summary.json").read_text())
    deck = (out / "deck.cir").read_text()
    header = (out / "waveforms.csv").read_text().splitlines()[0]
    # every published file comes from the same run: the deck's convention is the summary's
    assert f"({summary['convention']} convention)" in deck.splitlines()[0]
    assert len(list(out.glob(".run-*"))) == 0 and header.startswith("time_s,")
    n_points = len((out / "waveforms.csv").read_text().splitlines()) - 1
    steps = Model.default(convention=summary["convention"]).default_steps_per_beat
    assert n_points >= 2 * steps  # the waveforms of that same run (its own time step)


def test_netlist_includes_only_the_project_models(tmp_path):
    deep = tmp_path / "a" / "b" / "c" / "deck.cir"
    assert cli.main(["generate", "-o", str(deep)]) == 0
    includes = re.findall(r"^\.include (\S+)$", deep.read_text(), flags=re.M)
    assert len(includes) == 1
    assert (deep.parent / includes[0]).resolve() == (ROOT / "models" / "diodes.lib").resolve()
