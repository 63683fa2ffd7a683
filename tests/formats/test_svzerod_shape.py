"""The value checks of generator/formats/svzerod_shape.py that both svZeroDSolver imports run before reading a
block: hemospice's metadata, the values of BloodVesselRC, BloodVesselJunction, CORONARY_VAR_RES, valves, chambers,
initial_condition and cardiac_period, one name on blocks of two kinds, time series. Each was an internal error
(exit 3) or a broken deck; now an input error (exit 2) naming file, entry, key and value."""

import copy
import json

import pytest

from conftest import ROOT
from generator import cli
from generator.formats import svzerod_shape

CASES = ROOT / "tests" / "data" / "svzerod_cases" / "cases"


def case(name: str) -> dict:
    return json.loads((CASES / f"{name}.json").read_text())


@pytest.fixture(scope="module")
def heart():
    """svZeroDSolver's chamber_elastance_inductor: PRESSURE -> ValveTanh -> ChamberElastanceInductor -> ValveTanh
    -> vessel -> RESISTANCE, an initial_condition."""
    return case("chamber_elastance_inductor")


def messages(config) -> list[str]:
    return [f"{p.file}: {p.message} ({p.value}; {p.allowed})" for p in svzerod_shape.problems(config, "f.json")]


def test_svzerodsolvers_own_cases_pass_the_value_checks_but_a_valve_of_rmin_0():
    """None of the 41 cases is refused by these checks but chamber_sphere (ChamberSphere, refused anyway), whose
    ValveTanh Rmin is 0: the deck divides by Rmin. The two coupledBlock cases have no vessels list."""
    flagged = {p.stem: messages(case(p.stem)) for p in sorted(CASES.glob("*.json"))}
    flagged = {k: v for k, v in flagged.items() if v}
    assert set(flagged) == {"chamber_sphere", "coupledBlock_closedLoopHeart_singleVessel",
                            "coupledBlock_closedLoopHeart_withCoronaries"}
    assert all("'Rmin' is zero" in m for m in flagged["chamber_sphere"]) and len(flagged["chamber_sphere"]) == 2


@pytest.mark.parametrize("fmt", ["-o", "--tree"])
def test_both_imports_refuse_hemospice_metadata_that_is_no_object(fmt, tmp_path, capsys):
    config = dict(case("steadyFlow_R_R"), hemospice="x")
    path = tmp_path / "case.json"
    path.write_text(json.dumps(config))
    out = tmp_path / ("case.cir" if fmt == "-o" else "tree")
    assert cli.main(["import", "--format", "svzerod", str(path), fmt, str(out)]) == 2
    err = capsys.readouterr().err
    assert "hemospice: not a JSON object: the key is hemospice's own metadata" in err and "Traceback" not in err
    assert not out.exists()


def test_block_values_are_numbers_in_the_ranges_the_deck_needs(heart):
    config = copy.deepcopy(heart)
    config["valves"][0]["params"].update(Rmin=0, Steepness=-1.0)
    config["valves"][1]["params"]["Rmax"] = "1e5"
    config["chambers"][0]["values"].update(Emax=-1.0, Vrd=True)
    config["chambers"][0]["activation_function"]["t_twitch"] = 0.0
    config["initial_condition"]["Vc:ventricle"] = "96"
    config["simulation_parameters"]["cardiac_period"] = -1.0
    got = messages(config)
    assert got == [
        "svZeroDSolver configuration f.json, valves[0] (valve0), params: 'Rmin' is zero (0; > 0 (the deck divides by it))",
        "svZeroDSolver configuration f.json, valves[0] (valve0), params: 'Steepness' is negative (-1.0; ≥ 0)",
        "svZeroDSolver configuration f.json, valves[1] (valve1), params: 'Rmax' is not a number "
        '("1e5"; a number, not text or true/false)',
        "svZeroDSolver configuration f.json, chambers[0] (ventricle), values: 'Emax' is negative (-1.0; ≥ 0)",
        "svZeroDSolver configuration f.json, chambers[0] (ventricle), values: 'Vrd' is not a number "
        "(true; a number, not text or true/false)",
        "svZeroDSolver configuration f.json, chambers[0] (ventricle), activation_function: 't_twitch' is zero "
        "(0.0; > 0 (a duration: the deck divides by it))",
        "svZeroDSolver configuration f.json, initial_condition: 'Vc:ventricle' is not a number "
        '("96"; a number, not text or true/false)',
        "svZeroDSolver configuration f.json, simulation_parameters: 'cardiac_period' is negative (-1.0; > 0 s)"]


def test_rc_vessel_junction_and_variable_resistance_coronary_values():
    config = case("pulsatileFlow_R_coronary_varres")
    bc = next(b for b in config["boundary_conditions"] if b["bc_type"] == "CORONARY_VAR_RES")
    bc["bc_values"]["Ra2_min"] = 0.0
    config["vessels"].append({"vessel_id": 9, "vessel_name": "rc", "zero_d_element_type": "BloodVesselRC",
                              "zero_d_element_values": {"Rpd": -2.0, "Cp": "1"}})
    config["junctions"] = [{"junction_name": "J9", "junction_type": "BloodVesselJunction", "inlet_vessels": [],
                            "outlet_vessels": [], "junction_values": {"R_poiseuille": [1.0, -1.0], "L": [0.0, "x"],
                                                                      "stenosis_coefficient": [0.0, 0.0]}}]
    got = "\n".join(messages(config))
    assert f"boundary_conditions[1] ({bc['bc_name']}), bc_values: 'Ra2_min' is zero (0.0; > 0 (the deck takes its " \
           "square root and divides by Ram(t)))" in got
    assert "vessels[1] (rc), zero_d_element_values: 'Rpd' is negative (-2.0; ≥ 0 (a resistance" in got
    assert "vessels[1] (rc), zero_d_element_values: 'Cp' is not a number (\"1\"; a number (a time series" in got
    assert "junctions[0] (J9), junction_values: 'R_poiseuille' is negative ([1.0, -1.0]; ≥ 0 (a resistance" in got
    assert "junctions[0] (J9), junction_values: 'L' is not a number ([0.0, \"x\"]" in got


def test_a_name_on_blocks_of_two_kinds_is_refused_naming_both(heart, tmp_path, capsys):
    """A valve named as the vessel: the deck's vessel ran from a node to itself (svZeroDSolver segfaults on it)."""
    config = copy.deepcopy(heart)
    config["valves"][1]["name"] = "vessel"
    config["valves"][1]["params"]["downstream_block"] = "OUTLET"
    got = messages(config)
    assert ("svZeroDSolver configuration f.json, name 'vessel': 2 blocks share it (a vessel, a valve): the blocks "
            "that name it cannot say which; give each its own (vessel; one block a name (vessels, junctions, "
            "boundary conditions, valves, chambers))") in got
    config = copy.deepcopy(heart)
    config["boundary_conditions"][1]["bc_name"] = "INLET"  # two boundary conditions
    config["vessels"][0]["boundary_conditions"]["outlet"] = "INLET"
    assert any("name 'INLET': 2 blocks share it (a boundary condition, a boundary condition)" in m for m in messages(config))
    path = tmp_path / "case.json"
    path.write_text(json.dumps(config))
    assert cli.main(["import", "--format", "svzerod", str(path), "-o", str(tmp_path / "case.cir")]) == 2
    assert "name 'INLET': 2 blocks share it" in capsys.readouterr().err


def test_time_series_lengths_order_and_its_t(tmp_path, capsys):
    config = case("pulsatileFlow_R_RCR")
    inflow = config["boundary_conditions"][0]["bc_values"]
    n = len(inflow["t"])
    inflow["Q"] = inflow["Q"][:-1]
    got = "\n".join(messages(config))
    assert f"boundary_conditions[0] (INFLOW), bc_values: 'Q' has {n - 1} values and 't' {n} times" in got
    inflow["Q"] = inflow["Q"] + [0.0]
    inflow["t"] = [0.0] * n
    assert "'t' is not strictly increasing ([0.0, 0.0" in "\n".join(messages(config))
    inflow.update(t=[0.0], Q=[1.0, 2.0])
    assert "'Q' has 2 values and 't' 1 times" in "\n".join(messages(config))
    del inflow["t"]
    assert "'Q' is a time series of 2 values and there is no 't'" in "\n".join(messages(config))
    path = tmp_path / "case.json"
    path.write_text(json.dumps(config))
    for fmt, out in (("-o", tmp_path / "case.cir"), ("--tree", tmp_path / "tree")):
        assert cli.main(["import", "--format", "svzerod", str(path), fmt, str(out)]) == 2
        assert "there is no 't'" in capsys.readouterr().err and not out.exists()


def test_a_time_series_needs_a_list_of_times():
    """t 0.0 beside Q [5.0] was 'malformed: ... TypeError' (the loader iterated the number)."""
    config = case("pulsatileFlow_R_RCR")
    config["boundary_conditions"][0]["bc_values"].update(t=0.0, Q=[5.0])
    assert "boundary_conditions[0] (INFLOW), bc_values: 't' is not a list of times (0.0; a list of times, one a " \
           "value of Q)" in "\n".join(messages(config))


def test_valves_and_chambers_are_lists_of_objects(heart):
    """A valve that is no object was an AttributeError (exit 3) in svzerod_loop."""
    config = dict(copy.deepcopy(heart), valves=["x"] + heart["valves"], chambers={"name": "ventricle"})
    got = messages(config)
    assert "svZeroDSolver configuration f.json: no list of chambers (dict; a JSON object with 'vessels' and " \
           "'boundary_conditions' lists (and 'junctions', 'valves', 'chambers', if any))" in got
    assert "svZeroDSolver configuration f.json, valves[0]: not a JSON object (\"x\"; an object of svZeroDSolver's " \
           "format)" in got


def test_simulation_parameters_an_object_of_whole_counts(heart):
    """number_of_cardiac_cycles "x" was a ValueError (exit 3), 2.5 read as 2; simulation_parameters "x" an
    AttributeError in both imports."""
    config = copy.deepcopy(heart)
    config["simulation_parameters"].update(number_of_cardiac_cycles="x", number_of_time_pts_per_cardiac_cycle=2.5)
    assert messages(config) == [
        "svZeroDSolver configuration f.json, simulation_parameters: 'number_of_cardiac_cycles' is not a whole number ≥ 1 "
        '("x"; a whole number ≥ 1, not text or true/false)',
        "svZeroDSolver configuration f.json, simulation_parameters: 'number_of_time_pts_per_cardiac_cycle' is not a "
        "whole number ≥ 1 (2.5; a whole number ≥ 1, not text or true/false)"]
    assert messages(dict(heart, simulation_parameters="x")) == [
        "svZeroDSolver configuration f.json, simulation_parameters: not a JSON object (\"x\"; an object "
        "(number_of_cardiac_cycles, number_of_time_pts_per_cardiac_cycle, ...))"]


def test_each_entrys_objects_are_objects_and_its_names_texts(heart):
    """"bc_values": "x", "activation_function": "x", "vessel_name": 5, a valve's "type": [1] were internal errors
    (AttributeError, TypeError; exit 3) in both imports; "vessel_id": "a" wrote a deck."""
    config = copy.deepcopy(heart)
    config["boundary_conditions"][0]["bc_values"] = "x"
    config["chambers"][0]["activation_function"] = "x"
    config["vessels"][0].update(vessel_name=5, vessel_id="a")
    config["valves"][0]["type"] = [1]
    config["valves"][1]["params"]["upstream_block"] = 3
    got = messages(config)
    for line in ("boundary_conditions[0]: 'bc_values' is not a JSON object (\"x\"; an object of svZeroDSolver's format)",
                 "chambers[0]: 'activation_function' is not a JSON object (\"x\"",
                 "vessels[0]: 'vessel_name' is not a text (5; a name or type (a JSON string))",
                 "vessels[0]: 'vessel_id' is not a whole number (\"a\"; a whole number (the id junctions name it by))",
                 "valves[0]: 'type' is not a text ([1]", "valves[1]: 'params.upstream_block' is not a text (3"):
        assert any(f"svZeroDSolver configuration f.json, {line}" in m for m in got), (line, got)
