"""Issue 22's first rough edges: one-line reprs a notebook can show (repr(sol) was 177 338 characters,
repr(model) 39 795), and `summarise RESULTS` / `plot RESULTS` positional ("unrecognized arguments")."""

import re

import pytest

import generator as hs
from generator import cli
from generator.studies.compare import Sweep
from simulators import require_ngspice


def test_a_model_shows_itself_in_one_line():
    assert repr(hs.Model.default()) == ("Model(paper, paper convention, 36 vessels, heart rate 1.219 Hz, "
                                        "changes: none)")
    m = hs.Model.physiological().with_stenosis("r_int_carotid", 70)
    assert repr(m) == ("Model(physiological, consistent convention, 36 vessels, heart rate 1.219 Hz, changes: "
                       "stenosis of r_int_carotid: 70 % of the area over 1 of its length)")


def test_a_sweep_shows_itself_in_one_line():
    s = Sweep(("heart_rate_hz",), [{"error": ""}, {"error": "no periodic steady state"}, {"error": ""}], 1.234, 2)
    assert repr(s) == "Sweep(heart_rate_hz: 3 points, 1 failed, 1.2 s on 2 jobs)"


@pytest.mark.simulator
def test_a_solution_and_a_comparison_show_their_key_numbers_in_one_line(tmp_path, capsys):
    require_ngspice()
    base = hs.Model.default()
    sol = hs.simulate(base, steps_per_beat=100)
    s = sol.summary
    assert repr(sol) == (f"Solution({base!r}: aorta {s['aorta_systolic_mmhg']:.1f} / {s['aorta_diastolic_mmhg']:.1f} "
                         f"mmHg, cardiac output {s['cardiac_output_ml_s']:.1f} ml/s, steady True, circulation True)")
    assert len(repr(sol)) < 300
    c = hs.compare(base, base.with_heart_rate(1.5), title="faster heart")
    assert repr(c) == f"Comparison(faster heart: {len(c.rows)} rows; base {c.base!r}; changed {c.changed!r})"
    assert len(repr(c)) < 800
    # the results folder of summarise and plot: positional, or --results, not two different ones
    sol.save(tmp_path / "r", figures=False)
    assert cli.main(["summarise", str(tmp_path / "r")]) == 0
    assert "circulation: yes" in capsys.readouterr().out
    assert cli.main(["summarise", "--results", str(tmp_path / "r")]) == 0
    capsys.readouterr()
    with pytest.raises(SystemExit) as exit_:
        cli.main(["summarise", str(tmp_path / "r"), "--results", str(tmp_path / "other")])
    assert exit_.value.code == 2
    assert (f"hemospice summarise: error: the results folder is given twice: {tmp_path / 'r'} and --results "
            f"{tmp_path / 'other'}") in capsys.readouterr().err


def test_the_licence_and_the_citation_agree_with_the_package():
    """No LICENSE file (pyproject says MIT) and no CITATION.cff before (issue 22)."""
    import tomllib

    import yaml

    from conftest import ROOT
    from generator._version import __version__

    assert tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"] == {"text": "MIT"}
    licence = (ROOT / "LICENSE").read_text()
    assert licence.startswith("MIT License\n") and "THE SOFTWARE IS PROVIDED \"AS IS\"" in licence
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert cff["cff-version"] == "1.2.0" and cff["license"] == "MIT" and cff["version"] == __version__
    paper = cff["references"][0]
    assert paper["title"] == "Exact Modeling of Cardiovascular System Using Lumped Method"
    assert [a["family-names"] for a in paper["authors"]] == ["Ghasemalizadeh", "Mirzaee", "Firoozabadi", "Hassani"]
    assert "LICENSE" in (ROOT / "MANIFEST.in").read_text() and "CHANGELOG.md" in (ROOT / "MANIFEST.in").read_text()
    # the changelog's newest version is this one, with a date: a version bump without its entry fails here
    newest = re.search(r"^## \[(\d+\.\d+\.\d+)\] - (\d{4}-\d{2}-\d{2})", (ROOT / "CHANGELOG.md").read_text(), re.M)
    assert newest is not None and newest.group(1) == __version__, newest


@pytest.mark.parametrize("call, message", [
    (lambda m: m.with_heart_rate(72), "model change: heart rate: 'hz' out of range (value '72' Hz); allowed: ≥ 0.5 "
     "and ≤ 3.5 Hz (the rate is in Hz: 72 looks like beats per minute, 1.2 Hz)"),
    (lambda m: m.with_stenosis("r_int_carotid", 0.7), "model change: stenosis of r_int_carotid: "
     "'area_reduction_percent' is a percent of the area, and below 1 % narrows it by nothing a model shows (did you "
     "mean 70 %?) (value '0.7' %); allowed: 0 (none), or at least 1 and below 100 %"),
])
def test_a_value_in_the_wrong_unit_is_refused_saying_what_was_probably_meant(call, message):
    """with_stenosis(v, 0.7) was taken as 0.7 % without a word; with_heart_rate(72) named the range in Hz
    only (issue 22)."""
    with pytest.raises(hs.InputError) as e:
        call(hs.Model.default())
    assert str(e.value) == f"1 problem in the input:\n  - {message}"
    assert hs.Model.default().with_stenosis("r_int_carotid", 0).changes  # 0: no stenosis, still allowed
    with pytest.raises(hs.InputError) as e:
        hs.Model.default().with_heart_rate(9)  # 0.15 Hz: no rate in either unit, no hint
    assert "beats per minute" not in str(e.value)


def test_a_model_made_of_a_name_says_how_a_named_model_is_made():
    """hs.Model("physiological") raised AttributeError: 'str' object has no attribute 'kind' (issue 22)."""
    with pytest.raises(hs.InputError) as e:
        hs.Model("physiological")
    assert str(e.value) == ("1 problem in the input:\n  - model: Model(...) takes a data set (Model.load(folder), "
                            "Model.default()); for a named model: Model.of_identity('physiological') (value "
                            "'physiological'); allowed: a DataSet")
    assert repr(hs.Model.of_identity("physiological")).startswith("Model(physiological, ")
    with pytest.raises(hs.InputError, match=r"Model.of_identity\(name\), name: paper, consistent, physiological \(value"):
        hs.Model(5)
