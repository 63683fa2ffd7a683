"""A CORONARY outlet imported (generator/formats/svzerod.py -> open_tree.Coronary) against svZeroDSolver
on a small case of our own: two vessels, a junction, one coronary outlet, a pulsatile flow (cgs).
The tolerance is each solver's own step halving (as generator/studies/side_by_side.py): a run's
change when its step is halved bounds the finer run's error, so the two finer runs may differ by
MARGIN x (the sum of both changes), plus FLOOR of the pulse (the solvers' own tolerances)."""

import copy

import numpy as np
import pytest

from generator.formats import svzerod
from generator.studies import side_by_side as sbs
from generator.studies import svzerod_cases as sc
from simulators import require_ngspice

pytestmark = pytest.mark.simulator
pytest.importorskip("svzerod")

PERIOD, BEATS, STEPS = 1.0, 8, 200  # steps a beat of the coarser run; the finer has twice
GRID = np.linspace(0.0, PERIOD, 201)
SITES = (("v0", "pressure_in"), ("v1", "pressure_out"), ("v1", "flow_out"))  # the root; the coronary's inlet


def two_vessels_and_a_coronary(steps: int) -> dict:
    t = np.linspace(0.0, PERIOD, 101)
    q = 2.0 + 8.0 * np.maximum(np.sin(2 * np.pi * t / PERIOD), 0.0)
    q[-1] = q[0]
    vessel = lambda i, values, bcs: {"vessel_id": i, "vessel_name": f"v{i}", "vessel_length": 1.0,
                                     "zero_d_element_type": "BloodVessel", "zero_d_element_values": values,
                                     "boundary_conditions": bcs}
    return {"boundary_conditions": [
        {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": q.tolist(), "t": t.tolist()}},
        {"bc_name": "COR", "bc_type": "CORONARY", "bc_values": {"Ra1": 300.0, "Ra2": 500.0, "Rv1": 200.0, "Ca": 2e-4,
                                                                "Cc": 5e-4, "Pim": [2000.0, 2000.0], "t": [0.0, PERIOD],
                                                                "P_v": 500.0}}],
        "junctions": [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [0], "outlet_vessels": [1]}],
        "simulation_parameters": {"number_of_cardiac_cycles": BEATS, "number_of_time_pts_per_cardiac_cycle": steps + 1,
                                  "output_all_cycles": False, "steady_initial": False},
        "vessels": [vessel(0, {"R_poiseuille": 100.0, "C": 1e-4, "L": 2.0}, {"inlet": "INFLOW"}),
                    vessel(1, {"R_poiseuille": 200.0, "C": 5e-5, "L": 4.0, "stenosis_coefficient": 5.0}, {"outlet": "COR"})]}


def svzerod_beat(steps: int) -> dict:
    frame = svzerod.run(two_vessels_and_a_coronary(steps))
    out = {}
    for name, q in SITES:
        rows = frame[frame["name"] == name]
        t = rows["time"].to_numpy(dtype=float)
        out[(name, q)] = np.interp(GRID, t - t.min(), rows[q].to_numpy(dtype=float))
    return out


def ngspice_beat(steps: int) -> dict:
    tree = svzerod.to_tree(two_vessels_and_a_coronary(steps))
    t, series = sc.deck_series(tree, steps, BEATS)
    return {(name, q): np.interp((BEATS - 1) * PERIOD + GRID, t, series[name][q]) for name, q in SITES}


def largest(a: dict, b: dict) -> dict:
    return {k: float(np.max(np.abs(a[k] - b[k]))) for k in a}


@pytest.fixture(scope="module")
def runs():
    require_ngspice()
    return {solver: (run(STEPS), run(2 * STEPS)) for solver, run in (("svzerod", svzerod_beat), ("ngspice", ngspice_beat))}


def test_the_case_imports_as_two_segments_and_a_coronary_outlet():
    tree = svzerod.to_tree(two_vessels_and_a_coronary(STEPS))
    assert [s.name for s in tree.segments] == ["v0", "v1"]
    (cor,) = tree.outlets
    # cgs -> SI: 1 dyn/cm^2 = 0.1 Pa, 1 cm^3/s = 1e-6 m^3/s: 1 dyn s/cm^5 = 1e5 Pa s/m^3, 1 cm^5/dyn = 1e-5 m^3/Pa
    assert (cor.ra, cor.ram, cor.rv) == pytest.approx((3e7, 5e7, 2e7))
    assert (cor.ca, cor.cim) == pytest.approx((2e-9, 5e-9))
    assert (cor.pim, cor.pv) == pytest.approx((200.0, 50.0))  # Pa
    assert tree.segments[1].s == pytest.approx(5.0e11)  # 1 dyn s^2/cm^8 = 0.1 Pa / (1e-6 m^3/s)^2 = 1e11 Pa s^2/m^6


def test_ngspice_agrees_with_svzerod_within_the_step_halving_tolerance(runs):
    change = {solver: largest(*pair) for solver, pair in runs.items()}
    fine = {solver: pair[1] for solver, pair in runs.items()}
    agreement = largest(fine["ngspice"], fine["svzerod"])
    span = {k: float(np.ptp(v)) for k, v in fine["svzerod"].items()}
    tol = {k: sbs.MARGIN * (change["ngspice"][k] + change["svzerod"][k]) + sbs.FLOOR * span[k] for k in agreement}
    outside = {k: (agreement[k], tol[k]) for k in agreement if agreement[k] > tol[k]}
    assert not outside, outside
    # no blanket: the tolerance is under 2 % of each waveform's pulse (a wrong R, C or Pv is far more)
    assert all(tol[k] < 0.02 * span[k] for k in tol), {k: tol[k] / span[k] for k in tol}
    assert span[("v0", "pressure_in")] > 1000.0  # dyn/cm^2: a pulse, not a flat line


def test_the_mean_coronary_pressure_is_the_mean_flow_through_its_resistances_by_hand(runs):
    """Periodic state: the mean flow leaves through Ra + Ram + Rv to P_v (the capacitors carry none):
    mean P at the coronary's inlet = P_v + Q_mean (Ra1 + Ra2 + Rv1), in either solver."""
    q = np.asarray(two_vessels_and_a_coronary(STEPS)["boundary_conditions"][0]["bc_values"]["Q"])
    q_mean = float(np.trapezoid(q, np.linspace(0.0, PERIOD, q.size)))
    for solver, (_, fine) in runs.items():
        p_mean = float(np.trapezoid(fine[("v1", "pressure_out")], GRID)) / PERIOD
        assert p_mean == pytest.approx(500.0 + q_mean * 1000.0, rel=2e-3), solver
