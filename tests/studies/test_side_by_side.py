"""The side-by-side check (generator/studies/side_by_side.py): the exported open-loop tree in
svZeroDSolver against hemospice's ngspice run of the same network, on both models, at the root, a
carotid, a radial, the femoral and a tibial. The tolerance comes from each solver's own step halving
(``SideBySide.tolerance``), not from the result."""

import pytest

from generator.formats import svzerod
from generator.model.model import Model
from generator.studies import side_by_side as sbs
from simulators import require_ngspice

pytestmark = pytest.mark.simulator
pytest.importorskip("svzerod")

# each solver's two runs: steps a beat, then twice that; 2 beats from rest (both follow one trajectory)
STEPS = {"paper": 1000, "physiological": 2000}
BEATS = 2


@pytest.fixture(scope="module", params=["paper", "physiological"])
def result(request):
    require_ngspice()
    model = Model.default() if request.param == "paper" else Model.physiological()
    tree = svzerod.tree_of(model)
    return sbs.compare(tree, {s: STEPS[request.param] for s in sbs.SOLVERS}, beats=BEATS, max_runs=2)


def test_svzerod_agrees_with_ngspice_within_the_convergence_tolerance(result):
    agree, tol = result.agreement, result.tolerance
    assert set(agree) == {(site, q) for site in sbs.SITES for q in ("pressure_mmhg", "flow_ml_s")}
    outside = {key: (round(d, 5), round(tol[key], 5)) for key, d in agree.items() if d > tol[key]}
    assert not outside, outside
    assert result.within()


def test_the_tolerance_is_small_against_the_pulse(result):
    """The tolerance is no blanket: under 3 % of each waveform's pulse at these steps (a wrong unit or a
    missing element differs by far more; docs/verification.md has the converged runs, within 0.5 %)."""
    span = sbs.pulse(result.ladders["svzerod"].finest)
    wide = {key: round(tol / span[key], 4) for key, tol in result.tolerance.items() if tol >= 0.03 * span[key]}
    assert not wide, wide


def test_both_solvers_see_a_pulse(result):
    for solver in sbs.SOLVERS:
        run = result.ladders[solver].finest
        root = run.pressure_mmhg["asc_aorta"]
        assert root.max() - root.min() > 20.0, solver  # mmHg: an arterial pulse, not a flat line
        assert run.flow_ml_s["r_femoral"].max() > 1.0, solver
