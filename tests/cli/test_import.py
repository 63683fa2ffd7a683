"""hemospice import --format svzerod: the deck it writes (element values by hand, cgs -> the consistent
convention: 1 dyn s/cm^5 = 0.1 Pa s/ml = 0.1 kOhm; 1 cm^5/dyn = 10 ml/Pa = 1e-2 F; 1 dyn/cm^2 =
1/1333.22 mmHg = V), what it prints, what it refuses, and the round trip through export."""

import json
from pathlib import Path

import numpy as np
import pytest

from generator import cli
from generator.formats import svzerod
from generator.model import units
from generator.model.model import Model
from generator.netlist import open_tree
from simulators import require_ngspice

MMHG_CGS = 1333.22387415


def coronary_case(pim=(1000.0, 1000.0)):
    """Steady flow 5 cm^3/s -> R 100 -> CORONARY (Ra1 = Ra2 = Rv1 = 100, Ca = Cc = 1e-4, P_v = 0), cgs."""
    return {"boundary_conditions": [
        {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [5.0, 5.0], "t": [0.0, 1.0]}},
        {"bc_name": "OUT", "bc_type": "CORONARY", "bc_values": {"Ra1": 100.0, "Ra2": 100.0, "Rv1": 100.0, "Ca": 1e-4,
                                                                "Cc": 1e-4, "Pim": list(pim), "t": [0.0, 1.0], "P_v": 0.0}}],
        "junctions": [], "simulation_parameters": {"number_of_cardiac_cycles": 3, "number_of_time_pts_per_cardiac_cycle": 101},
        "vessels": [{"vessel_id": 0, "vessel_name": "branch0_seg0", "zero_d_element_type": "BloodVessel",
                     "boundary_conditions": {"inlet": "INFLOW", "outlet": "OUT"}, "zero_d_element_values": {"R_poiseuille": 100.0}}]}


def pressure_case():
    """A constant PRESSURE inflow of 1000 dyn/cm^2 -> R 100 -> RESISTANCE 100 to Pd = 0: Q = 5 cm^3/s."""
    return {"boundary_conditions": [
        {"bc_name": "INLET", "bc_type": "PRESSURE", "bc_values": {"P": [1000.0, 1000.0], "t": [0.0, 1.0]}},
        {"bc_name": "OUT", "bc_type": "RESISTANCE", "bc_values": {"R": 100.0, "Pd": 0.0}}],
        "junctions": [], "simulation_parameters": {"number_of_cardiac_cycles": 2, "number_of_time_pts_per_cardiac_cycle": 101},
        "vessels": [{"vessel_id": 0, "vessel_name": "v0", "zero_d_element_type": "BloodVessel",
                     "boundary_conditions": {"inlet": "INLET", "outlet": "OUT"}, "zero_d_element_values": {"R_poiseuille": 100.0}}]}


def write(path, config):
    path.write_text(json.dumps(config))
    return path


def elements(deck_text: str) -> dict[str, float]:
    """name -> value of every R, C, L and DC V line of a deck (PWL sources left out)."""
    out = {}
    for line in deck_text.splitlines():
        parts = line.split()
        if parts and parts[0][0] in "RCL" and len(parts) == 4:
            out[parts[0]] = float(parts[3])
        elif parts and parts[0][0] == "V" and len(parts) == 5 and parts[3] == "DC":
            out[parts[0]] = float(parts[4])
    return out


def test_import_writes_the_deck_of_a_coronary_outlet_by_hand(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "case.json", coronary_case())
    assert cli.main(["import", "--format", "svzerod", "case.json"]) == 0
    out = capsys.readouterr().out
    assert "read 1 vessels (1 with elements), 0 junctions, 1 outlets (1 CORONARY)" in out
    assert "inflow: flow over a period of 1 s, 2 points, mean 5 ml/s" in out and "approximations:" in out
    deck = (tmp_path / "case.cir").read_text()  # the default: the file's stem + .cir, here
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.cir", "case.json"]  # no diodes.lib: no valves
    e = elements(deck)
    # 100 dyn s/cm^5 = 10 Pa s/ml = 10 kOhm; 1e-4 cm^5/dyn = 1e-3 ml/Pa = 1e-6 (the convention's F)
    for name in ("R_branch0_seg0", "R_OUT_a", "R_OUT_am", "R_OUT_v"):
        assert e[name] == pytest.approx(1e4, rel=1e-12), name
    assert e["C_OUT_a"] == pytest.approx(1e-6, rel=1e-12) and e["C_OUT_im"] == pytest.approx(1e-6, rel=1e-12)
    assert e["V_OUT_pim"] == pytest.approx(1000.0 / MMHG_CGS, rel=1e-9) and e["V_OUT_pv"] == 0.0
    assert ".tran 0.01 3 0 0.01 uic" in deck  # the file's 3 cycles of 100 steps


@pytest.mark.simulator
@pytest.mark.parametrize("make, node, expected_cgs", [
    (coronary_case, "aortic_root", 5.0 * (100 + 100 + 100 + 100)),  # Q (R + Ra + Ram + Rv) + Pv = 2000
    (pressure_case, "v0_out", 1000.0 / 2),  # the pressure divided over two equal R: 500
], ids=["coronary_outlet", "pressure_inflow"])
def test_the_imported_deck_runs_in_ngspice_to_the_steady_pressure_by_hand(make, node, expected_cgs, tmp_path, monkeypatch, capsys):
    from generator.run import engines

    require_ngspice()
    monkeypatch.chdir(tmp_path)
    write(tmp_path / "case.json", make())
    assert cli.main(["import", "--format", "svzerod", "case.json", "-o", "deck.cir"]) == 0
    raw = engines.run_cli(tmp_path / "deck.cir", tmp_path, "case", progress=False)
    p_cgs = open_tree.CONSISTENT.pressure_mmhg(raw[f"v({node})"][-1]) * MMHG_CGS
    assert p_cgs == pytest.approx(expected_cgs, rel=1e-5)


def test_import_lists_every_unsupported_block_in_one_error(tmp_path, capsys):
    config = coronary_case(pim=(1000.0, 2000.0))
    config["boundary_conditions"][1]["bc_values"]["t"] = [0.0, 2.0]  # Pim's cycle 2 s, the inflow's 1 s
    config["vessels"][0]["zero_d_element_type"] = "BloodVesselX"
    config["closed_loop_blocks"] = []
    out = tmp_path / "case.cir"
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "case.json", config)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "block type not supported by the import" in err and "BloodVesselX" in err
    assert "section not supported by the import" in err and "closed_loop_blocks" in err
    assert ("Inconsistent cardiac cycle period defined in parameters (svZeroDSolver refuses it too) "
            "(value '1 s: INFLOW; 2 s: OUT')") in err
    assert not out.exists()


def test_import_refuses_a_file_that_is_no_configuration_and_missing_parameters(tmp_path, capsys):
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "a.json", [1, 2])), "-o", str(tmp_path / "a.cir")]) == 2
    assert "not an svZeroDSolver configuration: no list of vessels and boundary_conditions" in capsys.readouterr().err
    entry = coronary_case()
    entry["vessels"].append(5)  # an entry that is no object: was an internal error (AttributeError)
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "e.json", entry)), "-o", str(tmp_path / "e.cir")]) == 2
    assert "e.json, vessels[1]: not a JSON object (value '5')" in capsys.readouterr().err
    config = coronary_case()
    del config["boundary_conditions"][1]["bc_values"]["Cc"]
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "b.json", config)), "-o", str(tmp_path / "b.cir")]) == 2
    err = capsys.readouterr().err
    assert "parameters missing" in err and "Cc" in err
    assert not (tmp_path / "a.cir").exists() and not (tmp_path / "b.cir").exists()


def test_import_refuses_to_write_over_a_file_it_did_not_write(tmp_path, capsys):
    source = write(tmp_path / "case.json", coronary_case())
    out = tmp_path / "mine.cir"
    out.write_text("* my own deck\n")
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(out)]) == 2
    assert "is not a netlist hemospice wrote" in capsys.readouterr().err
    assert out.read_text() == "* my own deck\n"
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(source)]) == 2  # its own input
    assert json.loads(source.read_text()) == coronary_case()
    out.unlink()
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(out)]) == 0
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(out)]) == 0  # its own deck: written over


@pytest.mark.simulator
def test_export_then_import_gives_the_elements_of_the_open_loop_trees_deck(tmp_path, capsys):
    """export -o x.json, import x.json -o y.cir: y.cir's element values are those of the open-loop tree
    built from the model itself (open_tree.build, the file's inflow and Pd), to the file's 10 digits."""
    require_ngspice()
    x, y = tmp_path / "x.json", tmp_path / "y.cir"
    assert cli.main(["export", "--format", "svzerod", "-o", str(x)]) == 0
    assert cli.main(["import", "--format", "svzerod", str(x), "-o", str(y)]) == 0
    config = json.loads(x.read_text())
    flow = next(b for b in config["boundary_conditions"] if b["bc_type"] == "FLOW")["bc_values"]
    pd = next(b for b in config["boundary_conditions"] if b["bc_type"] == "RCR")["bc_values"]["Pd"]
    tree = open_tree.build(Model.default(), flow["t"], np.array(flow["Q"]) * units.M3_PER_ML,
                           pd / units.CGS_PER_SI["pressure"])
    direct = {e.name: e.value for s in open_tree.circuit(tree, 100, 1).sections for e in s.elements if e.pwl is None}
    got = elements(y.read_text())
    assert set(got) == set(direct)
    assert len(got) > 100  # the paper model's compartments and its periphery
    for name, value in direct.items():
        assert got[name] == pytest.approx(value, rel=1e-9, abs=1e-15), name


def test_import_refuses_a_malformed_file_by_an_input_error_not_a_crash(tmp_path, capsys):
    config = coronary_case()
    config["vessels"][0]["boundary_conditions"]["outlet"] = "NOT_THERE"  # a boundary condition the file lacks
    out = tmp_path / "case.cir"
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "case.json", config)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert ("vessels[0] (branch0_seg0), boundary_conditions: outlet: no boundary condition of the file is named "
            "'NOT_THERE'") in err
    assert not out.exists()
    config = coronary_case()
    config["junctions"] = [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_blocks": ["branch0_seg0"],
                            "outlet_vessels": [7]}]  # a name that is, an id that is not
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "case.json", config)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "junctions[0] (J0), outlet_vessels: no vessel of the file has the id 7" in err and "inlet_blocks" not in err
    assert not out.exists()


def test_the_deck_import_refuses_two_vessels_of_one_name(tmp_path, capsys):
    """Two vessels named 'left' were refused only as a 'duplicate element name' of the deck; svZeroDSolver itself
    fails on the file: both imports name the vessels (formats/svzerod_shape.py)."""
    config = json.loads((Path(__file__).parents[1] / "data" / "svzerod_cases" / "cases" / "steadyFlow_bifurcationR_R1.json").read_text())
    config["vessels"][2]["vessel_name"] = config["vessels"][1]["vessel_name"]
    out = tmp_path / "case.cir"
    assert cli.main(["import", "--format", "svzerod", str(write(tmp_path / "case.json", config)), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"vessel_name '{config['vessels'][1]['vessel_name']}': 2 vessels share it (ids 1, 2)" in err
    assert "duplicate element name" not in err and not out.exists()
