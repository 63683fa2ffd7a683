"""Cohort and sensitivity files of random shape and type: our InputError, or a file that loads (and samples);
fails when no generated file loads as a cohort or as a study."""

import pytest

from hypothesis import given, settings
from hypothesis import strategies as st

from fuzzing import FUZZ_EXAMPLES, scalars, toml_value
from generator.errors import InputError


COHORT_KEYS = sorted(__import__("generator.studies.cohort", fromlist=["x"]).TOP_KEYS)


PARAMETER_KEYS = sorted(__import__("generator.studies.cohort", fromlist=["x"]).PARAMETER_KEYS)


cohort_values = st.one_of(scalars, st.sampled_from(["stiffening_factor", "heart_rate_hz", "normal", "lognormal",
                                                    "uniform", "paper", "physiological", "nan", "inf"]),
                          st.floats(allow_nan=True, allow_infinity=True), st.integers(-2 ** 70, 2 ** 70))


# valid files the generator may start from (then changed by the drawn keys): without them almost every
# random file is refused at its first key, and the loaders past it go untested
BASE_COHORT = {"name": "fuzz", "model": "paper", "subjects": 2, "seed": 1}


BASE_COHORT_PARAMETER = {"path": "heart_rate_hz", "distribution": "normal", "mean": 1.2, "sd": 0.1}


BASE_STUDY = {"name": "fuzz", "model": "paper", "method": "morris", "samples": 4, "seed": 1,
              "outputs": ["aorta_mean_mmhg"]}


BASE_STUDY_PARAMETERS = [{"path": "heart_rate_hz", "low": 1.0, "high": 1.4, "source": "fuzz"},
                         {"path": "stressed_volume_ml", "low": 500, "high": 900, "source": "fuzz"}]


@pytest.mark.slow
def test_cohort_and_study_files_of_any_shape_give_our_error_or_a_study(tmp_path_factory):
    """Cohort and sensitivity files of random shape and type: our InputError, or a file that loads
    and samples (cohort) without any other exception. Fails when no generated file loaded as a
    cohort or as a study."""
    from generator.studies import cohort, sensitivity

    loaded = {"cohort": 0, "study": 0}

    def value(v):
        if isinstance(v, float) and v != v:
            return "nan"
        if isinstance(v, float) and v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return toml_value(v)

    @settings(max_examples=FUZZ_EXAMPLES * 2, deadline=None)
    @given(base=st.sampled_from(["none", "cohort", "study"]),
           top=st.dictionaries(st.sampled_from(COHORT_KEYS + ["bogus"]),
                               st.one_of(cohort_values, st.lists(cohort_values, max_size=3)), max_size=6),
           params=st.lists(st.dictionaries(st.sampled_from(PARAMETER_KEYS + ["bogus"]), cohort_values, max_size=8),
                           max_size=3),
           age=st.one_of(st.none(), st.dictionaries(st.sampled_from(["min_years", "max_years", "x"]), cohort_values,
                                                    max_size=3)))
    def one(base, top, params, age):
        if base != "none":
            top = {**(BASE_COHORT if base == "cohort" else BASE_STUDY), **top}
            given = [BASE_COHORT_PARAMETER] if base == "cohort" else BASE_STUDY_PARAMETERS
            # the drawn tables change the base's first, then add to them
            params = ([{**given[0], **params[0]}] + given[1:] + params[1:]) if params else list(given)
        lines = [f"{k} = {value(v)}" if not isinstance(v, list) else f"{k} = [{', '.join(value(x) for x in v)}]"
                 for k, v in top.items() if k not in ("age", "parameter")]
        if age is not None:
            lines.append("[age]")
            lines += [f"{k} = {value(v)}" for k, v in age.items()]
        for p in params:
            lines.append("[[parameter]]")
            lines += [f"{k} = {value(v)}" for k, v in p.items()]
        f = tmp_path_factory.mktemp("co") / "c.toml"
        f.write_text("\n".join(lines) + "\n")
        try:
            c = cohort.load(f)
        except InputError:
            pass
        else:
            loaded["cohort"] += 1
            if c.subjects <= 2000:
                cohort.sample(c)
        try:
            sensitivity.load(f)
        except InputError:
            pass
        else:
            loaded["study"] += 1

    one()
    assert loaded["cohort"] and loaded["study"], f"files that loaded: {loaded} (every one refused tests the reader only)"
