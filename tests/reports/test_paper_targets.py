"""The paper's targets (data/paper_targets.csv) as tests, for the default model
(paper convention, default valve set). Two targets are known not to be reached;
they are strict expected failures, so they fail the moment the model reaches them
and the expectation has to be updated."""

import pytest

from generator.model import data
from generator.reports import validate

pytestmark = pytest.mark.simulator

TARGETS = {t.name: t for t in data.load_targets()}
DEFAULT = ("paper", "default")
NOT_REACHED = {
    "aorta_diastolic_mmhg": "62.9 mmHg: Table 1's arterial compliance (1.09 ml/mmHg with the arterioles) "
                            "cannot hold 68 mmHg at 100 ml/s with a physiological ejection "
                            "(docs/reconstruction.md 5)",
}


def summary(validation_runs):
    return validation_runs["runs"][DEFAULT].summary


@pytest.mark.parametrize("name", [n for n in TARGETS if n not in NOT_REACHED])
def test_numeric_target(validation_runs, name):
    t = TARGETS[name]
    value = validate.value_of(summary(validation_runs), name)
    assert abs(t.error(value)) <= t.allowed(), f"{name}: {value:.4g} {t.unit}, paper {t.value:g} ± {t.allowed():g}"


@pytest.mark.parametrize("name", sorted(NOT_REACHED))
def test_target_known_not_reached(validation_runs, name):
    t = TARGETS[name]
    value = validate.value_of(summary(validation_runs), name)
    if abs(t.error(value)) > t.allowed():
        pytest.xfail(f"{name} = {value:.4g}: {NOT_REACHED[name]}")
    pytest.fail(f"{name} = {value:.4g} now meets the paper's {t.value:g} ± {t.allowed():g}: "
                "remove it from NOT_REACHED and update docs/reconstruction.md 5")


def test_aortic_two_peaks_known_not_reached(validation_runs):
    s = summary(validation_runs)
    if not s["aorta_two_peaks"]:
        pytest.xfail(f"{s['aorta_peaks']} peak: without inertia (paper convention, L in uH) the aorta follows "
                     "the single-peaked ventricle (docs/validation.md)")
    pytest.fail("the aortic pressure now has two peaks: turn this into a plain test")


def test_heart_rate_is_exact(validation_runs):
    """The paper's 1.219 Hz, read off the simulated beat (the time between two aortic valve
    openings), within one output step: not the input echoed back."""
    s = summary(validation_runs)
    period = 1 / 1.219
    assert abs(s["measured_period_s"] - period) <= period / s["steps_per_beat"]


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_larger_lv_capacitor_gives_larger_output(validation_runs, convention):
    sweep = validation_runs["sweeps"][convention]
    factors = [f for f, _, _ in sweep]
    assert min(factors) <= 0.7 and max(factors) >= 1.3  # at least +-30 % of 25 uF
    outputs = [co for _, _, co in sweep]
    assert all(b > a for a, b in zip(outputs, outputs[1:])), outputs


@pytest.mark.parametrize("config", validate.CONFIGS)
def test_sd41_valves_competent(validation_runs, config):
    s = validation_runs["runs"][config].summary
    for valve in ("aortic", "mitral"):
        assert s["valves"][valve]["regurgitant_fraction"] < 0.01, (config, valve)


def test_tricuspid_and_pulmonary_measured_for_both_sets(validation_runs):
    runs = validation_runs["runs"]
    default, paper = runs[("paper", "default")].summary["valves"], runs[("paper", "paper")].summary["valves"]
    # 120NQ045 leaks (its 228.7 kOhm shunt) but stays below breakdown: a few per cent
    assert 0.01 < default["tricuspid"]["regurgitant_fraction"] < 0.10
    # QSCH5545 breaks down at 8 V: the paper's pulmonary valve regurgitates, SD41 does not
    assert paper["pulmonary"]["regurgitant_fraction"] > 0.10
    assert default["pulmonary"]["regurgitant_fraction"] < 0.01
