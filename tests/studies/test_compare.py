"""Comparisons and sweeps: their expectations' metric paths checked before anything runs."""

import pytest

from generator import cli
from generator.model.model import Model


def test_expectation_metrics_checked_before_anything_runs(tmp_path, capsys):
    """A misspelt [[expect]] metric was an InputError only after both simulations ran; now every
    one is refused first, with its line and the likely path (no simulator starts: unmarked test)."""
    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[[stenosis]]\nvessel = "r_int_carotid"\narea_reduction_percent = 70\n'
                 '[[expect]]\nmetric = "vessels.r_int_carotid.mean_flow_mls"\nchange = "decrease"\n'
                 '[[expect]]\nmetric = "valves"\nchange = "decrease"\n'
                 '[[expect]]\nmetric = "vessels.r_int_carotid.mean_flow_ml_s"\nchange = "decrease"\n')
    assert cli.main(["compare", str(f), "--results", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "2 problems in the input" in err
    assert (f"{f}, line 6, column 'metric': [[expect]] 'metric' is no number of summary.json for the paper model "
            "(did you mean 'vessels.r_int_carotid.mean_flow_ml_s'?)") in err
    assert f"{f}, line 9, column 'metric'" in err and "(value 'valves')" in err
    assert not (tmp_path / "out").exists()


def test_metric_paths_of_the_physiological_model_know_its_beds():
    from generator.simulation.solution import metric_paths

    paper, physio = metric_paths(Model.default()), metric_paths(Model.physiological())
    assert "bed_flow_share_percent.trunk_1_bed" in physio and "bed_flow_share_percent.trunk_1_bed" not in paper
    assert "aortic_input_impedance.zc_mmhg_s_per_ml" in physio and "aortic_input_impedance.zc_mmhg_s_per_ml" not in paper
    assert {"aorta_systolic_mmhg", "vessels.r_femoral.mean_mmhg", "valves.aortic.regurgitant_fraction",
            "incisura.depth_mmhg", "lv_ejection_fraction"} <= paper & physio
    assert "valves" not in paper and "vessels.r_femoral.node" not in paper  # a table, a name: no numbers


def test_sweep_and_compare_arguments_of_any_shape_give_our_error():
    """hs.sweep(m, 'heart_rate_hz', 5), a parameter that is no path and sites=5 raised raw TypeErrors
    (nothing runs: unmarked test)."""
    import pytest

    import generator as hs

    m = Model.default()
    for call, message in (
            (lambda: hs.sweep(m, "heart_rate_hz", 5), "sweep: the values of heart_rate_hz must be a list of numbers "
                                                      "(value '5')"),
            (lambda: hs.sweep(m, {"heart_rate_hz": "1,2"}), "the values of heart_rate_hz must be a list of numbers"),
            (lambda: hs.sweep(m, 5, [1.0]), "sweep: the parameter must be a path, or a mapping of paths to their values"),
            (lambda: hs.compare(m, m, sites=5), "sites: not a site or a list of them (value '5')"),
            (lambda: hs.sweep(m, "heart_rate_hz", [1.0], sites=[None]),
             "sites: unknown site (None, not a name) (value 'None'); allowed: a vessel, a bed or a periphery or lung "
             "block")):
        with pytest.raises(hs.InputError) as e:
            call()
        assert message in str(e.value)


def test_a_swept_scenario_is_read_once_as_a_scenario_is(tmp_path):
    """sweep_scenario read the file a second time as UTF-8 without a byte-order mark: a scenario saved
    by a Windows editor loaded, then failed with a raw TOMLDecodeError. Every point here is refused
    (100 %), so nothing runs."""
    from generator.studies import compare

    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + b'name = "x"\n[[stenosis]]\nvessel = "r_femoral"\narea_reduction_percent = 50\n')
    result, sc = compare.sweep_scenario(Model.default(), f, [("stenosis.r_femoral.area_reduction_percent", [100.0])],
                                        progress=False)
    assert sc.name == "x" and len(result.rows) == 1
    assert "'area_reduction_percent' out of range (value '100.0' %)" in result.rows[0]["error"]


def test_compare_given_a_scenario_names_compare_scenario_before_any_run(monkeypatch):
    """hs.compare(model, hs.load_scenario(...)) simulated the base, then said only 'expects a generator.Model'."""
    import generator as hs
    from generator.studies import compare as compare_module

    monkeypatch.setattr(compare_module, "simulate", lambda *a, **k: pytest.fail("simulated before the check"))
    model, sc = hs.Model.default(), hs.load_scenario("carotid_stenosis_70")
    for args, which in (((model, sc), "changed"), ((sc, model), "base")):
        with pytest.raises(hs.InputError) as info:
            hs.compare(*args)
        assert (f"compare: the {which} is a scenario, not a model: a scenario against its base is "
                "hs.compare_scenario(model, scenario) (value \"Scenario('70 % stenosis of the right internal carotid "
                "artery')\"); allowed: two generator.Model") in str(info.value)
