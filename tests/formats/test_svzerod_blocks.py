"""The import's further blocks (generator/formats/svzerod_blocks.py, generator/netlist/open_blocks.py):
BloodVesselCRL, BloodVesselRC, BloodVesselJunction, CORONARY_VAR_RES, several inflows, a FLOW outlet, a time-varying PRESSURE
outlet and Pim, the cardiac-cycle check. One hand-made file of six networks, run once in ngspice, against
values by hand."""

import numpy as np
import pytest

from generator.errors import InputError
from generator.formats import svzerod
from generator.netlist import open_tree
from generator.netlist.circuit import check
from simulators import require_ngspice

T = [0.0, 0.5, 1.0]


def vessel(vid, kind, values, ends):
    return {"vessel_id": vid, "vessel_name": f"branch{vid}_seg0", "zero_d_element_type": kind,
            "zero_d_element_values": values, "boundary_conditions": ends}


def flow(name, q, t=T):
    return {"bc_name": name, "bc_type": "FLOW", "bc_values": {"Q": list(q), "t": list(t)}}


def pressure(name, p, t=T):
    return {"bc_name": name, "bc_type": "PRESSURE", "bc_values": {"P": list(p), "t": list(t)}}


def networks():
    """(cgs) 1. FLOW 5 -> CRL (R 100, C 1e-4, L 1) and FLOW 10 -> RC (Rpd 200, Cp 1e-4) meet at J0 -> R 300 ->
    RESISTANCE 100 to Pd 100, and J0 -> R 50 -> a FLOW outlet drawing 3.  2. PRESSURE 1000 -> R 100 -> a FLOW
    outlet drawing 1, 3, 1 (t 0, 0.5, 1).  3. FLOW 2 -> R 100 -> a PRESSURE outlet 500, 900, 500.
    4. FLOW 5 -> R 300 -> a BloodVesselJunction J1 (R 100, L 1 | R 0, S 175, L 2) -> R 300 each -> RESISTANCE 100
    each to Pd 0.  5. FLOW 2 -> R 100 -> a CORONARY_VAR_RES of nearly no Ca, Cc (1e-9: R C 1e-7 s; Ra1 100, Ram 100..400,
    Rv1 100 to 0; T_vc 0.2, T_vr 0.4).  6. FLOW 2 -> R 100 -> a CORONARY whose Pim goes 0, 1000, 0 over the cycle."""
    bcs = [flow("IN0", [5.0] * 3), flow("IN1", [10.0] * 3), {"bc_name": "OUT", "bc_type": "RESISTANCE",
                                                            "bc_values": {"R": 100.0, "Pd": 100.0}},
           flow("DRAIN", [3.0] * 3), pressure("IN2", [1000.0] * 3), flow("DRAW", [1.0, 3.0, 1.0]),
           flow("IN3", [2.0] * 3), pressure("HELD", [500.0, 900.0, 500.0]), flow("IN4", [5.0] * 3)]
    bcs += [{"bc_name": f"END{k}", "bc_type": "RESISTANCE", "bc_values": {"R": 100.0, "Pd": 0.0}} for k in (1, 2)]
    bcs += [flow("IN5", [2.0] * 3), {"bc_name": "VR", "bc_type": "CORONARY_VAR_RES", "bc_values": {
        "Ra1": 100.0, "Ra2_min": 100.0, "Ra2_max": 400.0, "Rv1": 100.0, "Ca": 1e-9, "Cc": 1e-9, "Pim": [0.0, 0.0],
        "t": [0.0, 1.0], "P_v": 0.0, "T_vc": 0.2, "T_vr": 0.4}}]
    bcs += [flow("IN6", [2.0] * 3), {"bc_name": "CV", "bc_type": "CORONARY", "bc_values": {
        "Ra1": 100.0, "Ra2": 100.0, "Rv1": 100.0, "Ca": 1e-4, "Cc": 1e-4, "Pim": [0.0, 1000.0, 0.0], "t": T, "P_v": 0.0}}]
    vessels = [vessel(0, "BloodVesselCRL", {"R_poiseuille": 100.0, "C": 1e-4, "L": 1.0}, {"inlet": "IN0"}),
               vessel(1, "BloodVesselRC", {"Rpd": 200.0, "Cp": 1e-4}, {"inlet": "IN1"}),
               vessel(2, "BloodVessel", {"R_poiseuille": 300.0}, {"outlet": "OUT"}),
               vessel(3, "BloodVessel", {"R_poiseuille": 50.0}, {"outlet": "DRAIN"}),
               vessel(4, "BloodVessel", {"R_poiseuille": 100.0}, {"inlet": "IN2", "outlet": "DRAW"}),
               vessel(5, "BloodVessel", {"R_poiseuille": 100.0}, {"inlet": "IN3", "outlet": "HELD"}),
               vessel(6, "BloodVessel", {"R_poiseuille": 300.0}, {"inlet": "IN4"}),
               vessel(7, "BloodVessel", {"R_poiseuille": 300.0}, {"outlet": "END1"}),
               vessel(8, "BloodVessel", {"R_poiseuille": 300.0}, {"outlet": "END2"}),
               vessel(9, "BloodVessel", {"R_poiseuille": 100.0}, {"inlet": "IN5", "outlet": "VR"}),
               vessel(10, "BloodVessel", {"R_poiseuille": 100.0}, {"inlet": "IN6", "outlet": "CV"})]
    return {"boundary_conditions": bcs, "vessels": vessels,
            "junctions": [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [0, 1],
                           "outlet_vessels": [2, 3]},
                          {"junction_name": "J1", "junction_type": "BloodVesselJunction", "inlet_vessels": [6],
                           "outlet_vessels": [7, 8], "junction_values": {"R_poiseuille": [100.0, 0.0], "L": [1.0, 2.0],
                                                                         "stenosis_coefficient": [0.0, 175.0]}}],
            "simulation_parameters": {"number_of_cardiac_cycles": 4, "number_of_time_pts_per_cardiac_cycle": 201}}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    require_ngspice()
    from generator.netlist import text
    from generator.run import engines

    tree = svzerod.to_tree(networks())
    circuit = open_tree.circuit(tree, 200, 4)
    check(circuit)
    folder = tmp_path_factory.mktemp("blocks")
    (folder / "case.cir").write_text(text.write(circuit))
    return tree, engines.run_cli(folder / "case.cir", folder, "case", progress=False)


def at(raw, node, t):
    """A node's pressure (dyn/cm^2) at time t (s)."""
    import numpy as np

    p = open_tree.CONSISTENT.pressure_mmhg(raw[f"v({node.lower()})"]) * 1333.22387415
    return float(np.interp(t, raw["time"], p))


@pytest.mark.simulator
def test_crl_rc_two_inflows_and_a_flow_outlet_reach_the_steady_pressures_by_hand(run):
    tree, raw = run
    seg = {s.name: s for s in tree.segments}
    assert (seg["branch0_seg0"].layout, seg["branch1_seg0"].layout, seg["branch2_seg0"].layout) == ("CRL", "RC", "")
    # 5 + 10 in, 3 drawn: 12 through R 300 and R 100 to Pd 100 -> P_J = 100 + 12 x 400 = 4900
    assert at(raw, seg["branch2_seg0"].inlet, 4.0) == pytest.approx(4900.0, rel=1e-6)
    assert at(raw, tree.root, 4.0) == pytest.approx(4900.0 + 5 * 100, rel=1e-6)  # the CRL's inlet
    assert at(raw, seg["branch1_seg0"].inlet, 4.0) == pytest.approx(4900.0 + 10 * 200, rel=1e-6)  # the RC's
    assert at(raw, seg["branch3_seg0"].outlet, 4.0) == pytest.approx(4900.0 - 3 * 50, rel=1e-6)


@pytest.mark.simulator
def test_a_blood_vessel_junction_splits_the_flow_through_its_own_r_s_and_l(run):
    tree, raw = run
    seg = {s.name: s for s in tree.segments}
    assert (seg["J1_0"].inlet, seg["J1_1"].inlet) == (seg["branch6_seg0"].outlet,) * 2
    # 5 splits 3 / 2: branch 1 (R 100 + 300 + 100) x 3 = 1500 = branch 2 (S 175 x 2^2 + (300 + 100) x 2)
    assert at(raw, seg["J1_0"].inlet, 4.0) == pytest.approx(1500.0, rel=1e-6)
    assert at(raw, seg["J1_0"].outlet, 4.0) == pytest.approx(1500.0 - 100 * 3, rel=1e-6)
    assert at(raw, seg["J1_1"].outlet, 4.0) == pytest.approx(1500.0 - 175 * 2 ** 2, rel=1e-6)


@pytest.mark.simulator
def test_the_crl_charges_its_inlet_c_first_and_the_rc_stores_no_volume(run):
    import numpy as np

    tree, raw = run
    # CRL from rest, 5 cm^3/s in: its C at the inlet holds what has come in and not gone out,
    # C P_in(t) = integral of 5 - Q_out (a BloodVessel's layout would add Q R = 500 to P_in)
    m = raw["time"] <= 5e-3
    q_out = open_tree.CONSISTENT.flow_ml_s(raw["i(l_branch0_seg0)"])[m]
    stored = np.trapezoid(5.0 - q_out, raw["time"][m])
    # (2 %: the trapezoid over ngspice's few first steps; the other layout is off by 100 %)
    assert 1e-4 * at(raw, tree.root, raw["time"][m][-1]) == pytest.approx(stored, rel=0.02)
    # RC, flow-through: Q_out = Q_in = 10 from the first instant, while its C charges (tau = Rpd Cp = 0.02 s)
    q_out = np.interp(5e-3, raw["time"], open_tree.CONSISTENT.flow_ml_s(raw["i(v_branch1_seg0_l)"]))
    assert q_out == pytest.approx(10.0, rel=1e-6)


@pytest.mark.simulator
def test_a_time_varying_flow_and_pressure_outlet_follow_their_points(run):
    tree, raw = run
    seg = {s.name: s for s in tree.segments}
    # 1000 held at the inlet, Q drawn through R 100: P_out = 1000 - 100 Q(t), Q = 1, 3, 1 over the cycle
    for t, q in ((3.0, 1.0), (3.5, 3.0), (3.25, 2.0)):
        assert at(raw, seg["branch4_seg0"].outlet, t) == pytest.approx(1000.0 - 100 * q, rel=1e-6)
    # 2 in through R 100 to the held 500, 900, 500: P_in = P_out + 200
    for t, p in ((3.0, 500.0), (3.5, 900.0), (3.75, 700.0)):
        assert at(raw, seg["branch5_seg0"].inlet, t) == pytest.approx(p + 200.0, rel=1e-6)


@pytest.mark.simulator
def test_a_coronary_var_res_follows_its_microvascular_resistance_by_hand(run):
    import math

    import numpy as np

    tree, raw = run
    seg = {s.name: s for s in tree.segments}
    # C nearly 0: P_in = 2 (100 + 100 + Ram(t) + 100), Ram = [(20 - 10) e + 10]^2, e = (1 - cos(pi t / 0.2)) / 2
    # rising to 1 at T_vc = 0.2, (1 + cos(pi (t - 0.2) / 0.4)) / 2 falling to 0 at 0.6, then 0 (t in the cycle)
    def e(tc):
        return (1 - math.cos(math.pi * tc / 0.2)) / 2 if tc <= 0.2 else (
            (1 + math.cos(math.pi * (tc - 0.2) / 0.4)) / 2 if tc <= 0.6 else 0.0)

    for t in (3.1, 3.2, 3.4, 3.8, 2.05):
        k = int(np.argmin(np.abs(raw["time"] - t)))  # the deck's own time point nearest t
        tk = float(raw["time"][k])
        ram = (10 * e(tk - math.floor(tk)) + 10) ** 2
        assert at(raw, seg["branch9_seg0"].inlet, tk) == pytest.approx(2 * (300.0 + ram), rel=1e-5), tk  # reltol 1e-6


def test_a_time_varying_pim_is_a_pwl_source_in_place_of_the_dc_one():
    config = {"boundary_conditions": [flow("IN", [5.0] * 3), {"bc_name": "COR", "bc_type": "CORONARY", "bc_values": {
        "Ra1": 100.0, "Ra2": 100.0, "Rv1": 100.0, "Ca": 1e-4, "Cc": 1e-4, "Pim": [0.0, 1333.22387415, 0.0], "t": T,
        "P_v": 0.0}}], "vessels": [vessel(0, "BloodVessel", {"R_poiseuille": 100.0}, {"inlet": "IN", "outlet": "COR"})]}
    tree = svzerod.to_tree(config)
    assert tree.outlets[0].pim_source
    elements = {e.name: e for e in open_tree.circuit(tree, 10, 2).elements()}
    pim = elements["V_COR_pim"]
    assert pim.value is None and pim.nodes == ("COR_pim", "0")
    assert [(t, round(v, 9)) for t, v in pim.pwl] == [(0.0, 0.0), (0.5, 1.0), (1.0, 0.0), (1.5, 1.0), (2.0, 0.0)]  # mmHg


def test_periods_that_differ_and_a_time_varying_rcr_are_refused_as_svzerodsolver_does():
    config = networks()
    config["boundary_conditions"][1]["bc_values"]["t"] = [0.0, 1.0, 2.0]
    config["boundary_conditions"][2] = {"bc_name": "OUT", "bc_type": "RCR", "bc_values": {
        "Rp": [100.0, 200.0], "C": 1e-4, "Rd": 100.0, "Pd": 0.0, "t": [0.0, 1.0]}}
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert ("svZeroDSolver configuration: Inconsistent cardiac cycle period defined in parameters (svZeroDSolver "
            "refuses it too) (value '1 s: IN0, OUT, DRAIN, IN2, DRAW, IN3, HELD, IN4, IN5, VR, IN6, CV; 2 s: IN1')") in text
    assert ("svZeroDSolver boundary condition OUT: a time-varying RCR is not supported (svZeroDSolver's values there "
            "are scalars) (value 'Rp')") in text


@pytest.mark.simulator
def test_svzerodsolver_runs_the_same_file_to_the_same_last_cycle():
    """svZeroDSolver here on the hand-made file against the deck (the study's comparison; svZeroDSolver
    writes no row for its BloodVesselRC, nor for a junction; the coronary's varying Pim checked here alone), both
    at 2000 steps a cycle: within 1e-5 of each
    quantity's range (measured 1.2e-6; at svZeroDSolver's 200 steps its own step error in the CORONARY_VAR_RES,
    0.27 of 1400 dyn/cm^2 at Ram's peak, makes it 5.6e-5)."""
    pytest.importorskip("svzerod")
    require_ngspice()
    from generator.studies import svzerod_cases as sc

    config = networks()
    config["simulation_parameters"]["number_of_time_pts_per_cardiac_cycle"] = 2001
    tree = svzerod.to_tree(config)
    t, series = sc.deck_series(tree, 2000, 4)
    worst = sc.compare_frames(tree, svzerod.run(config), series, t, 4)
    assert max(worst.values()) < 1e-5, worst


def test_a_blood_vessel_junction_needs_one_inlet_and_a_value_an_outlet_and_var_res_its_times():
    config = networks()
    next(b for b in config["boundary_conditions"] if b["bc_name"] == "VR")["bc_values"]["T_vc"] = 0.0
    junction = config["junctions"][1]
    junction["inlet_vessels"] = [6, 5]
    del junction["junction_values"]["L"]
    junction["junction_values"]["stenosis_coefficient"] = [0.0]
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert "svZeroDSolver junction J1: a BloodVesselJunction has one inlet vessel (value '2'); allowed: 1" in text
    assert ("svZeroDSolver junction J1: junction_values missing or not one value an outlet vessel (value "
            "'L, stenosis_coefficient'); allowed: lists of 2: R_poiseuille, L, stenosis_coefficient") in text
    assert "svZeroDSolver boundary condition VR: T_vc and T_vr must be positive times (value '0.0, 0.4'); allowed: > 0 s" in text


def started(pressure_all=1000.0):
    """(cgs) From a given state, no inflow: 1. FLOW 0 -> BloodVessel (R 100, C 1e-4) -> RESISTANCE 900 to 0, every
    pressure at ``pressure_all``, its outflow pressure_all / 900; 2. PRESSURE 0 -> BloodVessel (R 100, L 1) -> RCR (Rp 100, C 1e-4, Rd 900, Pd 0), its
    C at pressure_c 500 and its vessel's flow 2 (its pressures consistent: 0 at the inlet, 500 + 100 x 2 at the outlet)."""
    bcs = [flow("IN1", [0.0] * 3), {"bc_name": "OUT1", "bc_type": "RESISTANCE", "bc_values": {"R": 900.0, "Pd": 0.0}},
           pressure("IN2", [0.0] * 3), {"bc_name": "OUT2", "bc_type": "RCR", "bc_values": {"Rp": 100.0, "C": 1e-4, "Rd": 900.0,
                                                                                      "Pd": 0.0}}]
    vessels = [vessel(1, "BloodVessel", {"R_poiseuille": 100.0, "C": 1e-4}, {"inlet": "IN1", "outlet": "OUT1"}),
               vessel(2, "BloodVessel", {"R_poiseuille": 100.0, "L": 1.0}, {"inlet": "IN2", "outlet": "OUT2"})]
    return {"boundary_conditions": bcs, "vessels": vessels,
            "initial_condition": {"pressure_all": pressure_all, "pressure_c:OUT2": 500.0, "flow:branch2_seg0:OUT2": 2.0,
                                  "flow:IN2:branch2_seg0": 2.0, "pressure:IN2:branch2_seg0": 0.0,
                                  "pressure:branch2_seg0:OUT2": 700.0,
                                  "flow:branch1_seg0:OUT1": pressure_all / 900.0},
            "simulation_parameters": {"number_of_cardiac_cycles": 1, "number_of_time_pts_per_cardiac_cycle": 2001,
                                      "steady_initial": False}}


@pytest.mark.simulator
def test_an_initial_condition_starts_the_deck_where_svzerodsolver_starts():
    require_ngspice()
    import math

    from generator.studies import svzerod_cases as sc

    config = started()
    tree = svzerod.to_tree(config)
    assert dict(tree.initial) == pytest.approx({"C_branch1_seg0": 100.0, "L_branch2_seg0": 2e-6, "C_OUT2": 50.0})  # SI
    t, series = sc.deck_series(tree, 2000, 1)
    # 1: the vessel's C (1000) empties through R 900 alone (no inflow): P_in = 1000 exp(-t / 0.09), in cgs
    p_in = series["branch1_seg0"]["pressure_in"]
    for when in (0.0, 0.09, 0.2):
        assert float(np.interp(when, t, p_in)) == pytest.approx(1000.0 * math.exp(-when / 0.09), rel=1e-4)
    # 2: the L's 2 cm^3/s at the start, falling at (0 - 500 - (100 + 100) 2) / L = -900 cm^3/s^2 (the deck's first
    # output point is its first step)
    assert series["branch2_seg0"]["flow_out"][0] == pytest.approx(2.0 - 900.0 * t[0], rel=1e-5)  # to first order in t
    # svZeroDSolver from the same state: its integrator starts with every derivative 0 (the file gives no
    # initial_condition_d; measured: 4 % of the flow at its first step), an error that decays; from 0.05 s on
    # within 1e-3 of each quantity's largest magnitude (measured 5.7e-4)
    pytest.importorskip("svzerod")
    result = svzerod.run(config)
    for name, rows in result[result["time"] >= 0.05].groupby("name"):
        for q in sc.QUANTITIES:
            scale = max(float(result[q].abs().max()), 1e-30)
            diff = np.abs(np.interp(rows["time"], t, series[name][q]) - rows[q].to_numpy()) / scale
            assert float(diff.max()) < 1e-3, (name, q)


def test_an_initial_condition_it_cannot_map_is_refused_by_name():
    config = started()
    config["initial_condition"]["Vc:ventricle"] = 96.07
    config["boundary_conditions"][1] = {"bc_name": "OUT1", "bc_type": "CORONARY", "bc_values": {
        "Ra1": 100.0, "Ra2": 100.0, "Rv1": 100.0, "Ca": 1e-4, "Cc": 1e-4, "Pim": [0.0, 0.0], "t": [0.0, 1.0], "P_v": 0.0}}
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert ("svZeroDSolver initial_condition: an initial state with a CORONARY outlet is not mapped (its volume_im and "
            "Ca) (value 'OUT1')") in text
    assert "svZeroDSolver initial_condition: variables the import does not map onto the deck (value 'Vc:ventricle')" in text


def test_an_inlet_that_is_no_flow_or_pressure_and_a_varying_parameter_without_t_are_refused():
    config = networks()
    config["boundary_conditions"][0] = {"bc_name": "IN0", "bc_type": "RESISTANCE", "bc_values": {"R": 1.0, "Pd": 0.0}}
    del config["boundary_conditions"][5]["bc_values"]["t"]  # DRAW: Q over t, its t gone
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert ("svZeroDSolver boundary_conditions: the import needs inflows FLOW or PRESSURE at vessels' inlets (at least "
            "one) (value 'RESISTANCE, FLOW, PRESSURE, FLOW, FLOW, FLOW, FLOW'); allowed: FLOW, PRESSURE") in text
    assert "svZeroDSolver boundary condition DRAW: parameters missing (value 't'); allowed: Q, t" in text
