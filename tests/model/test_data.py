"""Loading a data folder (generator/model/data.py and model/tables/): each kind of bad value, tree or name
refused with its file, row, column, value and range; every problem at once."""

import csv
import io
import os
import shutil
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import generator as hs
from conftest import ROOT, edit, load_problems
from generator import cli
from generator.errors import InputError
from generator.model import data


ROW1 = "asc_aorta,1,Ascending Aorta,6.60507,5.5,0.163,1.449987,0.4,"


@pytest.mark.parametrize("column,row", [("area_cm2", "asc_aorta,1,Ascending Aorta,0,5.5,0.163,1.449987,0.4,"),
                                        ("length_cm", "asc_aorta,1,Ascending Aorta,6.60507,-5.5,0.163,1.449987,0.4,"),
                                        ("thickness_cm", "asc_aorta,1,Ascending Aorta,6.60507,5.5,-0,1.449987,0.4,"),
                                        ("youngs_modulus_mpa", "asc_aorta,1,Ascending Aorta,6.60507,5.5,0.163,1.449987,0,")])
def test_zero_or_negative(data_copy, column, row):
    edit(data_copy / "vessels.csv", ROW1, row)
    msg = load_problems(data_copy)
    assert f"row 1, column '{column}': out of range" in msg
    assert ("allowed: a finite number > " in msg or "allowed: a finite number ≥ " in msg) and "and ≤ " in msg


def test_radius_inconsistent_with_area(data_copy):
    edit(data_copy / "vessels.csv", ROW1, "asc_aorta,1,Ascending Aorta,6.60507,5.5,0.163,1.5,0.4,")
    msg = load_problems(data_copy)
    assert ("vessels.csv, row 1, column 'radius_cm': radius inconsistent with the area (value '1.5' cm); "
            "allowed: sqrt(area_cm2/pi) = 1.44999 cm within 1%") in msg


def test_radius_within_one_percent_is_accepted(data_copy):
    # 1.449987 * 1.009 = 1.463037: 0.9 % off
    edit(data_copy / "vessels.csv", ROW1, "asc_aorta,1,Ascending Aorta,6.60507,5.5,0.163,1.463037,0.4,")
    assert len(data.load(data_copy).vessels) == 36


def test_duplicate_vessel_name(data_copy):
    edit(data_copy / "vessels.csv", "brachiocephalic,8,", "asc_aorta,8,")
    msg = load_problems(data_copy)
    assert "vessels.csv, row 8, column 'vessel': duplicate vessel (first at row 1) (value 'asc_aorta')" in msg


def test_unknown_parent_suggests_closest(data_copy):
    edit(data_copy / "topology.csv", "r_radial,r_brachial,", "r_radial,r_brachal,")
    msg = load_problems(data_copy)
    assert ("topology.csv, row 7, column 'parent': unknown parent vessel (did you mean 'r_brachial'?) "
            "(value 'r_brachal'); allowed: a vessel named in this file") in msg


def test_unknown_properties_row(data_copy):
    edit(data_copy / "topology.csv", "l_renal,abdominal_aorta_1,r_renal,", "l_renal,abdominal_aorta_1,r_renl,")
    msg = load_problems(data_copy)
    assert "column 'properties_of': properties_of names no row of" in msg
    assert "(did you mean 'r_renal'?)" in msg


def test_cycle(data_copy):
    edit(data_copy / "topology.csv", "brachiocephalic,asc_aorta,", "brachiocephalic,r_brachial,")
    msg = load_problems(data_copy)
    assert "cycle in the tree: brachiocephalic -> r_brachial -> brachiocephalic" in msg or \
           "cycle in the tree: r_brachial -> brachiocephalic -> r_brachial" in msg


def test_unreachable_vessel(data_copy):
    # a second root: coeliac has no parent
    edit(data_copy / "topology.csv", "coeliac,thoracic_aorta,", "coeliac,,")
    msg = load_problems(data_copy)
    assert ("the tree must have exactly one root (the vessel the aortic valve feeds: an empty parent); found "
            "'asc_aorta', 'coeliac'") in msg


def test_all_problems_listed_at_once(data_copy):
    edit(data_copy / "vessels.csv", ROW1, "asc_aorta,1,Ascending Aorta,x,5.5,0.163,1.449987,-1,")
    edit(data_copy / "topology.csv", "r_radial,r_brachial,", "r_radial,r_brachal,")
    msg = load_problems(data_copy)
    assert msg.startswith("3 problems in the input:")
    assert "'area_cm2': not a number" in msg and "'youngs_modulus_mpa': out of range" in msg
    assert "unknown parent vessel" in msg


def test_parameter_out_of_range_and_unknown(data_copy):
    edit(data_copy / "model.csv", "heart_rate,1.219,Hz", "heart_rate,0,Hz")
    edit(data_copy / "blood.csv", "viscosity,", "viscosty,")
    msg = load_problems(data_copy)
    assert "model.csv, row 1, column 'value': 'heart_rate' out of range (value '0' Hz); allowed: ≥ 0.5 and ≤ 3.5 Hz" in msg
    assert "blood.csv, row 2, column 'parameter': unknown parameter (did you mean 'viscosity'?)" in msg


def test_zero_block_resistance_refused(data_copy):
    edit(data_copy / "blocks.csv", "capillaries,systemic_venous,13.82789598,", "capillaries,systemic_venous,0,")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    assert ("blocks.csv, row 2, column 'r_pa_s_per_ml': block 'capillaries' needs a resistance: it is a series "
            "element of the loop (only the ventricles have none) (value '0.0' Pa s/ml); allowed: > 0") in str(e.value)


EXAMPLES = 40  # per property: fixed budget so the suite stays fast (docs/input-checks.md)


@pytest.mark.parametrize("name", ["a\n.control", "shell", "r;rm", "X_UPPER", "é", ".include", "1abc", "a" * 41])
def test_names_spice_could_misread_are_refused(data_copy, name):
    text = (data_copy / "topology.csv").read_text()
    (data_copy / "topology.csv").write_text(text.replace("coeliac,thoracic_aorta,coeliac,",
                                                         f'"{name}",thoracic_aorta,coeliac,'))
    if name == "shell":  # a valid identifier: accepted as a name, harmless as a node name
        ds = data.load(data_copy)
        assert "shell" in [v.name for v in ds.vessels]
        return
    with pytest.raises(InputError, match="not a valid name"):
        data.load(data_copy)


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
        return known is not None and known.low <= value <= known.high  # both ends inclusive
    low_ok = col.minimum is None or value > col.minimum or (value == col.minimum and col.minimum_inclusive)
    return low_ok and (col.maximum is None or value <= col.maximum)


@settings(max_examples=EXAMPLES * 3, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(file=st.sampled_from(FILES), how=st.sampled_from(CORRUPTIONS), row=st.integers(0, 100),
       col=st.integers(0, 20))
@pytest.mark.slow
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


@pytest.mark.parametrize("hz", ["0", "50", "0.3", "4"])  # 0.3 and 4 Hz were accepted here (0.2-5 Hz), not by the API
def test_heart_rate_limits(data_copy, hz):
    text = (data_copy / "model.csv").read_text()
    (data_copy / "model.csv").write_text(text.replace("heart_rate,1.219,Hz", f"heart_rate,{hz},Hz"))
    with pytest.raises(InputError, match=rf"'heart_rate' out of range \(value '{hz}' Hz\); allowed: ≥ 0.5 and ≤ 3.5 Hz"):
        data.load(data_copy)


def test_heart_rate_has_one_range_for_the_data_and_the_api():
    from generator.model import model, variants
    assert data.MODEL_PARAMETERS["heart_rate"] is model.CHANGE_RANGES["hz"] is variants.HEART_RATE_HZ
    assert variants.PHYSIOLOGICAL.parameters["heart_rate"] is variants.HEART_RATE_HZ
    for m in (model.Model.default(), model.Model.physiological()):  # both named models' own rate lies within it
        assert variants.HEART_RATE_HZ.contains(m.heart_rate_hz)


@pytest.mark.parametrize("name,clash", [("pulm_veins", "pulm_veins"), ("veins", "veins_1"), ("arterioles", "arterioles"),
                                        ("aortic_root", "aortic_root")])
def test_vessel_named_like_the_circuit_is_refused(data_copy, name, clash):
    edit(data_copy / "topology.csv", "r_radial,r_brachial,r_radial,", f"{name},r_brachial,r_radial,")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    assert f"vessel name clashes with the circuit's own '{clash}'" in str(e.value)
    assert f"(value '{name}')" in str(e.value)


def test_a_data_path_that_is_a_device_or_a_fifo_is_refused_unread(data_copy, tmp_path):
    fifo = tmp_path / "fifo.csv"
    os.mkfifo(fifo)
    for path in ("/dev/zero", str(fifo)):
        with pytest.raises(InputError, match=r"cannot read the file: not a regular file"):
            data.load(data_copy, vessels=path)  # returns at once: nothing is read from it


def test_a_misspelt_optional_column_is_refused(data_copy):
    edit(data_copy / "vessels.csv", "paper_r_kohm", "paper_r_kohms")
    with pytest.raises(InputError, match=r"unknown column 'paper_r_kohms' \(did you mean 'paper_r_kohm'\?\)"):
        data.load(data_copy)


def test_physical_ranges(data_copy):
    import generator as hs

    edit(data_copy / "vessels.csv", "thoracic_aorta,2,Thoracic Aorta,3.59701,18.5,0.124,1.07003,0.4,",
         "thoracic_aorta,2,Thoracic Aorta,3.59701,18.5,0.124,1.07003,1e-30,")
    with pytest.raises(InputError, match=r"'youngs_modulus_mpa': out of range \(value '1e-30' MPa\); allowed: a finite "
                                         r"number ≥ 0.01 and ≤ 50 MPa"):
        data.load(data_copy)
    with pytest.raises(InputError, match=r"'radius_cm' out of range \(value '1e\+150' cm\)"):
        hs.Model.default().with_vessel("thoracic_aorta", radius_cm=1e150)


def test_bed_named_like_a_compartment_refused(tmp_path):
    data_dir = tmp_path / "data"
    shutil.copytree(ROOT / "data", data_dir)
    edit(data_dir / "physiological" / "beds.csv", "r_int_carotid_bed,r_int_carotid,", "asc_aorta_1,r_int_carotid,")
    with pytest.raises(InputError, match=r"beds.csv, column 'bed': bed name clashes with 'asc_aorta_1'"):
        hs.Model.load(data_dir, overlay=data_dir / "physiological", convention="consistent")


def test_a_broken_periodic_state_file_is_refused_with_its_row(data_copy):
    """data/periodic_state/*.csv is data like any other: a wrong unit, a name that is no
    capacitor, inductor or node, a value out of range are refused, every one, with row and column."""
    f = data_copy / "periodic_state" / "paper.csv"
    lines = f.read_text().splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("L_"))
    lines[i] = lines[i].rsplit(",", 1)[0] + ",V"
    lines[1] = "R_asc_aorta_1," + lines[1].split(",", 1)[1]
    lines[2] = lines[2].split(",")[0] + ",1e9,V"
    f.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    msg = str(e.value)
    assert f"{f}, row {i}, column 'unit': wrong unit for this element (value 'V'); allowed: A" in msg
    assert f"{f}, row 1, column 'element': not a capacitor, inductor or node of a netlist (value 'R_asc_aorta_1')" in msg
    assert f"{f}, row 2, column 'ic': out of range (value '1e9')" in msg
