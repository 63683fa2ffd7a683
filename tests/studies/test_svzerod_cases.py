"""svZeroDSolver's own test cases (tests/data/svzerod_cases/, BSD-3-Clause, SOURCE.md) as a peer check
(generator/studies/svzerod_cases.py): every case gets a verdict; the cases the import reads run in
ngspice and agree with svZeroDSolver's stored results."""

import pytest

from conftest import ROOT
from generator.studies import svzerod_cases as sc
from simulators import require_ngspice

pytestmark = pytest.mark.simulator
pytest.importorskip("svzerod")

CASES = ROOT / "tests" / "data" / "svzerod_cases"


@pytest.fixture(scope="module")
def rows():
    require_ngspice()
    return {r["case"]: r for r in sc.run_all(CASES)}


def test_every_case_of_the_suite_has_a_verdict(rows):
    assert set(rows) == {p.stem for p in (CASES / "cases").glob("*.json")}
    assert len(rows) >= 40
    assert all(r["verdict"] for r in rows.values())
    assert "calibration_parameters" in rows["steadyFlow_calibration"]["verdict"]  # unsupported sections are named
    assert rows["pulsatileFlow_R_RCR_mismatchPeriod"]["verdict"] == (  # svZeroDSolver's own refusal
        "not run: Inconsistent cardiac cycle period defined in parameters (svZeroDSolver refuses it too) "
        "(1 s: INFLOW; 1.2 s: simulation_parameters.cardiac_period)")


def test_at_least_eight_cases_run_and_the_steady_and_rcr_ones_pass(rows):
    ran = [r for r in rows.values() if "ngspice" in r]
    assert len(ran) >= 8
    expected = [c for c in rows if c.startswith("steadyFlow_") and "ngspice" in rows[c]] + [
        "pulsatileFlow_R_RCR", "pulsatileFlow_R_RCR_variable", "pulsatileFlow_R_coronary",
        "pulsatileFlow_R_coronary_cycle_error", "pulsatileFlow_R_coronary_varres"]  # steadyFlow_confluenceR_R: two inflows
    assert len(expected) >= 10 and {"steadyFlow_R_coronary", "steadyFlow_confluenceR_R",
                                     "steadyFlow_blood_vessel_junction"} <= set(expected)
    failed = {c: (rows[c]["verdict"], rows[c]["ngspice"]) for c in expected if rows[c]["verdict"] != "pass"}
    assert not failed, failed
    # svZeroDSolver run here reproduces its own stored results
    assert all(rows[c]["svzerod"] < 1e-6 for c in expected)


def test_the_crl_case_runs_and_differs_only_in_its_inflow_by_the_pwl_slope(rows):
    """pulsatileFlow_CRL (BloodVesselCRL, a PRESSURE inflow, a FLOW outlet): pressures and the outflow agree;
    the inflow Q_out + C dP_in/dt differs by the slope of the inlet pressure's linear pieces (docs/verification.md)."""
    row = rows["pulsatileFlow_CRL"]
    assert row["svzerod"] < 1e-6
    assert max(row["ngspice"][q] for q in ("pressure_in", "pressure_out", "flow_out")) <= sc.TOLERANCE
    assert sc.TOLERANCE < row["ngspice"]["flow_in"] < 3e-3


def test_valve_and_chamber_cases_run_and_reach_svzerodsolver_refined(rows):
    """valve_tanh, chamber_elastance_inductor (ValveTanh, ChamberElastanceInductor) and the closed loops
    piecewise_Chamber_and_Valve (PiecewiseValve, LinearElastanceChamber, initial_condition) and closed_loop_two_hill
    (its vessels BloodVesselCRL) run; they differ from the
    stored results by svZeroDSolver's own step: against it run here with REFINE x the points
    the pressures and volume agree within the tolerance and the flows' difference shrinks (docs/verification.md)."""
    for case in ("valve_tanh", "chamber_elastance_inductor", "piecewise_Chamber_and_Valve", "closed_loop_two_hill"):
        row = rows[case]
        assert "ngspice" in row and row["svzerod"] < 1e-6, row
        refined = row["deck_vs_refined_svzerod"]
        assert refined["pressure"] <= sc.TOLERANCE and refined.get("Vc", 0.0) <= sc.TOLERANCE, row
        assert refined["flow"] < row["ngspice"]["flow"] / 5, row
    assert "ChamberSphere" in rows["chamber_sphere"]["verdict"]
    # read (its BloodVesselRC a segment, chambers, valves), not solved: ngspice's own reason is the verdict (at the
    # mitral valve's opening, t = 0.428 s; docs/svzerod.md)
    assert rows["closedLoopHeart_singleVessel_decomposed"]["verdict"].startswith("ngspice fails: doAnalyses: TRAN:  Timestep too small")


def test_the_closed_loop_heart_cases_differ_from_their_stored_results_by_svzerodsolvers_step(rows):
    """closedLoopHeart_singleVessel (ClosedLoopHeartAndPulmonary, ClosedLoopRCR) and _withCoronaries (also
    ClosedLoopCoronaryLeft/Right; svZeroDSolver's 100 points a cycle): the stored results are off the deck by > 5 %;
    svZeroDSolver run here with REFINE x the points agrees with the deck within a tenth of the tolerance, so the
    difference is svZeroDSolver's step. _mistmatchPeriod: its own refusal."""
    for case in ("closedLoopHeart_singleVessel", "closedLoopHeart_withCoronaries"):
        row = rows[case]
        assert row["svzerod"] < 1e-6 and row["verdict"] == "differs", row
        assert min(row["ngspice"].values()) > 0.05, row
        assert max(row["deck_vs_refined_svzerod"].values()) <= sc.TOLERANCE / 10, row
    assert rows["closedLoopHeart_singleVessel_mistmatchPeriod"]["verdict"] == (
        "not run: Inconsistent cardiac cycle period defined in parameters (svZeroDSolver refuses it too) "
        "(1.0169 s: ClosedLoopHeartAndPulmonary; 0.67 s: simulation_parameters.cardiac_period)")
    assert "coupling to an external solver" in rows["coupledBlock_closedLoopHeart_singleVessel"]["verdict"]
