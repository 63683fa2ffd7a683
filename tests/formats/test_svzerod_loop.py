"""svZeroDSolver's valves and chambers read by the import (generator/formats/svzerod_loop.py ->
generator/netlist/open_heart.py): equations checked by hand, refusals named, a closed loop against svZeroDSolver."""

import copy
import math

import numpy as np
import pytest

from generator.errors import InputError
from generator.formats import svzerod, svzerod_loop
from generator.model import units
from generator.netlist import open_tree
from generator.netlist import open_heart
from generator.studies import svzerod_cases as sc
from simulators import require_ngspice


def _params(cycles: int, points: int, period: float | None = None) -> dict:
    out = {"number_of_cardiac_cycles": cycles, "number_of_time_pts_per_cardiac_cycle": points, "steady_initial": False,
           "output_variable_based": True}
    return out | ({"cardiac_period": period} if period else {})


def _pressure(name: str, p: float, period: float = 1.0) -> dict:
    return {"bc_name": name, "bc_type": "PRESSURE", "bc_values": {"P": [p, p], "t": [0.0, period]}}


def _valve(kind: str, name: str, up: str, down: str, **extra) -> dict:
    return {"type": kind, "name": name, "params": {"Rmin": 100.0, "Rmax": 10000.0, "upstream_block": up,
                                                    "downstream_block": down, **extra}}


def _run(config: dict, steps: int, beats: int):
    require_ngspice()
    tree = svzerod.to_tree(config)
    t, series = sc.deck_series(tree, steps, beats)
    return tree, t, series


@pytest.mark.simulator
def test_valves_between_fixed_pressures_give_the_flow_by_hand():
    """Q = (P_in - P_out) / R: ValveTanh R = Rmin + (Rmax - Rmin)/2 (1 + tanh(k (P_out - P_in))), forward and
    backward; PiecewiseValve R = Rmin forward, Rmax backward (cgs, one inlet at 10 dyn/cm^2)."""
    config = {"simulation_parameters": _params(1, 11), "vessels": [], "boundary_conditions": [
        _pressure("INLET", 10.0), _pressure("LOW", 4.0), _pressure("HIGH", 12.0), _pressure("LOW2", 4.0), _pressure("HIGH2", 12.0)],
        "valves": [_valve("ValveTanh", "forward", "INLET", "LOW", Steepness=0.1),
                   _valve("ValveTanh", "backward", "INLET", "HIGH", Steepness=0.1),
                   _valve("PiecewiseValve", "open", "INLET", "LOW2"), _valve("PiecewiseValve", "shut", "INLET", "HIGH2")]}
    _, _, series = _run(config, 10, 1)
    r = lambda dp_out_minus_in: 100.0 + (10000.0 - 100.0) / 2 * (1 + math.tanh(0.1 * dp_out_minus_in))
    expected = {"forward:LOW": 6.0 / r(-6.0), "backward:HIGH": -2.0 / r(2.0), "open:LOW2": 6.0 / 100.0,
                "shut:HIGH2": -2.0 / 10000.0}
    for name, q in expected.items():
        assert series[f"flow:{name}"][-1] == pytest.approx(q, rel=1e-6), name
    assert series["pressure:INLET:forward"][-1] == pytest.approx(10.0, rel=1e-9)


@pytest.mark.simulator
def test_a_chamber_of_constant_elastance_charges_as_a_capacitor_of_one_over_e():
    """LinearElastanceChamber with Emax = 0: P = Epass (V - Vrest), filled through R from a constant P0 and closed
    behind by a valve towards a high pressure: P(t) = P0 (1 - exp(-t Epass / R)) (C = 1/Epass)."""
    e, r, p0 = 2.0, 50.0, 100.0  # tau = R / E = 25 s; one cycle of 60 s (the inlet's t, as svZeroDSolver's cycle)
    config = {"simulation_parameters": _params(1, 61), "boundary_conditions": [
        _pressure("INLET", p0, 60.0), {"bc_name": "SHUT", "bc_type": "PRESSURE", "bc_values": {"P": [1e4]}}],
        "vessels": [{"vessel_id": 0, "vessel_name": "feed", "zero_d_element_type": "BloodVessel",
                     "boundary_conditions": {"inlet": "INLET"}, "zero_d_element_values": {"R_poiseuille": r}}],
        "junctions": [{"junction_name": "J0", "inlet_vessels": [0], "outlet_blocks": ["chamber"]}],
        "valves": [{"type": "PiecewiseValve", "name": "out", "params": {"Rmin": 1.0, "Rmax": 1e15,
                    "upstream_block": "chamber", "downstream_block": "SHUT"}}],
        "chambers": [{"type": "LinearElastanceChamber", "name": "chamber", "values": {"Emax": 0.0, "Epass": e, "Vrest": 30.0},
                      "activation_function": {"type": "half_cosine", "t_active": 0.2, "t_twitch": 0.3}}],
        "initial_condition": {"Vc:chamber": 30.0}}
    _, t, series = _run(config, 6000, 1)
    tau = r / e
    for at in (tau, 2 * tau):
        got = np.interp(at, t, series["pressure:chamber:out"])
        assert got == pytest.approx(p0 * (1 - math.exp(-at / tau)), rel=2e-3), at
    v = np.interp(tau, t, series["Vc:chamber"])
    assert v == pytest.approx(30.0 + p0 * (1 - math.exp(-1)) / e, rel=2e-3)  # V = Vrest + P / E


@pytest.mark.simulator
def test_an_exponential_chamber_at_rest_follows_its_passive_law_and_fills_to_it():
    """ChamberElastanceInductorExponential with a(t) = 0 (t_active = the cycle): P = Kxp (exp(Kxv (V - Vaso)) - 1),
    filled through R from a constant P0 to V = Vaso + ln(1 + P0/Kxp)/Kxv (cgs: Kxp 10, Kxv 0.01 per ml, P0 100)."""
    config = {"simulation_parameters": _params(1, 101), "boundary_conditions": [
        _pressure("INLET", 100.0, 100.0), {"bc_name": "SHUT", "bc_type": "PRESSURE", "bc_values": {"P": [1e4]}}],
        "vessels": [{"vessel_id": 0, "vessel_name": "feed", "zero_d_element_type": "BloodVessel",
                     "boundary_conditions": {"inlet": "INLET"}, "zero_d_element_values": {"R_poiseuille": 1.0}}],
        "junctions": [{"junction_name": "J0", "inlet_vessels": [0], "outlet_blocks": ["atrium"]}],
        "valves": [{"type": "PiecewiseValve", "name": "out", "params": {"Rmin": 1.0, "Rmax": 1e15,
                    "upstream_block": "atrium", "downstream_block": "SHUT"}}],
        "chambers": [{"type": "ChamberElastanceInductorExponential", "name": "atrium",
                      "values": {"Emax": 5.0, "Kxp": 10.0, "Kxv": 0.01, "Vaso": 20.0, "Impedance": 0.001},
                      "activation_function": {"type": "half_cosine", "t_active": 100.0, "t_twitch": 0.3}}],
        "initial_condition": {"Vc:atrium": 20.0}}
    _, t, series = _run(config, 4000, 1)
    v, p = series["Vc:atrium"], series["pressure:J0:atrium"]
    for at in (2.0, 10.0):
        volume = np.interp(at, t, v)
        assert np.interp(at, t, p) == pytest.approx(10.0 * (math.exp(0.01 * (volume - 20.0)) - 1), rel=1e-4), at
    assert v[-1] == pytest.approx(20.0 + math.log(1 + 100.0 / 10.0) / 0.01, rel=1e-4)


def _evaluate(expr: str, time: float) -> float:
    functions = {"time": time, "u": lambda x: float(x > 0), "min": min, "max": max, "floor": math.floor,
                 "cos": math.cos, "sin": math.sin, "pow": pow}
    return eval(expr, {"__builtins__": {}}, functions)  # the B-source expression, read as Python


@pytest.mark.parametrize("kind, params", [
    ("half_cosine", {"t_active": 0.2, "t_twitch": 0.3}),
    ("piecewise_cosine", {"contract_start": 0.207, "relax_start": 0.29625, "contract_duration": 0.08925,
                          "relax_duration": 0.26975}),
    ("two_hill", {"t_shift": 0.207, "tau_1": 0.1855, "tau_2": 0.3117, "m1": 1.32, "m2": 27.4}),
    ("wrapping_cosine", {"Tsa": 0.4, "tpwave": 8.97}),
    ("fourier", None)])
def test_each_activation_expression_is_svzerodsolvers_function(kind, params):
    a = open_heart.Activation(kind, 0.689, tuple(params.items()) if params else svzerod_loop.fourier())
    times = np.linspace(0.0, 3 * 0.689, 331)
    expected = open_heart.activation_values(a, times)
    expr = open_heart.activation_expr(a)
    got = np.array([_evaluate(expr, t) for t in times])
    assert np.max(np.abs(got - expected)) < 1e-9
    assert 0.99 < expected.max() <= 1.0 + 1e-9 and expected.min() >= 0.0


LOOP = {"simulation_parameters": _params(6, 401, 1.0) | {"output_all_cycles": False},
        "boundary_conditions": [],
        "vessels": [{"vessel_id": 0, "vessel_name": "artery", "zero_d_element_type": "BloodVessel",
                     "zero_d_element_values": {"R_poiseuille": 100.0, "C": 0.0001}},
                    {"vessel_id": 1, "vessel_name": "vein", "zero_d_element_type": "BloodVessel",
                     "zero_d_element_values": {"R_poiseuille": 1000.0, "C": 0.01}}],
        "junctions": [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_blocks": ["artery"],
                       "outlet_blocks": ["vein"]}],
        "valves": [_valve("ValveTanh", "aortic", "ventricle", "artery", Steepness=100.0),
                   _valve("ValveTanh", "mitral", "vein", "ventricle", Steepness=100.0)],
        "chambers": [{"type": "ChamberElastanceInductor", "name": "ventricle",
                      "values": {"Emax": 1.057, "Emin": 0.091, "Vrd": 26.1, "Vrs": 18.0, "Impedance": 0.000351787},
                      "activation_function": {"type": "half_cosine", "t_active": 0.2, "t_twitch": 0.3}}],
        "initial_condition": {"Vc:ventricle": 96.07}}


EXPONENTIAL = {"type": "ChamberElastanceInductorExponential", "name": "ventricle",
               "values": {"Emax": 1.057, "Kxp": 0.5, "Kxv": 0.05, "Vaso": 18.0, "Impedance": 0.000351787},
               "activation_function": {"type": "wrapping_cosine", "Tsa": 0.4, "tpwave": 8.97}}


FOURIER = copy.deepcopy(LOOP["chambers"][0]) | {"activation_function": {"type": "fourier"}}


@pytest.mark.simulator
@pytest.mark.parametrize("chamber", [None, EXPONENTIAL, FOURIER], ids=["elastance_inductor", "exponential", "fourier"])
def test_a_closed_loop_runs_without_a_source_and_approaches_svzerodsolver_as_its_step_shrinks(chamber):
    """No inflow: the ventricle drives the loop over simulation_parameters.cardiac_period; the deck's last cycle
    against svZeroDSolver run here at 400 and 4000 steps a cycle: pressures and volume within 1e-3 of their range,
    the flows' difference shrinking with svZeroDSolver's step (its own time discretisation)."""
    pytest.importorskip("svzerod")
    loop = copy.deepcopy(LOOP) | ({"chambers": [chamber]} if chamber else {})
    tree, t, series = _run(loop, 4000, 6)
    assert not tree.inflow_m3_s and not tree.inflow_pressure_pa and tree.period_s == 1.0
    coarse = sc.compare_variables(tree, svzerod.run(loop), series, t, 6)
    fine = sc.compare_variables(tree, svzerod.run(sc.refined(loop, 10)), series, t, 6)
    assert fine["pressure"] < 1e-3 and fine["Vc"] < 1e-6, fine
    assert fine["flow"] < coarse["flow"] / 3, (coarse, fine)
    assert np.ptp(series["pressure:ventricle:aortic"][t > 5.0]) > 50.0  # it beats


def test_initial_condition_sets_each_vessels_c_and_l_and_each_chambers_volume():
    """svZeroDSolver's initial state: a vessel's C at P_in - R Q_in (its inlet connection's pressure and flow), its L
    at Q_out (its outlet connection's flow), pressure_all where a pressure is not named; a chamber's Vc (ml)."""
    config = copy.deepcopy(LOOP)
    config["vessels"][0]["zero_d_element_values"]["L"] = 2.0
    config["initial_condition"] = {"Vc:ventricle": 80.0, "pressure:aortic:artery": 90.0, "flow:aortic:artery": 0.02,
                                   "flow:artery:J0": 0.05, "pressure_all": 7.0, "flow:nowhere:J0": 1.0}
    tree = svzerod.to_tree(config)
    start = dict(tree.initial)
    cgs = units.CGS_PER_SI
    assert start["C_artery"] * cgs["pressure"] == pytest.approx(90.0 - 100.0 * 0.02)
    assert start["L_artery"] * cgs["flow"] == pytest.approx(0.05)
    assert start["C_vein"] * cgs["pressure"] == pytest.approx(7.0)  # pressure_all, no flow named
    assert next(b for b in tree.blocks if b.name == "ventricle").volume0 == pytest.approx(80.0e-6)
    assert any("flow:nowhere:J0" in note for note in tree.approximations)  # ignored, as svZeroDSolver does
    deck = open_tree.circuit(tree, 10, 1)
    c = next(e for s in deck.sections for e in s.elements if e.name == "C_artery")
    assert c.ic == pytest.approx(open_tree.CONSISTENT.volt((90.0 - 2.0) / cgs["pressure"]))


def test_refusals_name_each_block_and_entry_in_one_error():
    config = copy.deepcopy(LOOP)
    config["chambers"].append({"type": "ChamberSphere", "name": "sphere", "values": {}})
    config["chambers"].append({"type": "LinearElastanceChamber", "name": "la", "values": {"Emax": 1.0},
                               "activation_function": {"type": "sawtooth"}})
    config["valves"].append({"type": "ValveTanh", "name": "leaky", "params": {"Rmin": 1.0}})
    config["valves"].append({"type": "DiodeValve", "name": "ideal", "params": {}})
    config["boundary_conditions"].append({"bc_name": "WK", "bc_type": "RCR", "bc_values": {"Rp": 1.0, "C": 1.0, "Rd": 1.0, "Pd": 0.0}})
    config["valves"].append(_valve("PiecewiseValve", "from_wk", "WK", "vein"))
    config["external_solver_coupling_blocks"] = []
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert "svZeroDSolver chamber sphere: chamber type not supported by the import: ChamberSphere (a spherical chamber" in text
    assert "svZeroDSolver chamber la: parameters missing (value 'Epass, Vrest')" in text
    assert "svZeroDSolver chamber la: activation function not supported by the import (value 'sawtooth')" in text
    assert "svZeroDSolver valve leaky: parameters missing (value 'Rmax, Steepness, upstream_block, downstream_block')" in text
    assert "section not supported by the import: coupling to an external solver (it has no meaning in a deck)" in text
    assert "svZeroDSolver valve ideal: valve type not supported by the import (value 'DiodeValve'); allowed: ValveTanh" in text
    assert "svZeroDSolver boundary condition WK: an inflow must be FLOW or PRESSURE (value 'RCR')" in text
    other = copy.deepcopy(LOOP)
    other["initial_condition"]["P_c:J0"] = 5.0
    with pytest.raises(InputError, match=r"initial_condition: entries not read by the import \(value 'P_c:J0'\); "
                                         r"allowed: pressure:A:B, flow:A:B"):
        svzerod.to_tree(other)
    linked = copy.deepcopy(LOOP)
    linked["valves"][0]["params"]["downstream_block"] = "nowhere"
    linked["chambers"].append({"type": "LinearElastanceChamber", "name": "la", "values": {"Emax": 1.0, "Epass": 1.0, "Vrest": 1.0},
                               "activation_function": {"type": "half_cosine", "t_active": 0.1, "t_twitch": 0.2}})
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(linked)
    assert "svZeroDSolver connection aortic -> nowhere: names a block the file lacks (value 'nowhere')" in str(exc.value)
    assert "svZeroDSolver chamber la: not connected (value 'upstream, downstream')" in str(exc.value)
    open_loop = copy.deepcopy(LOOP)
    del open_loop["chambers"], open_loop["initial_condition"]
    with pytest.raises(InputError, match="the import needs one inflow .* or none in a closed loop driven by chambers"):
        svzerod.to_tree(open_loop)


def test_hemospice_import_writes_a_closed_loop_deck_without_a_source_and_says_so(tmp_path, capsys):
    """The command on svZeroDSolver's closed loop piecewise_Chamber_and_Valve: no inflow source, one B source a valve
    and two a chamber, the initial volumes as ICs; what it read and its approximations printed."""
    from conftest import ROOT
    from generator import cli

    case = ROOT / "tests" / "data" / "svzerod_cases" / "cases" / "piecewise_Chamber_and_Valve.json"
    out = tmp_path / "loop.cir"
    assert cli.main(["import", "--format", "svzerod", str(case), "-o", str(out)]) == 0
    said = capsys.readouterr().out
    assert "valves: 4 PiecewiseValve, chambers: 4 LinearElastanceChamber" in said
    assert "no inflow: a closed loop driven by its chambers, cardiac cycle 0.6890051675 s" in said
    assert "initial_condition entries naming no connection ignored (as svZeroDSolver does): flow:Rpul_artery:J0b" in said
    deck = out.read_text()
    assert "V_inflow" not in deck and "I_inflow" not in deck
    assert deck.startswith("* hemospice closed loop of an svZeroDSolver file (its chambers drive it)\n")
    assert deck.count("\nB_valve_") == 4 and deck.count("\nB_chamber_") == 8
    assert "C_chamber_left_ventricle_vol left_ventricle_vol 0 1 IC=93.67748365" in deck


def test_a_blood_vessel_rc_in_a_loop_is_read_as_its_rpd_and_cp_not_as_a_zero_vessel():
    """closedLoopHeart_singleVessel_decomposed's pulmonary BloodVesselRC (Rpd, Cp, no BloodVessel names) is a
    segment between the pulmonary valve and J_pul, not a zero vessel joining its ends (it was: the deck lost the
    pulmonary circulation)."""
    import json
    from conftest import ROOT

    case = ROOT / "tests" / "data" / "svzerod_cases" / "cases" / "closedLoopHeart_singleVessel_decomposed.json"
    tree = svzerod.to_tree(json.loads(case.read_text()))
    pul = next(s for s in tree.segments if s.name == "pul_vessel")
    cgs = units.CGS_PER_SI
    assert pul.layout == "RC" and pul.outlet == "J_pul" and pul.inlet != pul.outlet
    assert pul.r * cgs["resistance"] == pytest.approx(0.098865401) and pul.c * cgs["compliance"] == pytest.approx(1.090989)
    valve = next(b for b in tree.blocks if b.name == "PV")
    assert valve.outlet == pul.inlet  # the valve feeds the vessel, not J_pul directly


def test_a_loop_file_gets_svzerodsolvers_period_check_a_period_for_its_activation_and_no_flow_outlet():
    """Three inputs the loop reader took: an inflow over 1 s with cardiac_period 0.8 (svZeroDSolver: "Inconsistent
    cardiac cycle period"), a closed loop of two_hill chambers without cardiac_period (svZeroDSolver makes the activation
    with a period of -1 and fails), a FLOW outlet (it was 'malformed ... KeyError: P')."""
    config = copy.deepcopy(LOOP)
    config["chambers"][0]["activation_function"] = {"type": "two_hill", "t_shift": 0.1, "tau_1": 0.1, "tau_2": 0.2,
                                                    "m1": 1.3, "m2": 13.0}
    del config["simulation_parameters"]["cardiac_period"]
    with pytest.raises(InputError) as err:
        svzerod.to_tree(config)
    assert ("svZeroDSolver chamber ventricle: a two_hill activation needs the cardiac period, and the file gives none"
            in str(err.value))
    config = copy.deepcopy(LOOP)
    config["simulation_parameters"]["cardiac_period"] = 0.8
    config["boundary_conditions"] = [_pressure("IN", 1000.0), {"bc_name": "OUT", "bc_type": "FLOW",
                                                              "bc_values": {"Q": [1.0, 1.0], "t": [0.0, 1.0]}}]
    config["vessels"][0]["boundary_conditions"] = {"outlet": "OUT"}
    config["valves"][1]["params"]["upstream_block"] = "IN"
    with pytest.raises(InputError) as err:
        svzerod.to_tree(config)
    text = str(err.value)
    assert "Inconsistent cardiac cycle period defined in parameters" in text
    assert "svZeroDSolver boundary condition OUT: a FLOW outlet is not read in a file with valves" in text


def test_a_single_point_inflow_of_a_file_with_valves_is_a_constant_over_the_cycle():
    """The loop reader, as the plain one: svZeroDSolver's constant inflow (t [0.0]) held over the cycle (1 s here: no
    cardiac_period), not a period of 0."""
    import json
    from conftest import ROOT

    config = json.loads((ROOT / "tests" / "data" / "svzerod_cases" / "cases" / "valve_tanh.json").read_text())
    inlet = next(b for b in config["boundary_conditions"] if b["bc_type"] == "PRESSURE" and isinstance(b["bc_values"]["P"], list))
    inlet["bc_values"] = {"P": [2.2], "t": [0.0]}
    tree = svzerod.to_tree(config)
    assert tree.inflow_time_s == (0.0, 1.0) and tree.inflow_pressure_pa == pytest.approx((0.22, 0.22))  # 2.2 dyn/cm^2
