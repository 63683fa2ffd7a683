"""A tree folder names the unit convention its numbers are meant in (its convention.csv, docs/trees.md):
``Model.load(DIR)``, ``Model.named(..., data_dir=DIR)`` and ``--data DIR`` take it when no convention is given;
a given one wins (and is said); a bad file is refused by file, row and column; the svZeroDSolver import writes
it; the shipped data have none (their behaviour unchanged)."""

import csv
import json
import re
from pathlib import Path

import pytest

import generator as hs
from generator import cli, resources
from generator.errors import InputError
from generator.formats import svzerod_tree
from generator.model import data
from generator.model.model import Model
from simulators import require_ngspice

# a BloodVessel of about the ascending aorta (cgs R, C, L): its L = rho l / A (the poiseuille law, a file
# without hemospice.model); the paper model's formula (2), 9 rho l / (4 A), makes 9/4 of it: 2 dyn s^2/cm^5 =
# 2e5 Pa s^2/m^3 = 0.2 Pa s^2/ml, in the deck 0.2 kH = 200 H (consistent) or Table 1's label 0.2 uH (paper)
AORTA = (0.11, 1.2e-4, 8 / 9)
L_CONSISTENT_H, L_PAPER_H = 200.0, 2e-7


def config_of(l_scale: float = 1.0, convention: str | None = None) -> dict:
    """Two BloodVessels a -> b from a flow inflow to an RCR outlet (cgs); ``convention``: the hemospice key."""
    r, c, l = AORTA
    vessels = [{"vessel_id": i, "vessel_name": name, "zero_d_element_type": "BloodVessel",
                "boundary_conditions": bc, "zero_d_element_values": {"R_poiseuille": r, "C": c, "L": l * l_scale}}
               for i, (name, bc) in enumerate([("a", {"inlet": "INFLOW"}), ("b", {"outlet": "OUT"})])]
    config = {"boundary_conditions": [
        {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [5.0, 5.0], "t": [0.0, 1.0]}},
        {"bc_name": "OUT", "bc_type": "RCR", "bc_values": {"Rp": 100.0, "C": 1e-4, "Rd": 1000.0, "Pd": 0.0}}],
        "junctions": [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [0],
                       "outlet_vessels": [1]}], "vessels": vessels}
    if convention is not None:
        config["hemospice"] = {"convention": convention}
    return config


@pytest.fixture(scope="module")
def physical(tmp_path_factory) -> Path:
    """The tree folder of a physical file (no hemospice key: svZeroDSolver's own)."""
    folder = tmp_path_factory.mktemp("physical") / "tree"
    hs.from_svzerod(config_of(), tree=folder)
    return folder


def rows_of(path: Path) -> list[list[str]]:
    with open(path, newline="") as f:
        return list(csv.reader(f))


def deck_inductance_h(deck: Path, vessel: str) -> float:
    line = next(x for x in deck.read_text().splitlines() if x.startswith(f"L_{vessel}_1 "))
    return float(line.split()[3])


def test_the_import_of_a_physical_file_writes_consistent_and_its_model_takes_it(physical):
    rows = rows_of(physical / "convention.csv")
    assert rows[0] == ["convention", "source"] and len(rows) == 2 and rows[1][0] == "consistent"
    assert rows[1][1].startswith("svZeroDSolver file (a configuration given as a dict): its inductances read "
                              "in the consistent convention (svZeroDSolver's files hold physical inductances)")
    assert Model.load(physical).convention == "consistent"
    assert Model.named("paper", data_dir=physical).convention == "consistent"
    assert Model.named("physiological", data_dir=physical).convention == "consistent"
    assert Model.load(physical).convention_note == ""
    assert "`convention.csv` says so" in (physical / "README.md").read_text()


def test_a_tree_folder_generates_in_its_convention_without_the_option(physical, tmp_path, capsys):
    assert cli.main(["generate", "--data", str(physical), "-o", str(tmp_path / "own.cir")]) == 0
    assert "note:" not in capsys.readouterr().err
    assert deck_inductance_h(tmp_path / "own.cir", "a") == pytest.approx(L_CONSISTENT_H, rel=1e-9)  # the file's L


def test_a_given_convention_wins_and_is_said(physical, tmp_path, capsys):
    assert cli.main(["generate", "--data", str(physical), "--convention", "paper", "-o", str(tmp_path / "p.cir")]) == 0
    assert deck_inductance_h(tmp_path / "p.cir", "a") == pytest.approx(L_PAPER_H, rel=1e-9)
    err = capsys.readouterr().err
    assert (f"hemospice: note: the paper convention, as asked, but {physical / 'convention.csv'} says the folder's "
            "numbers are meant in the consistent convention: each inductance of the deck is 1e-9 times the one they "
            "mean") in err
    model = Model.load(physical, convention="paper")
    assert model.convention == "paper" and "1e-9 times" in model.convention_note


def test_a_paper_convention_export_imports_to_a_paper_tree(physical, tmp_path):
    folder = tmp_path / "tree"
    model = hs.from_svzerod(config_of(l_scale=1e-9, convention="paper"), tree=folder)  # L with Table 1's label
    assert rows_of(folder / "convention.csv")[1][0] == "paper"
    assert rows_of(folder / "convention.csv")[1][1].startswith(
        "svZeroDSolver file (a configuration given as a dict): its inductances read in the paper convention "
        "(the file's hemospice.convention paper)")
    assert model.convention == "paper" == Model.load(folder).convention
    # the label undone: the geometry of the physical file's tree, whose consistent deck has the same L
    assert model.vessel("a").properties.length_m == pytest.approx(Model.load(physical).vessel("a").properties.length_m,
                                                                  rel=1e-12)
    physiological = Model.named("physiological", data_dir=folder)  # its one convention: nothing asked against it
    assert physiological.convention == "consistent" and physiological.convention_note == ""
    assert Model.load(folder, convention="consistent").convention_note.endswith(
        "each inductance of the deck is 1e9 times the one they mean (without a convention given, the folder's is taken)")


@pytest.mark.parametrize("text, said", [
    ("convention,source\nconsistant,mine\n", "convention.csv, row 1, column 'convention': unknown unit convention "
     "(did you mean 'consistent'?) (value 'consistant'); allowed: paper, consistent"),
    ("convention,source\npaper,mine\nconsistent,mine\n", "convention.csv, row 2: a second convention (value 'consistent'); allowed: one row, the folder's one "
     "convention"),
    ("convention,source\n", "convention.csv: no data rows after the header"),
    ("convention\npaper\n", "convention.csv, row 0, column 'source': missing column 'source'"),
])
def test_a_bad_convention_file_is_refused_by_file_row_and_allowed_values(physical, tmp_path, text, said):
    folder = tmp_path / "tree"
    folder.mkdir()
    for name in ("vessels.csv", "topology.csv"):
        (folder / name).write_bytes((physical / name).read_bytes())
    (folder / "convention.csv").write_text(text)
    with pytest.raises(InputError) as err:
        Model.load(folder)
    assert said in str(err.value)
    assert str(folder / "convention.csv") in str(err.value)


def test_the_shipped_data_name_no_convention_and_keep_their_defaults():
    assert not (resources.DATA_DIR / "convention.csv").exists()
    assert data.load().convention is None
    assert Model.load().convention == "paper" and Model.named("physiological").convention == "consistent"
    adan = Model.load(resources.TREES_DIR / "adan56")
    assert adan.data.convention is None and adan.convention == "paper" and "convention" not in adan.data.files


def test_reading_a_physical_file_in_the_paper_convention_says_the_likely_cause(tmp_path, capsys):
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config_of()))
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(tmp_path / "t"),
                     "--convention", "paper"]) == 2
    err = capsys.readouterr().err
    first = re.search(r"^  - (.*)$", err, re.M).group(1)
    assert first == ("svZeroDSolver file case.json: its inductances were read in the paper convention (--convention "
                     "paper: each L taken as 1e9 times what the file means), but the file holds physical L (it has no "
                     "hemospice.convention: svZeroDSolver's files hold them so, the consistent convention): the likely "
                     "cause of the problems below; import it without --convention (value 'paper'); allowed: consistent "
                     "(the file's), or no --convention")
    assert "out of range" in err and not (tmp_path / "t").exists()
    source.write_text(json.dumps(config_of(convention="consistent")))
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(tmp_path / "t")]) == 0
    assert "likely cause" not in capsys.readouterr().err


@pytest.mark.simulator
def test_a_tree_folder_simulates_in_its_convention_without_the_option(physical, tmp_path, capsys):
    require_ngspice()
    out = tmp_path / "run"
    assert cli.main(["simulate", "--data", str(physical), "--results", str(out), "--no-figures"]) == 0
    assert deck_inductance_h(out / "deck.cir", "a") == pytest.approx(L_CONSISTENT_H, rel=1e-9)
    assert json.loads((out / "summary.json").read_text())["convention"] == "consistent"
