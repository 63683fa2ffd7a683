"""Comparisons and sweeps: their expectations' metric paths checked before anything runs."""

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
