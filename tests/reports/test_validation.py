"""docs/validation.md matches a fresh run, and the golden-waveform regression."""

import pytest

from conftest import ROOT
from generator.reports import golden
from generator.reports import validate

pytestmark = pytest.mark.simulator

GOLDEN = ROOT / "tests" / "golden"


def test_validation_doc_matches_fresh_run(dataset, validation_runs):
    fresh = validate.report(dataset, validation_runs)
    committed = (ROOT / "docs" / "validation.md").read_text()
    if fresh != committed:
        diff = [f"  committed: {a}\n  fresh:     {b}" for a, b in zip(committed.splitlines(), fresh.splitlines())
                if a != b]
        pytest.fail("docs/validation.md differs from a fresh run (regenerate with 'make validation'):\n"
                    + "\n".join(diff[:20]))


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_waveforms_match_golden(validation_runs, convention):
    fresh = golden.from_run(validation_runs["runs"][(convention, "default")])
    rows = golden.compare(*golden.load(GOLDEN, convention), *fresh)
    outside = [r for r in rows if not r.ok]
    assert not outside, (f"{convention}: a fresh run differs from tests/golden beyond the tolerances "
                         f"(if the change is meant, regenerate with 'make golden'):\n{golden.table(rows)}")


def test_regression_detects_a_one_mmhg_shift():
    beat, metrics = golden.load(GOLDEN, "paper")
    lines = beat.splitlines()
    shifted = [lines[0]] + [",".join([c.split(",")[0]] + [f"{float(x) + 1.0:.4f}" for x in c.split(",")[1:]])
                            for c in lines[1:]]
    rows = golden.compare(beat, metrics, "\n".join(shifted) + "\n", metrics)
    failing = {(r.what, r.measure) for r in rows if not r.ok}
    # +1 mmHg everywhere: RMS 1 > 0.2, max and min +1 > 0.5 at every site; metrics unchanged
    assert failing == {(s, m) for s in golden.SITES for m in ("RMS (mmHg)", "max (mmHg)", "min (mmHg)")}
    assert "OUTSIDE" in golden.table(rows)
