"""Scenario files of random shape and type: our InputError, or a scenario that applies; fails when no generated
file loads."""

import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzing import FUZZ_EXAMPLES, scalars, toml_value
from generator.errors import InputError
from generator.model import data, scenario
from generator.model.model import Model


KEYS = sorted(scenario.TOP_KEYS) + ["vessel", "factor", "hz", "valve", "metric", "change", "bogus"]


tables = st.dictionaries(st.sampled_from(KEYS + sorted(k for keys in scenario.TABLE_KEYS.values() for k in keys)),
                         st.one_of(scalars, st.lists(scalars, max_size=3)), max_size=4)


@pytest.mark.slow
def test_scenario_files_of_any_shape_give_our_error_or_a_scenario(tmp_path_factory):
    """Scenario files of random shape: our InputError, or a scenario that applies without any other
    error. Fails when every generated file was refused (the generator would test the reader only)."""
    loaded = []

    @settings(max_examples=FUZZ_EXAMPLES * 3, deadline=None)
    @given(named=st.booleans(),
           top=st.dictionaries(st.sampled_from(KEYS), st.one_of(scalars, st.lists(scalars, max_size=3)), max_size=4),
           sections=st.lists(st.tuples(st.sampled_from(sorted(scenario.TOP_KEYS)), st.booleans(), tables), max_size=4))
    def one(named, top, sections):
        lines = (['name = "fuzz"'] if named and "name" not in top else []) + [f"{k} = {toml_value(v)}" for k, v in top.items()]
        for name, array, body in sections:
            lines.append(f"[[{name}]]" if array else f"[{name}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in body.items()]
        f = tmp_path_factory.mktemp("sc") / "s.toml"
        f.write_text("\n".join(lines) + "\n")
        try:
            sc = scenario.load(f, DATASET)
        except InputError:
            return
        loaded.append(f)
        # a scenario that loads applies to the model without any other error
        try:
            scenario.apply(scenario.base_model(MODEL, sc), sc)
        except InputError:
            pass

    one()
    assert loaded, "every generated scenario file was refused: nothing past the reader was tested"


DATASET = data.load()


MODEL = Model(DATASET)
