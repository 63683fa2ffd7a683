"""A results set's figures, read off the matplotlib Figure of each model's solution (simulated once a
model): labels with units, small multiples for the pressure path with the legend off the data, the
terminal flows adding up to the output, and each model's own references (the paper's levels for the
paper model, the physiological model's target bands for it, never the paper's)."""

from __future__ import annotations

import re

import pytest

from generator.model import units
from generator.model.tables.targets import load_bands
from generator.results import plots
from generator.results.plots import plt

pytestmark = pytest.mark.simulator


@pytest.fixture(scope="module")
def paper():
    from simulators import require_ngspice

    import generator as hs

    require_ngspice()
    return hs.simulate(hs.Model.default())


@pytest.fixture(scope="module")
def physiological():
    from simulators import require_ngspice

    import generator as hs

    require_ngspice()
    return hs.simulate(hs.Model.physiological())


def renderer(fig):
    fig.canvas.draw()
    return fig.canvas.get_renderer()


def legends_clear_of_axes(fig) -> int:
    """Every legend's box is outside every axes' box; returns how many legends there are."""
    r = renderer(fig)
    found = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    for legend in found:
        box = legend.get_window_extent(r)
        for ax in fig.axes:
            assert not box.overlaps(ax.get_window_extent(r)), (ax.get_title(), [t.get_text() for t in legend.get_texts()])
    return len(found)


def path_figure(sol):
    lengths = {v.name: v.properties.length_m * units.CM_PER_M for v in sol.model.data.vessels}
    return plots.draw_path(sol.beat, sol.layout, sol.summary, lengths)


def spans(ax) -> list[tuple[float, float]]:
    """The (low, high) of each horizontal shaded band of the axes (``axhspan``)."""
    out = []
    for p in ax.patches:
        (x0, y0), (x1, y1) = p.get_bbox().get_points()
        if p.get_transform().contains_branch_seperately(ax.transData)[1] and (x0, x1) == (0, 1):
            out.append((round(y0, 6), round(y1, 6)))
    return out


@pytest.mark.parametrize("model", ["paper", "physiological"])
def test_the_pressure_path_is_a_panel_a_vessel_with_units_and_the_legend_off_the_data(model, request):
    sol = request.getfixturevalue(model)
    fig = path_figure(sol)
    panels = [ax for ax in fig.axes if ax.get_title().split(" (")[0] in plots.PATH]
    assert [ax.get_title().split(" (")[0] for ax in panels] == list(plots.PATH)  # one small panel a vessel
    assert all(re.fullmatch(r"\w+ \(\d+ cm\)", ax.get_title()) for ax in panels)
    # the vessel's trace in each; the ascending aorta, grey, behind every other for comparison
    assert [len(ax.get_lines()) for ax in panels] == [1] + [2] * (len(plots.PATH) - 1)
    left = fig.subfigs[0]
    assert left.get_supylabel() == "pressure (mmHg)" and left.get_supxlabel() == "time in the beat (s)"
    profile = [ax for ax in fig.axes if ax not in panels]
    assert len(profile) == 1 and profile[0].get_ylabel() == "pressure (mmHg)"
    assert profile[0].get_xlabel() == "distance from the aortic valve along the path (cm)"
    assert legends_clear_of_axes(fig) == 1
    plt.close(fig)


def numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"[-+]?\d+\.\d+", text)]


def test_the_physiological_terminal_flows_say_where_the_rest_of_the_output_leaves_and_add_up(physiological):
    sol = physiological
    fig = plots.draw_beds(sol.summary, sol.layout)
    ax = fig.axes[0]
    lines = ax.get_title().split("\n")
    terminal, beds, total = numbers(lines[0])
    co, rest, rest_percent = numbers(lines[1])
    by_vessel = numbers(lines[2].split(":", 1)[1])
    assert lines[0].startswith("terminal vessels ") and "beds on vessels that are not terminal" in lines[0]
    assert abs(terminal + beds - total) <= 0.1 + 1e-9  # each rounded to 0.1
    assert abs(total + rest - co) <= 0.05 + 0.005 + 1e-9
    assert abs(sum(by_vessel) - beds) <= 0.05 * (len(by_vessel) + 1)
    assert co == pytest.approx(sol.summary["cardiac_output_ml_s"], abs=0.05)
    assert abs(rest) < 0.01 * co  # what the terminal vessels and the other beds take is the output
    assert beds > 20  # the trunk, internal iliac, vertebral and thigh beds: about a third of the output
    assert "thoracic_aorta" in lines[2] and "r_common_iliac" in lines[2]
    # the bars: one a terminal vessel, then one a bed on another vessel; their heights add up to the total
    heights = [p.get_height() for p in ax.patches]
    assert len(heights) == len(sol.layout.terminal_vessels) + sum(
        1 for v in sol.layout.bed_attach.values() if v not in sol.layout.terminal_vessels)
    assert sum(heights) == pytest.approx(total, abs=0.05)
    assert ax.get_ylabel() == "mean flow (ml/s)"
    assert legends_clear_of_axes(fig) == 1
    plt.close(fig)


def test_the_paper_terminal_flows_are_the_output(paper):
    fig = plots.draw_beds(paper.summary, paper.layout)
    ax = fig.axes[0]
    lines = ax.get_title().split("\n")
    assert lines[0] == f"terminal vessels {sum(paper.summary['terminal_bed_flow_ml_s'].values()):.1f} ml/s: " \
                       "every bed sits at a terminal vessel"
    (terminal,), (co, rest, _) = numbers(lines[0]), numbers(lines[1])
    assert abs(terminal + rest - co) <= 0.055 + 1e-9
    assert len(ax.patches) == len(paper.layout.terminal_vessels)
    plt.close(fig)


def results_figures(sol, monkeypatch, tmp_path) -> dict:
    """Every figure a results set of ``sol`` writes (``plots.write_figures``), by file name, kept as Figures."""
    kept = {}
    monkeypatch.setattr(plots, "save_figure", lambda fig, path: kept.setdefault(path.name, fig) and path)
    paths = plots.write_figures(sol.beats, sol.layout, sol.summary, sol.model.data, tmp_path)
    assert [p.name for p in paths] == list(kept)
    return kept


def test_the_paper_model_draws_the_papers_levels_and_no_bands(paper, monkeypatch, tmp_path):
    figures = results_figures(paper, monkeypatch, tmp_path)
    assert list(figures) == list(plots.FIGURES)
    for name, levels, figure in (("right_ventricle.png", [7, 29], "Fig. 2"), ("left_ventricle.png", [11, 120], "Fig. 4"),
                                 ("ascending_aorta.png", [68, 120], "Fig. 6")):
        ax = figures[name].axes[0]
        assert sorted(line.get_ydata()[0] for line in ax.get_lines() if line.get_linestyle() == "--") == levels
        assert spans(ax) == []
        assert f"paper {figure}: {levels[1]} / {levels[0]}" in ax.get_title()
        assert ax.get_ylabel() == "pressure (mmHg = V)" and ax.get_xlabel() == "time in the last beats (s)"
    plt.close("all")


def test_the_physiological_figures_carry_its_own_target_bands_not_the_papers_levels(physiological, monkeypatch,
                                                                                     tmp_path):
    sol = physiological
    bands = {b.name: b for b in load_bands(plots.resources.PHYSIOLOGICAL_DIR / "targets.csv")}
    root = [(bands[n].low, bands[n].high) for n in plots.ROOT_BANDS]
    figures = results_figures(sol, monkeypatch, tmp_path)
    assert list(figures) == list(plots.FIGURES + plots.PHYSIOLOGY_FIGURES)
    for name in ("right_ventricle.png", "left_ventricle.png", "ascending_aorta.png", "aortic_root.png"):
        ax = figures[name].axes[0]
        assert not [line for line in ax.get_lines() if line.get_linestyle() == "--"], name  # no paper level
        assert "paper" not in ax.get_title() and "physiological model" in ax.get_title()
    for name in ("ascending_aorta.png", "aortic_root.png"):  # the aortic root: its targets
        ax = figures[name].axes[0]
        assert sorted(spans(ax)) == sorted(root)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert f"target aortic root systolic pressure: {root[0][0]:g}-{root[0][1]:g} mmHg" in texts
        assert legends_clear_of_axes(ax.figure) == 1
    loop = figures["pv_loop.png"].axes[0]
    texts = [t.get_text() for t in loop.get_legend().get_texts()]
    assert texts[:2] == ["left ventricle", "right ventricle"]
    assert f"target left ventricular end-diastolic volume: {bands['lv_edv_ml'].low:g}-{bands['lv_edv_ml'].high:g} ml" \
        in texts
    assert (loop.get_xlabel(), loop.get_ylabel()) == ("volume (ml)", "pressure (mmHg)")
    assert legends_clear_of_axes(figures["paths.png"]) == 2
    plt.close("all")


def test_every_axis_of_a_results_set_figure_has_a_unit(paper, physiological):
    figures = [plots.draw_beds(s.summary, s.layout) for s in (paper, physiological)]
    figures += [plots.draw_root(physiological.beat, physiological.layout, physiological.summary),
                plots.draw_paths(physiological.beat, physiological.layout),
                plots.draw_shares(physiological.summary, physiological.model.data.flow_groups),
                plots.draw_pv_loop(physiological.beat, physiological.layout)]
    for fig in figures:
        for ax in fig.axes:
            if ax.get_ylabel():
                assert re.search(r"\((mmHg|ml/s|%|ml|mmHg = V)\)$", ax.get_ylabel()), ax.get_ylabel()
            if ax.get_xlabel():
                assert re.search(r"\((s|ml|cm)\)$", ax.get_xlabel()), ax.get_xlabel()
    plt.close("all")
