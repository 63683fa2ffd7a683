"""Figures of many runs (sweep, cohort, sensitivity) and their labels, read off the matplotlib Figure:
one axis per quantity, labels in words with their units, no offset on the ticks, the legend outside."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from generator.results import labels
from generator.results.plots import plt

STENOSIS = "stenosis.r_int_carotid.area_reduction_percent"


@pytest.fixture
def captured(monkeypatch):
    """The Figures a study saves (``plots.save_figure``, ``plots.png_bytes``), kept instead of written."""
    from generator.results import plots

    kept = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, path: kept.append(fig) or path)
    monkeypatch.setattr(plots, "png_bytes", lambda fig, dpi=110: kept.append(fig) or b"")
    return kept


def sweep_figure(captured, rows, parameters, title):
    from generator.studies import compare

    compare.sweep_figure(rows, [(p, None) for p in parameters], "sweep.png", title)
    return captured[-1]


def drawn(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def offsets(fig) -> list[str]:
    """Every axis' offset text ("+1.356e1"), after drawing; empty strings where there is none."""
    drawn(fig)
    return [a.get_offset_text().get_text() for ax in fig.axes for a in (ax.xaxis, ax.yaxis)]


def legends_clear_of_axes(fig) -> None:
    renderer = drawn(fig)
    found = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert found, "no legend"
    for legend in found:
        box = legend.get_window_extent(renderer)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(renderer)), (legend, ax.get_ylabel())


@pytest.mark.parametrize("key, text", [
    ("aorta_systolic_mmhg", "aortic systolic pressure (mmHg)"),
    ("cardiac_output_ml_s", "cardiac output (ml/s)"),
    ("r_int_carotid_flow_ml_s", "r_int_carotid mean flow (ml/s)"),
    ("asc_aorta_mean_mmhg", "asc_aorta mean pressure (mmHg)"),
    ("vessels.asc_aorta.pulse_mmhg", "asc_aorta pulse pressure (mmHg)"),
    ("flow_share_percent.brain", "brain share of the output (%)"),
    ("pwv_cf_m_s", "carotid-femoral pulse wave velocity (m/s)"),
    ("aortic_root_pulse_mmhg", "central (aortic root) pulse pressure (mmHg)"),
    ("lv_ejection_fraction", "left ventricular ejection fraction"),
    (STENOSIS, "stenosis r_int_carotid: area reduction (%)"),
    ("heart_rate_hz", "heart rate (Hz)"),
])
def test_a_summary_key_reads_as_words_with_its_unit_from_its_name(key, text):
    assert labels.label(key) == text


def test_a_setting_names_its_value_with_its_unit():
    assert labels.setting("heart_rate_hz", 1.5) == "heart rate = 1.5 Hz"
    assert labels.setting("lv_ejection_fraction", 0.6) == "left ventricular ejection fraction = 0.6"


def sweep_rows(second: bool = False) -> list[dict]:
    """A sweep's rows as run_points makes them: an output near 100 ml/s, a carotid flow near 7 ml/s,
    a mean pressure that moves in its fifth digit (which matplotlib would show with an offset), a failed point."""
    rows = []
    for hr in ((1.0, 1.5) if second else (1.2,)):
        for s in (0, 50, 70, 90):
            row = {STENOSIS: s}
            if second:
                row["heart_rate_hz"] = hr
            row.update(steady_state=True, plausible=True, cardiac_output_ml_s=99.8 + hr - s * 1e-4,
                       aorta_mean_mmhg=13.56 + s * 1e-6, r_int_carotid_mean_mmhg=90.2, r_int_carotid_flow_ml_s=7.0 - s / 20,
                       r_ext_carotid_flow_ml_s="", error="")
            rows.append(row)
    rows.append({**rows[0], STENOSIS: 95, "cardiac_output_ml_s": "", "aorta_mean_mmhg": "", "r_int_carotid_mean_mmhg": "",
                 "r_int_carotid_flow_ml_s": "", "steady_state": "", "plausible": "", "error": "refused"})
    return rows


def test_a_sweep_has_one_axis_per_quantity_each_labelled_with_its_unit_and_no_offset(captured):
    fig = sweep_figure(captured, sweep_rows(), [STENOSIS], "carotid stenosis")
    ylabels = [ax.get_ylabel() for ax in fig.axes]
    # the output (~100 ml/s) and the carotid flow (~7 ml/s) on axes of their own; the site without a flow left out
    assert ylabels == ["cardiac output (ml/s)", "aortic mean pressure (mmHg)", "r_int_carotid mean pressure (mmHg)",
                       "r_int_carotid mean flow (ml/s)"]
    assert all(len(ax.get_lines()) == 1 for ax in fig.axes)
    assert [len(ax.get_lines()[0].get_xdata()) for ax in fig.axes] == [4] * 4  # the failed point not drawn
    assert {ax.get_xlabel() for ax in fig.axes} == {"stenosis r_int_carotid: area reduction (%)"}
    assert offsets(fig) == [""] * 8
    assert fig.get_suptitle() == "carotid stenosis (1 of 5 points failed)"
    assert not fig.legends  # one parameter: the axis labels say it all
    plt.close(fig)


def test_a_two_parameter_sweep_names_each_line_in_a_legend_beside_the_axes(captured):
    fig = sweep_figure(captured, sweep_rows(second=True), [STENOSIS, "heart_rate_hz"], "")
    assert len(fig.axes) == 4
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["heart rate = 1 Hz", "heart rate = 1.5 Hz"]
    assert all(len(ax.get_lines()) == 2 for ax in fig.axes)
    legends_clear_of_axes(fig)
    assert offsets(fig) == [""] * 8
    plt.close(fig)


def test_the_cohort_figure_labels_its_axes_in_words_and_leaves_out_age_panels_without_ages(captured):
    from generator.studies import cohort

    rows = [{"aortic_root_pulse_mmhg": 40.0 + i, "aorta_mean_mmhg": 13.56 + i * 1e-5, "cardiac_output_ml_s": 100.0 - i,
             "pwv_cf_m_s": 7.0, "flow_share_percent.brain": 12.0, "error": ""} for i in range(6)]
    cohort.figure(SimpleNamespace(rows=rows, cohort=SimpleNamespace(name="spread")))
    fig = captured[-1]
    assert [ax.get_xlabel() for ax in fig.axes] == ["central (aortic root) pulse pressure (mmHg)",
                                                    "aortic mean pressure (mmHg)", "cardiac output (ml/s)"]
    assert offsets(fig) == [""] * 6
    plt.close(fig)
    aged = [dict(r, age_years=30.0 + 5 * i) for i, r in enumerate(rows)]
    cohort.figure(SimpleNamespace(rows=aged, cohort=SimpleNamespace(name="adults")))
    fig = captured[-1]
    assert len(fig.axes) == 6
    assert [ax.get_ylabel() for ax in fig.axes[3:]] == ["carotid-femoral pulse wave velocity (m/s)",
                                                        "central (aortic root) pulse pressure (mmHg)",
                                                        "brain share of the output (%)"]
    assert {ax.get_xlabel() for ax in fig.axes[3:]} == {"age (years)"}
    plt.close(fig)


def test_the_sensitivity_figure_titles_each_output_in_words_and_names_its_index(captured):
    from generator.studies import sensitivity

    outputs = ("aortic_root_pulse_mmhg", "cardiac_output_ml_s")
    index = {"S1": [0.5, 0.2], "S1_conf": [0.1, 0.1], "ST": [0.6, 0.3], "ST_conf": [0.1, 0.1],
             "mu_star": [2.0, 1.0], "mu_star_conf": [0.5, 0.5]}
    for method, xlabels in (("sobol", ["Sobol index", "Sobol index"]), ("morris", ["Morris mu* (mmHg)", "Morris mu* (ml/s)"])):
        study = SimpleNamespace(name="s", method=method, outputs=outputs,
                                parameters=[("heart_rate_hz", 1.0, 1.5), ("stressed_volume_ml", 500, 900)])
        sensitivity.figure(SimpleNamespace(study=study, rows=[{}] * 8, indices={o: index for o in outputs}))
        fig = captured[-1]
        assert [ax.get_title() for ax in fig.axes] == ["central (aortic root) pulse pressure (mmHg)", "cardiac output (ml/s)"]
        assert [ax.get_xlabel() for ax in fig.axes] == xlabels
        plt.close(fig)
