"""One grammar of parameter paths (generator/model/parameter_paths.py) for hs.sweep, the CLI sweep over a
scenario and cohort files: every number a scenario's changes hold has a path the API takes too."""

from __future__ import annotations

import pytest

from generator.errors import InputError
from generator.model import parameter_paths, scenario_paths
from generator.model.model import Model

RAW = {"name": "every change",
       "stenosis": [{"vessel": "r_femoral", "area_reduction_percent": 50}],
       "aneurysm": [{"vessel": "abdominal_aorta_2", "area_increase_percent": 100, "length_fraction": 0.5}],
       "valve_stenosis": [{"valve": "aortic", "resistance_pa_s_per_ml": 20}],
       "valve_regurgitation": [{"valve": "mitral", "leak_resistance_pa_s_per_ml": 150}],
       "stiffening": {"factor": 2.0}, "peripheral_resistance": {"factor": 1.4}, "heart_rate": {"hz": 2.0}}


def test_the_grammar_is_written_out_in_one_place():
    for form in parameter_paths.FORMS:
        assert form in parameter_paths.__doc__, form


def test_every_number_of_a_scenario_has_a_path_the_api_takes(dataset):
    model = Model(dataset)
    paths = scenario_paths.sweep_paths(RAW)
    assert paths == ["stenosis.r_femoral.area_reduction_percent", "stenosis.r_femoral.length_fraction",
                     "aneurysm.abdominal_aorta_2.area_increase_percent", "aneurysm.abdominal_aorta_2.length_fraction",
                     "valve_stenosis.aortic.resistance_pa_s_per_ml",
                     "valve_regurgitation.mitral.leak_resistance_pa_s_per_ml",
                     "stiffening_factor", "peripheral_resistance_factor", "heart_rate_hz"]
    values = {"area_reduction_percent": 40, "area_increase_percent": 80, "resistance_pa_s_per_ml": 10,
              "leak_resistance_pa_s_per_ml": 200, "stiffening_factor": 1.5, "peripheral_resistance_factor": 1.2,
              "heart_rate_hz": 1.5}
    for path in paths:
        p = parameter_paths.parse(path)  # of the grammar, every one
        if p.key in parameter_paths.SCENARIO_ONLY_KEYS:
            with pytest.raises(InputError, match="sweep it on a scenario that has one"):
                model.with_parameter(path, 0.5)
            continue
        changed = model.with_parameter(path, values[p.key or p.form])
        assert len(changed.changes) == 1, path
        scenario_paths.set_path(RAW, path, values[p.key or p.form])  # and the scenario sets it


@pytest.mark.parametrize("path,meant", [("heart_rate.hz", "heart_rate_hz"), ("stiffening.factor", "stiffening_factor"),
                                        ("peripheral_resistance.factor", "peripheral_resistance_factor")])
def test_the_scenario_table_spellings_are_refused_with_the_flat_name(dataset, path, meant):
    with pytest.raises(InputError, match=rf"did you mean '{meant}'"):
        Model(dataset).with_parameter(path, 1.0)
    with pytest.raises(InputError, match=rf"did you mean '{meant}'"):
        scenario_paths.split(RAW, Model(dataset), [path])
