"""Scenarios: the gallery's physiological directions, the formulas behind a stenosis,
sweeps with a failing point, and every bad input with its wording."""


import pytest

from conftest import ROOT
from generator.errors import InputError
from generator.model import data
from generator.model import scenario, scenario_paths
from generator.model.model import Model
from generator.netlist import compartments
from generator.studies import compare
from simulators import require_ngspice


GALLERY = sorted((ROOT / "scenarios").glob("*.toml"))


def test_gallery_has_at_least_six_scenarios():
    assert len(GALLERY) >= 6


@pytest.fixture(scope="module")
def gallery_runs():
    """Every scenario on both models, once (generator/reports/gallery.py)."""
    from generator.reports import gallery

    require_ngspice()
    return gallery.run()


@pytest.mark.simulator
@pytest.mark.parametrize("model", ["paper", "physiological"])
@pytest.mark.parametrize("path", GALLERY, ids=[p.stem for p in GALLERY])
def test_gallery_direction(gallery_runs, path, model):
    sc, _, checks = gallery_runs[(path.stem, model)]
    assert checks, "every gallery scenario states what physiology predicts, on both models"
    failed = [(e.metric, e.change, b, s) for e, b, s, ok in checks if not ok]
    assert not failed, compare.expectations_text(sc, checks)


@pytest.mark.simulator
def test_gallery_doc_matches_fresh_run(gallery_runs):
    from generator.reports import gallery

    fresh = gallery.report(gallery_runs, gallery.load_clinical())
    assert (ROOT / "docs" / "gallery.md").read_text() == fresh, "docs/gallery.md is stale: run 'make gallery'"
    assert set(gallery.load_clinical()) == {p.stem for p in GALLERY}  # a published figure for every scenario


@pytest.mark.simulator
def test_metric_paths_are_the_paths_simulate_writes(gallery_runs):
    """metric_paths (the [[expect]] check before running) is exactly what a real summary holds,
    on both models; and the gallery simulates a base shared by several scenarios once."""
    from generator.simulation.solution import metric_paths, numeric_paths

    for model in ("paper", "physiological"):
        runs = [comp for (stem, m), (_, comp, _) in gallery_runs.items() if m == model]
        base = runs[0].base
        assert set(numeric_paths(base.summary)) == metric_paths(base.model)
        assert all(comp.base is base for comp in runs if comp.base.model == base.model)
        assert len(runs) > len({id(comp.base) for comp in runs})


def test_stenosis_recomputes_formulas(dataset, tmp_path):
    # full length, 70 %: A -> 0.3 A, so R x 1/0.09 (formula 1), L x 1/0.3 (2), C x 0.3^1.5 (3: r^3)
    f = tmp_path / "s.toml"
    f.write_text('name = "s"\n[[stenosis]]\nvessel = "r_femoral"\narea_reduction_percent = 70\n')
    ds2 = scenario.apply(Model(dataset), scenario.load(f, dataset)).data
    a = compartments.vessel_rlc(dataset, dataset.vessel("r_femoral"))
    b = compartments.vessel_rlc(ds2, ds2.vessel("r_femoral"))
    assert b.r_pa_s_per_m3 / a.r_pa_s_per_m3 == pytest.approx(1 / 0.09, rel=1e-12)
    assert b.l_pa_s2_per_m3 / a.l_pa_s2_per_m3 == pytest.approx(1 / 0.3, rel=1e-12)
    assert b.c_m3_per_pa / a.c_m3_per_pa == pytest.approx(0.3 ** 1.5, rel=1e-12)
    # over a fifth of its length: R = R0 (0.8 + 0.2 / 0.09)
    f.write_text('name = "s"\n[[stenosis]]\nvessel = "r_femoral"\narea_reduction_percent = 70\nlength_fraction = 0.2\n')
    ds3 = scenario.apply(Model(dataset), scenario.load(f, dataset)).data
    c = compartments.vessel_rlc(ds3, ds3.vessel("r_femoral"))
    assert c.r_pa_s_per_m3 / a.r_pa_s_per_m3 == pytest.approx(0.8 + 0.2 / 0.09, rel=1e-12)


def test_heart_rate_rule(dataset, tmp_path):
    from generator.model.heart import systole_fraction

    f = tmp_path / "hr.toml"
    f.write_text('name = "hr"\n[heart_rate]\nhz = 2.0\n')
    ds2 = scenario.apply(Model(dataset), scenario.load(f, dataset)).data
    s0, s1 = systole_fraction(dataset.beats["left"]), systole_fraction(ds2.beats["left"])
    # Bazett: S' = S sqrt(T'/T), so S'/T' = (S/T) sqrt(T/T') = s0 sqrt(2.0 / 1.219)
    assert s1 == pytest.approx(min(0.85, s0 * (2.0 / 1.219) ** 0.5), rel=1e-9)
    assert ds2.parameters["heart_rate"].value == 2.0


def bad(tmp_path, dataset, text):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(InputError) as info:
        scenario.load(f, dataset)
    return str(info.value)


def test_unknown_vessel_suggests(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\n\n[[stenosis]]\nvessel = "r_femorl"\narea_reduction_percent = 50\n')
    assert "bad.toml, line 4, column 'vessel': unknown vessel (did you mean 'r_femoral'?) (value 'r_femorl')" in msg


def test_area_reduction_of_100_percent_refused(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\n[[stenosis]]\nvessel = "r_femoral"\narea_reduction_percent = 100\n')
    assert ("line 4, column 'area_reduction_percent': 'area_reduction_percent' out of range (value '100' %); "
            "allowed: ≥ 0 and < 100 %") in msg


def test_negative_modulus_factor_refused(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\n[stiffening]\nfactor = -2\n')
    assert "line 3, column 'factor': 'factor' out of range (value '-2'); allowed: ≥ 0.1 and ≤ 10" in msg


def test_conflicting_changes_to_one_vessel(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\n[[stenosis]]\nvessel = "coeliac"\narea_reduction_percent = 50\n'
                                 '[[aneurysm]]\nvessel = "coeliac"\narea_increase_percent = 50\n')
    assert ("line 6, column 'vessel': conflicting changes to vessel 'coeliac': stenosis and aneurysm "
            "(value 'coeliac'); allowed: one stenosis or aneurysm per vessel") in msg


def test_unknown_keys_valves_and_beds(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\nstenosys = 1\n[[valve_stenosis]]\nvalve = "aortc"\n'
                                 'resistance_pa_s_per_ml = 5\n[peripheral_resistance]\nfactor = 2\nbeds = ["r_femoral"]\n')
    assert "line 2, column 'stenosys': unknown key 'stenosys' (did you mean 'stenosis'?)" in msg
    assert "line 4, column 'valve': unknown valve (did you mean 'aortic'?) (value 'aortc')" in msg
    assert ("line 8, column 'beds': unknown terminal vessel (bed) (did you mean 'r_peroneal'?) "
            "(value 'r_femoral')") in msg


def test_not_toml(tmp_path, dataset):
    assert "bad.toml: not valid TOML: " in bad(tmp_path, dataset, 'name = "x\n')


def test_nothing_runs_on_bad_input(tmp_path, capsys):
    from generator import cli

    f = tmp_path / "bad.toml"
    f.write_text('name = "x"\n[heart_rate]\nhz = 50\n')
    out = tmp_path / "out"
    assert cli.main(["compare", str(f), "--results", str(out)]) == 2
    assert "'hz' out of range (value '50' Hz); allowed: ≥ 0.5 and ≤ 3.5 Hz" in capsys.readouterr().err
    assert not out.exists()


@pytest.mark.simulator
def test_sweep_reports_a_failed_point_and_completes(tmp_path):
    require_ngspice()
    result, _ = compare.sweep_scenario(Model(data.load(ROOT / "data")), ROOT / "scenarios" / "carotid_stenosis_70.toml",
                                       [("stenosis.r_int_carotid.area_reduction_percent", [50.0, 100.0])], jobs=2,
                                       progress=False)
    rows = result.rows
    ok, failed = rows[0], rows[1]
    assert ok["error"] == "" and ok["steady_state"] is True
    assert "out of range" in failed["error"] and failed["cardiac_output_ml_s"] == ""
    assert compare.sweep_csv(rows).count("\n") == 3


def test_sweep_unknown_parameter():
    with pytest.raises(InputError, match="not a number of the scenario's changes .did you mean 'stenosis.x.area_reduction_percent'"):
        compare.set_path({"stenosis": [{"vessel": "x", "area_reduction_percent": 1}]}, "stenosis.0.area", 5)


@pytest.mark.parametrize("text,message", [
    ('name = "x"\nsites = "asc_aorta"\n', "'sites' must be a list of names"),
    ('name = "x"\n[stiffening]\nfactor = 2\nvessels = "asc_aorta"\n', "'vessels' must be a list of names"),
    ('name = "x"\n[model]\nvalve_set = ["x"]\n', "'valve_set' must be a name in quotes"),
    ('name = "x"\n[model]\ncompartments = 2.5\n', "'compartments' must be a whole number"),
    ('name = "x"\n[[model]]\nconvention = "paper"\n', "[model] is one table"),
])
def test_scenario_fields_of_the_wrong_shape_refused_before_running(tmp_path, text, message):
    from generator.model import scenario

    f = tmp_path / "s.toml"
    f.write_text(text)
    with pytest.raises(InputError) as e:
        scenario.load(f, data.load())
    assert message in str(e.value)


def test_scenario_empty_vessel_list_refused(tmp_path):
    from generator.model import scenario

    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[stiffening]\nfactor = 2\nvessels = []\n')
    with pytest.raises(InputError, match="'vessels' is an empty list"):
        scenario.load(f, data.load())


@pytest.mark.parametrize("text,message", [
    ('name = "x"\n[heart_rate]\nhz = "2"\n',
     "line 3, column 'hz': 'hz' not a real number (a str) (value '2' Hz); allowed: ≥ 0.5 and ≤ 3.5 Hz"),
    ('name = "x"\n[heart_rate]\nhz = nan\n', "line 3, column 'hz': 'hz' not a finite number (value 'nan' Hz)"),
    ('name = "x"\n[stiffening]\nfactor = true\n', "'factor' not a real number (a bool) (value 'True')"),
])
def test_scenario_numbers_follow_the_api_rule(tmp_path, dataset, text, message):
    assert message in bad(tmp_path, dataset, text)


def test_an_empty_interval_of_an_expectation_is_refused(tmp_path, dataset):
    """at_least_percent = 10 with at_most_percent = 5 was accepted: no change could meet it."""
    msg = bad(tmp_path, dataset, 'name = "x"\n[[expect]]\nmetric = "heart_rate_hz"\nchange = "increase"\n'
                                 'at_least_percent = 10\nat_most_percent = 5\n')
    assert ("line 6, column 'at_most_percent': 'at_least_percent' (10 %) above 'at_most_percent' (5 %): no change "
            "can meet both (value '5' %); allowed: at_most_percent ≥ at_least_percent (10 %)") in msg
    f = tmp_path / "ok.toml"  # equal bounds: one relative change meets both
    f.write_text('name = "x"\n[[expect]]\nmetric = "heart_rate_hz"\nchange = "increase"\n'
                 'at_least_percent = 5\nat_most_percent = 5.0\n')
    e = scenario.load(f, dataset).expectations[0]
    assert (e.at_least_percent, e.at_most_percent) == (5.0, 5.0)


@pytest.mark.parametrize("key,text", [
    ("name", '"\\u001b[2J\\u001b]0;owned\\u0007 stenosis"'), ("name", '"two\\nlines"'), ("name", '"a\\rb"'),
    ("name", '"right-to-left \\u202e override"'), ("note", '"\\u001b[31mred"'), ("note", '"\\u009b1m"')])
def test_terminal_escapes_in_names_and_notes_are_refused(tmp_path, dataset, key, text):
    """A name with escape sequences was printed and written raw (it recoloured, cleared, retitled
    the terminal); the message shows the value escaped."""
    body = f'{key} = {text}\n' + ('name = "x"\n' if key != "name" else "")
    msg = bad(tmp_path, dataset, body)
    assert f"column '{key}': '{key}' holds the character U+" in msg
    assert "allowed: printable text (no control characters, escape sequences or invisible format characters)" in msg
    assert not any(ch in msg for ch in "\x1b\x07\r\u202e\x9b")


def test_a_note_may_have_lines(tmp_path, dataset):
    f = tmp_path / "ok.toml"
    f.write_text('name = "x"\nnote = """two\nlines\tand a tab, é, ü, 中"""\n')
    assert scenario.load(f, dataset).note.startswith("two\nlines")


def test_compare_prints_no_escape_sequence(tmp_path, capsys):
    from generator import cli

    f = tmp_path / "esc.toml"
    f.write_text('name = "\\u001b[2Jgone"\n[heart_rate]\nhz = 2.0\n')
    assert cli.main(["compare", str(f), "--results", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "'name' holds the character U+001B" in err and "\x1b" not in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("path,close", [
    ("expect.0.at_least_percent", None),  # an expectation changes no model
    ("stenosis.0.area_reduction_percent", "stenosis.r_femoral.area_reduction_percent"),  # the old form: by position
    ("stenosis.-1.area_reduction_percent", "stenosis.r_femoral.area_reduction_percent"),
    ("stenosis.1.area_reduction_percent", "stenosis.r_femoral.area_reduction_percent"),
    ("stenosis.٠.area_reduction_percent", "stenosis.r_femoral.area_reduction_percent"),
    ("stenosis.r_femorl.area_reduction_percent", "stenosis.r_femoral.area_reduction_percent"),
    ("name", None), ("heart_rate.hz", "heart_rate_hz"),
])
def test_sweep_paths_are_the_numbers_of_the_changes(path, close):
    """A scenario's own numbers by their named paths (model/parameter_paths.py, the API's grammar); the
    old forms (an entry by its position, heart_rate.hz) refused with the named path they meant."""
    raw = {"name": "x", "stenosis": [{"vessel": "r_femoral", "area_reduction_percent": 50}],
           "heart_rate": {"hz": 1.5}, "expect": [{"metric": "heart_rate_hz", "change": "increase", "at_least_percent": 1}]}
    with pytest.raises(InputError) as e:
        compare.set_path(raw, path, 5.0)
    assert scenario_paths.sweep_paths(raw) == ["stenosis.r_femoral.area_reduction_percent",
                                               "stenosis.r_femoral.length_fraction", "heart_rate_hz"]
    msg = str(e.value)
    assert "option --parameter: not a number of the scenario's changes" in msg
    assert "allowed: stenosis.r_femoral.area_reduction_percent, stenosis.r_femoral.length_fraction, heart_rate_hz" in msg
    assert (f"(did you mean '{close}'?)" in msg) if close else "did you mean" not in msg
    named = compare.set_path(raw, "stenosis.r_femoral.area_reduction_percent", 5.0)
    assert named["stenosis"][0]["area_reduction_percent"] == 5
    assert compare.set_path(raw, "heart_rate_hz", 2.0)["heart_rate"]["hz"] == 2.0
    assert raw["stenosis"][0]["area_reduction_percent"] == 50  # a copy


def test_a_sweep_path_on_a_scenario_is_its_own_number_or_a_change_on_top(dataset):
    """split: a path naming a number of the scenario's changes sets it; any other path of the grammar applies
    on top; the old position form is refused with the named path it meant, before anything runs."""
    raw = {"name": "x", "stenosis": [{"vessel": "r_int_carotid", "area_reduction_percent": 70}]}
    model = Model(dataset)
    assert scenario_paths.split(raw, model, ["stenosis.r_int_carotid.area_reduction_percent", "heart_rate_hz",
                                             "vessel.thoracic_aorta.youngs_modulus_mpa"]) == (
        ["stenosis.r_int_carotid.area_reduction_percent"], ["heart_rate_hz", "vessel.thoracic_aorta.youngs_modulus_mpa"])
    with pytest.raises(InputError, match=r"not by its position in the scenario file \(did you mean "
                                         r"'stenosis.r_int_carotid.area_reduction_percent'\?\)"):
        scenario_paths.split(raw, model, ["stenosis.0.area_reduction_percent"])
    with pytest.raises(InputError) as info:  # a scenario table's key, not a position: said so
        scenario_paths.split(raw, model, ["heart_rate.hz"])
    assert "a parameter is named by its flat name (did you mean 'heart_rate_hz'?)" in str(info.value)
    assert "position" not in str(info.value)
    with pytest.raises(InputError, match="unknown vessel .did you mean 'r_femoral'"):
        scenario_paths.split(raw, model, ["stenosis.r_femorl.area_reduction_percent"])


def test_an_input_key_or_file_name_is_shown_escaped(tmp_path, dataset):
    """A TOML key (or a CSV column, a file name) reaches the message text itself, not only its
    value: "\\u001b[2J" = 1 cleared the terminal that printed "unknown key"."""
    msg = bad(tmp_path, dataset, 'name = "x"\n"\\u001b[2J\\u202e" = 1\n')
    assert "column '\\x1b[2J\\u202e': unknown key '\\x1b[2J\\u202e'" in msg
    assert "\x1b" not in msg and "\u202e" not in msg


def test_a_site_given_twice_is_refused_naming_it_and_its_first_position(tmp_path, dataset):
    msg = bad(tmp_path, dataset, 'name = "x"\nsites = ["r_int_carotid", "asc_aorta", "asc_aorta"]\n')
    assert ("bad.toml, line 2, column 'sites': site 'asc_aorta' given twice (at position 3; first at position 2) "
            "(value 'asc_aorta'); allowed: each site at most once") in msg, msg


def test_more_sites_than_the_model_has_are_refused_before_any_is_looked_up(tmp_path, dataset):
    # 20 000 copies of one site made compare hold 2.2 GB; each site at most once bounds them by the model
    msg = bad(tmp_path, dataset, 'name = "x"\nsites = [' + '"asc_aorta", ' * 20000 + ']\n')
    assert "column 'sites': more sites than the model has, each at most once (value '20000'); allowed: ≤ " in msg, msg
    assert msg.count("\n") < 5  # one problem, not one a site


def test_a_scenarios_sites_take_the_abbreviations_on_any_tree(tmp_path, dataset):
    """sites = ["Ao"] was 'unknown site (value 'Ao')' on every tree, though Ao names the root (docs/trees.md)."""
    path = tmp_path / "ao.toml"
    path.write_text('name = "x"\nsites = ["Ao", "LV"]\n')
    assert scenario.load(path, dataset).sites == ["asc_aorta", "left_ventricle"]
    tree = data.load(ROOT / "tests" / "data" / "user_tree")
    assert scenario.load(path, tree).sites == ["root", "left_ventricle"]
    path.write_text('name = "x"\nsites = ["Ao", "aorta"]\n')  # both the root: given twice
    with pytest.raises(InputError, match="site 'root' given twice"):
        scenario.load(path, tree)
