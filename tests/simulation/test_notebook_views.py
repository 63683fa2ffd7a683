"""Issue 22, notebooks: HTML views of Model, Solution, Comparison and Sweep; their tables as DataFrames;
``sol.metrics`` holding every number of summary.json by one flat name; LV, RV, LA, RA, PA, Ao as site
names; plots whose legend says which model each line is."""

import copy
import dataclasses
import math
import pickle
import sys
import types

import pytest

import generator as hs
from generator.errors import HemospiceError, InputError
from generator.model import sites
from generator.simulation import display
from generator.simulation.named_metrics import Metrics
from generator.simulation.summary import _synthetic_summary, numeric_paths
from generator.studies.compare import Comparison, Sweep, check_sites
from simulators import require_ngspice


def _at(summary, path):
    for part in path.split("."):
        summary = summary[part]
    return summary


@pytest.mark.parametrize("make", [hs.Model.default, hs.Model.physiological])
def test_metrics_hold_every_number_of_the_summary_by_one_flat_name(make):
    summary = _synthetic_summary(make())
    m = Metrics(summary)
    paths = list(numeric_paths(summary))
    assert len(m) == len(paths) > 400
    assert list(m) == [p.replace(".", "_") for p in paths]
    for path in paths:
        flat = path.replace(".", "_")
        assert m[flat] == m[path] == getattr(m, flat) == _at(summary, path), path
        assert m.path_of(flat) == path
    assert set(m) <= set(dir(m))  # tab completion lists them
    assert m.to_dict() == {p.replace(".", "_"): _at(summary, p) for p in paths}
    assert m.pwv_cf_m_s == summary["pwv_cf_m_s"]
    assert m.valves_aortic_regurgitant_fraction == summary["valves"]["aortic"]["regurgitant_fraction"]
    assert m.valves["aortic"] is summary["valves"]["aortic"]  # a group: its nested mapping, as before
    assert "hemospice_version" not in m and "valves" not in m  # text and groups are no numbers
    for copied in (copy.deepcopy(m), pickle.loads(pickle.dumps(m))):
        assert copied.to_dict() == m.to_dict() and copied.valves == m.valves


def test_no_flat_name_means_two_numbers():
    with pytest.raises(HemospiceError, match="summary.json's a.b and a_b have one flat name a_b"):
        Metrics({"a": {"b": 1.0}, "a_b": 2.0})


def test_a_notebook_completes_the_metric_names():
    """Jupyter's completion (jedi, on the live object): the names come from ``Metrics.__dir__``."""
    jedi = pytest.importorskip("jedi")
    m = Metrics(_synthetic_summary(hs.Model.default()))
    names = [c.name for c in jedi.Interpreter("m.pwv_cf_", [{"m": m}]).complete()]
    assert names == ["pwv_cf_delay_s", "pwv_cf_m_s", "pwv_cf_path_m"]


def test_an_unknown_metric_names_the_closest():
    m = Metrics(_synthetic_summary(hs.Model.default()))
    with pytest.raises(AttributeError, match=r"no number 'pwv_cf' in summary.json \(\d+ numbers, list\(sol.metrics\) "
                                             r"names them; closest: pwv_cf_m_s"):
        m.pwv_cf
    with pytest.raises(KeyError, match="closest: aorta_systolic_mmhg"):
        m["aorta_systolic"]
    with pytest.raises(AttributeError, match="read-only"):
        m.aorta_systolic_mmhg = 1.0


def test_site_abbreviations_resolve_to_the_sites_of_a_comparison():
    model = hs.Model.default()
    assert check_sites(model, ["Ao", "ra", "r_femoral"]) == ("asc_aorta", "right_atrium", "r_femoral")
    with pytest.raises(InputError, match="unknown site"):
        check_sites(model, ["LX"])
    assert sites.resolve("LV", ["left_ventricle"]) == "left_ventricle"
    assert sites.resolve("LV", ["asc_aorta"]) == "LV"  # a site the call does not take: its own error
    assert sites.note("pa") == "; pa is pulm_root, the pulmonary artery (its root: the pulmonary valve's outlet)"
    assert sites.note("r_femoral") == ""


def test_the_abbreviations_file_is_checked(tmp_path):
    bad = tmp_path / "site_aliases.csv"
    bad.write_text("alias,site,meaning,source\nLV,left_ventricle,left ventricle,x\nlv,right_ventricle,r,x\n"
                   "L-V,Left,l,x\n")
    with pytest.raises(InputError) as err:
        sites.aliases(bad)
    text = str(err.value)
    assert "duplicate alias (in any case)" in text and "not a valid abbreviation" in text and "not a valid name" in text


def test_a_model_shows_itself_as_html_escaped():
    m = hs.Model.default().with_heart_rate(1.5)
    html = m._repr_html_()
    assert "<td style='text-align:left'>paper</td>" in html
    assert "1.5 Hz (90 beats/min)" in html and "<li>heart rate 1.5 Hz (was 1.219)</li>" in html
    odd = dataclasses.replace(m, changes=("a <b> & c",))
    assert "<li>a &lt;b&gt; &amp; c</li>" in odd._repr_html_()
    assert "none (the model as loaded)" in hs.Model.default()._repr_html_()
    assert m.label == "paper: heart rate 1.5 Hz (was 1.219)"
    long = hs.Model.default().with_stenosis("r_int_carotid", 70).with_stiffening(2.0)
    assert len(long.label) == 60 and long.label.endswith("…")


def test_the_physiological_key_numbers_stand_beside_their_bands():
    model = hs.Model.physiological()
    summary = dict(_synthetic_summary(model), pwv_cf_m_s=7.0, cardiac_output_ml_s=1.0)
    html = display.solution_html(types.SimpleNamespace(summary=summary, model=model))
    bands = display.reference_bands(model.variant)
    lo, hi, _ = bands["pwv_cf_m_s"]
    assert lo <= 7.0 <= hi
    assert "carotid-femoral PWV</td><td>7</td><td>m/s</td>" in html and f"{lo:.4g} to {hi:.4g}</td><td>yes</td>" in html
    lo, hi, _ = bands["cardiac_output_ml_s"]
    assert "cardiac output</td><td>1</td><td>ml/s</td><td title=" in html
    assert f"{lo:.4g} to {hi:.4g}</td><td><strong>no</strong></td>" in html


def test_a_sweep_frame_keeps_a_failed_point_numeric():
    rows = [{"heart_rate_hz": 1.2, "steady_state": True, "plausible": True, "cardiac_output_ml_s": 99.0, "error": ""},
            {"heart_rate_hz": 9.0, "steady_state": "", "plausible": "", "cardiac_output_ml_s": "", "error": "refused"}]
    df = Sweep(("heart_rate_hz",), rows, 1.0, 1).to_dataframe()
    assert df["cardiac_output_ml_s"].dtype.kind == "f" and math.isnan(df["cardiac_output_ml_s"][1])
    assert list(df["error"]) == ["", "refused"]
    html = Sweep(("heart_rate_hz",), rows, 1.0, 1)._repr_html_()
    assert "<table" in html and "refused" in html and "99" in html


def test_without_pandas_the_tables_name_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "pandas", None)  # import pandas then raises ImportError
    s = Sweep(("heart_rate_hz",), [{"heart_rate_hz": 1.2, "error": ""}], 1.0, 1)
    with pytest.raises(HemospiceError, match=r"Sweep.to_dataframe needs pandas \(DataFrames\), which is not installed: "
                                              r"pip install 'hemospice\[pandas\]'"):
        s.to_dataframe()
    assert s._repr_html_() is None  # a notebook then shows the one-line repr
    with pytest.raises(HemospiceError, match=r"Comparison.to_dataframe needs pandas \(DataFrames\), which is not installed: "
                                              r"pip install 'hemospice\[pandas\]'"):
        display.comparison_dataframe([], [])


# --- with the simulator: one paper-model solution and a faster heart --------------------

@pytest.fixture(scope="module")
def runs():
    require_ngspice()
    base = hs.simulate(hs.Model.default(), steps_per_beat=100)
    fast = hs.simulate(hs.Model.default().with_heart_rate(1.5), steps_per_beat=100, start=base.final_state)
    return base, fast


@pytest.mark.simulator
def test_a_solution_shows_its_key_numbers_beside_the_papers(runs):
    sol, _ = runs
    s = sol.summary
    assert sol.metrics.pwv_cf_m_s == s["pwv_cf_m_s"] and sol.metrics["aorta_systolic_mmhg"] == s["aorta_systolic_mmhg"]
    html = sol._repr_html_()
    inside = "yes" if 118 <= s["aorta_systolic_mmhg"] <= 122 else "<strong>no</strong>"
    assert f"aortic pressure, systolic</td><td>{s['aorta_systolic_mmhg']:.4g}</td><td>mmHg</td>" in html
    assert f"118 to 122</td><td>{inside}</td>" in html  # the paper's 120 mmHg within its tolerance of 2
    assert "carotid-femoral PWV" not in html  # no band for it: the paper convention's PWV is no wave speed
    assert "steady state: True" in html and "circulation: yes" in html


@pytest.mark.simulator
def test_abbreviations_name_the_sites_of_a_solution(runs):
    sol, _ = runs
    assert (sol.pressure_mmhg("LV") == sol.pressure_mmhg("left_ventricle")).all()
    assert (sol.pressure_mmhg("pa") == sol.pressure_mmhg("pulm_root")).all()
    assert (sol.volume_ml("RV") == sol.volume_ml("right_ventricle")).all()
    assert (sol.flow_ml_s("Ao") == sol.flow_ml_s("asc_aorta")).all()
    with pytest.raises(InputError, match=r"unknown vessel or valve; LV is left_ventricle, the left ventricle \(a "
                                         r"chamber's flows are its valves': flow_ml_s\('mitral'\) in, "
                                         r"flow_ml_s\('aortic'\) out\)"):
        sol.flow_ml_s("LV")
    with pytest.raises(InputError, match=r"flow_ml_s\('tricuspid'\) out\)"):
        sol.flow_ml_s("RA")
    assert sol.flow_ml_s("aortic").max() > 300  # what it points to: the ejection
    with pytest.raises(InputError, match=r"unknown site \(did you mean 'r_femoral'\?\)"):
        sol.pressure_mmhg("r_femorl")


@pytest.mark.simulator
def test_two_solutions_on_one_axis_say_which_model_each_line_is(runs):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    base, fast = runs
    fig, ax = plt.subplots()
    base.plot(sites=("asc_aorta", "LV"), ax=ax)
    fast.plot(sites=("asc_aorta",), ax=ax)
    base.plot(sites=("r_femoral",), ax=ax, label="my label")
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["asc_aorta (paper)", "LV (paper)", "asc_aorta (paper: heart rate 1.5 Hz (was 1.219))",
                      "r_femoral (my label)"]
    assert ax.get_title() == ""  # a shared axis: the caller's title
    plt.close(fig)


@pytest.mark.simulator
def test_a_comparison_is_a_dataframe_and_an_html_table(runs):
    base, fast = runs
    c = Comparison(base, fast, ("asc_aorta", "r_femoral"), title="faster <heart>")
    df = c.to_dataframe()
    assert list(df.columns) == ["unit", "base", "scenario", "change", "relative_change_percent"]
    assert len(df) == len(c.rows)  # every row, the beds that hardly change too
    b, s = df.loc["heart_rate_hz", ["base", "scenario"]]
    assert (b, s) == (base.summary["heart_rate_hz"], fast.summary["heart_rate_hz"])
    assert df.loc["heart_rate_hz", "relative_change_percent"] == pytest.approx((s - b) / b * 100)
    assert df.attrs["warnings"] == c.warnings
    html = c._repr_html_()
    assert "faster &lt;heart&gt;" in html and "<table" in html and "r_femoral systolic pressure" in html


def test_a_metric_a_tree_of_other_vessels_cannot_give_names_the_sites_it_lacks():
    """A tree of one's own (docs/trees.md): sol.metrics.pwv_cf_m_s said only 'no number', though
    summary.json's not_in_this_tree says why."""
    from pathlib import Path

    summary = _synthetic_summary(hs.Model.load(Path(__file__).parents[1] / "data" / "user_tree"))
    assert summary["not_in_this_tree"]["pwv_cf_m_s"] == "not in this tree: r_common_carotid, r_common_iliac"
    m = Metrics(summary)
    why = r"no number 'pwv_cf_m_s' in summary.json: not in this tree: r_common_carotid, r_common_iliac"
    with pytest.raises(AttributeError, match=why):
        m.pwv_cf_m_s
    with pytest.raises(KeyError, match=why):
        m["pwv_cf_m_s"]
    with pytest.raises(KeyError, match="not in this tree: r_radial"):
        m["amplification_mmhg.radial"]
    with pytest.raises(AttributeError, match="closest: aorta_systolic_mmhg"):  # a misspelt one as before
        m.aorta_systolic
