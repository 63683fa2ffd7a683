"""The page's controls -> the model (generator.app.settings) and its key numbers (numbers): no simulator, no Panel."""

from __future__ import annotations

import html

import pytest

from generator.app import numbers, settings
from generator.errors import InputError
from generator.model.model import Model


@pytest.fixture(scope="module")
def physio() -> Model:
    return Model.physiological()


def test_the_base_settings_give_the_base_model_itself(physio):
    s = settings.defaults(physio)
    assert s.heart_rate_bpm == pytest.approx(73.1)  # 1.219 Hz, shown in beats per minute
    assert settings.model_of(physio, s) is physio


def test_each_control_makes_its_change(physio):
    s = settings.defaults(physio).replace(heart_rate_bpm=90, stiffness_factor=2, stenosis_vessel="r_int_carotid",
                                          stenosis_percent=70, valve="aortic", valve_resistance_pa_s_per_ml=20,
                                          peripheral_resistance_factor=1.4, contractility_factor=1.3)
    m = settings.model_of(physio, s)
    assert m.heart_rate_hz == pytest.approx(1.5)  # 90 bpm in Hz, as the model takes it
    assert m.changes == ("heart rate 1.5 Hz (was 1.219)",
                         "stiffening x 2 of asc_aorta, thoracic_aorta, abdominal_aorta_1, abdominal_aorta_2",
                         "stenosis of r_int_carotid: 70 % of the area over 1 of its length",
                         "aortic valve stenosis: + 20 Pa s/ml", "bed resistance x 1.4 of every bed",
                         "left ventricular contractility (Ees) x 1.3")
    leak = settings.model_of(physio, settings.defaults(physio).replace(valve="mitral", valve_lesion="regurgitation",
                                                                        valve_resistance_pa_s_per_ml=150))
    assert leak.changes == ("mitral valve regurgitation: leak of 150 Pa s/ml",)


def test_a_value_the_model_refuses_is_an_input_error_naming_it(physio):
    with pytest.raises(InputError, match="peripheral resistance.*11.5"):
        settings.model_of(physio, settings.defaults(physio).replace(peripheral_resistance_factor=11.5))
    with pytest.raises(InputError, match="did you mean 70 %"):
        settings.model_of(physio, settings.defaults(physio).replace(stenosis_vessel="r_int_carotid", stenosis_percent=0.7))


def test_the_paper_model_has_no_contractility_and_says_why():
    paper = Model.default()
    assert not settings.has_contractility(paper) and settings.has_contractility(Model.physiological())
    assert "pressure sources" in settings.CONTRACTILITY_NOTE
    with pytest.raises(InputError, match="pressure sources"):
        settings.model_of(paper, settings.defaults(paper).replace(contractility_factor=1.2))


def test_an_unknown_model_is_refused():
    with pytest.raises(InputError, match="unknown model.*physiological, paper"):
        settings.base_model("physio")


def test_the_bands_are_the_models_own_targets():
    paper = {r.name: (r.low, r.high) for r in numbers.rows("paper")}
    assert paper["aorta_systolic_mmhg"] == (118, 122)  # data/paper_targets.csv: 120 +- 2
    assert paper["cardiac_output_ml_s"] == pytest.approx((98, 102))  # 100 +- 2 %
    physio = {r.name: (r.low, r.high) for r in numbers.rows("physiological")}
    assert physio["aortic_root_systolic_mmhg"] == (115, 125)  # data/physiological/targets.csv
    assert physio["aorta_systolic_mmhg"] == (None, None)  # shown for every model, no band of its own
    summary = {"aorta_systolic_mmhg": 121.5, "aorta_diastolic_mmhg": 68.0, "cardiac_output_ml_s": 90.0}
    html = numbers.table_html("paper", summary, None)
    assert "id='hs-aorta_systolic_mmhg' data-value='121.5'" in html
    assert html.count("in band") == 2 and html.count("outside") == 1  # 121.5 in 118-122, 68 in 66-70; 90 outside 98-102


@pytest.mark.parametrize("make", [Model.default, Model.physiological])
def test_the_page_and_the_notebook_show_one_list_of_key_numbers(make):
    """The page's rows (numbers.PHYSIOLOGICAL_KEYS and ALWAYS) and the notebook's (display.KEY_NUMBERS) were two
    lists of the same kind that had drifted apart (the page showed Zc and the atria, the notebook the ventricles):
    one list, display.KEY_NUMBERS, each row read the same way and beside the same band in both views."""
    import re
    import types

    from generator.simulation import display
    from generator.simulation.summary import _synthetic_summary

    model = make()
    summary = _synthetic_summary(model)
    page = [r for r in numbers.rows(model.variant.name) if r.value(summary) is not None]
    notebook = display.solution_html(types.SimpleNamespace(summary=summary, model=model))
    labels = re.findall(r"<td style='text-align:left'>([^<]*)</td>", notebook)
    assert labels == [r.label for r in page] and len(labels) >= 10
    for r in page:
        band = "" if r.low is None else f"<td title='{html.escape(r.source, quote=True)}'>{r.low:.4g} to {r.high:.4g}"
        assert f"<td style='text-align:left'>{r.label}</td><td>{r.value(summary):.4g}</td><td>{r.unit}</td>{band}" \
            in notebook, r.name
    if model.variant.name == "physiological":
        assert {"characteristic_impedance_mmhg_s_per_ml", "lv_max_mmhg", "right_atrium_mean_mmhg"} <= {r.name for r in page}
