"""The page object without a browser (as a notebook holds it): hs.explore returns a Panel layout."""

from __future__ import annotations

import time

import pytest

import generator as hs
from simulators import require_ngspice

pn = pytest.importorskip("panel")
pytestmark = pytest.mark.simulator


def _until(page, stage: str, timeout_s: float = 300) -> None:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        page.poll()
        if "data-stage='" + stage + "'" in page.status.object:
            return
        time.sleep(0.05)
    pytest.fail(f"no {stage} on the page: {page.status.object}")


@pytest.fixture(scope="module")
def paper_page():
    require_ngspice()
    layout = hs.explore("paper")
    assert isinstance(layout, pn.layout.Column)
    page = layout.explorer
    _until(page, "steady")
    yield page
    page.close()


def test_the_paper_page_shows_its_numbers_and_has_no_contractility(paper_page):
    page = paper_page
    assert page.contractility.disabled and "pressure sources" in page.contractility_note.object
    systolic = page.shown.solution.summary["aorta_systolic_mmhg"]
    assert f"id='hs-aorta_systolic_mmhg' data-value='{systolic!r}'" in page.numbers.object
    assert "118 - 122" in page.numbers.object  # the paper's 120 +- 2 mmHg
    assert not page.results_download.disabled and not page.alert.visible


def test_a_change_runs_and_a_bad_value_is_a_message(paper_page):
    page = paper_page
    before = page.shown.solution.summary["aorta_systolic_mmhg"]
    page.stiffness.value = 2.0
    assert page.results_download.disabled  # nothing to download while it runs
    _until(page, "steady")
    assert page.shown.solution.model.changes == (
        "stiffening x 2 of asc_aorta, thoracic_aorta, abdominal_aorta_1, abdominal_aorta_2",)
    assert page.shown.solution.summary["aorta_systolic_mmhg"] > before + 1  # a stiffer aorta: a higher systole
    page.heart_rate.value = 250.0  # 4.17 Hz: beyond 0.5 to 3.5 Hz
    assert page.alert.visible and "heart rate" in page.alert.object and "Traceback" not in page.alert.object
    assert "data-stage='error'" in page.status.object


def test_another_valve_lesion_runs_once_with_its_own_severity(paper_page):
    page = paper_page
    page.heart_rate.value = settings_defaults(page).heart_rate_bpm  # back from the refused value
    page.stiffness.value = 1.0
    page.valve.value = "mitral"
    assert page.submitted.changes == ("mitral valve stenosis: + 20 Pa s/ml",)
    generation = page.generation
    page.lesion.value = "regurgitation"
    assert page.generation == generation + 1 and page.valve_r.value == 150
    assert page.submitted.changes == ("mitral valve regurgitation: leak of 150 Pa s/ml",)
    _until(page, "steady")
    assert page.shown.solution.model.changes == ("mitral valve regurgitation: leak of 150 Pa s/ml",)


def settings_defaults(page):
    from generator.app import settings

    return settings.defaults(page.base)


def test_switching_the_model_resets_the_controls_and_the_baseline():
    require_ngspice()
    page = hs.explore("physiological").explorer
    try:
        _until(page, "steady")
        assert not page.contractility.disabled
        page.peripheral.value = 1.2
        page.model_select.value = "paper"
        assert page.peripheral.value == 1.0 and page.contractility.disabled and page.submitted.changes == ()
        _until(page, "steady")
        assert page.shown.solution.model.variant.name == "paper" and page.baseline is page.shown
        assert "118 - 122" in page.numbers.object  # the paper's bands now
    finally:
        page.close()
