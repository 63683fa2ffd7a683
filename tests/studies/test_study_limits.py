"""Bounded work (issue 21): a sensitivity study's parameter count and run count, a sweep's points and a
scenario's sites are checked before anything is made for them."""

import itertools
import time

import pytest

from generator.errors import InputError
from generator.model.model import Model
from generator.studies import sensitivity


def _study(tmp_path, parameters: int, samples: int, method: str = "sobol"):
    names = Model.named("paper").vessel_names
    body = [f'name = "wide"\nmodel = "paper"\nmethod = "{method}"\nsamples = {samples}\nseed = 1\n'
            'outputs = ["aorta_mean_mmhg"]\n']
    for k in range(parameters):  # each vessel's modulus, then each one's length
        which, bounds = ("youngs_modulus_mpa", (0.5, 0.6)) if k < len(names) else ("length_cm", (1.0, 2.0))
        body.append(f'[[parameter]]\npath = "vessel.{names[k % len(names)]}.{which}"\n'
                    f'low = {bounds[0]}\nhigh = {bounds[1]}\nsource = "a test"\n')
    f = tmp_path / "wide.toml"
    f.write_text("".join(body))
    return f


def test_a_study_of_72_parameters_is_refused_when_read_naming_the_limit(tmp_path):
    f = _study(tmp_path, 72, 4096)
    start = time.perf_counter()
    with pytest.raises(InputError) as err:
        sensitivity.load(f)
    assert time.perf_counter() - start < 10  # nothing sampled: it was 75 s and 1.5 GB before the first run
    msg = str(err.value)
    assert str(f) in msg
    assert ("too many [[parameter]] tables (value '72'); allowed: ≥ 2 and ≤ 50 parameters "
            "(MAX_PARAMETERS in generator/studies/sensitivity.py)") in msg, msg


@pytest.mark.parametrize("method, samples, runs, formula", [
    ("sobol", 4096, 4096 * 42, "samples x (D + 2) = 4096 x 42"),
    ("morris", 4000, 4000 * 41, "samples x (D + 1) = 4000 x 41")])
def test_a_study_of_more_runs_than_the_limit_is_refused_naming_the_count(tmp_path, method, samples, runs, formula):
    f = _study(tmp_path, 40, samples, method)
    with pytest.raises(InputError) as err:
        sensitivity.load(f)
    msg = str(err.value)
    assert str(f) in msg and "samples" in msg
    assert (f"too many runs: {formula} (value '{runs}'); allowed: ≥ 1 and ≤ 100000 runs "
            "(MAX_RUNS in generator/studies/sensitivity.py)") in msg, msg


def test_the_run_limit_itself_loads(tmp_path):
    # 2048 x (46 + 2) = 98 304 runs, 46 parameters: within both limits
    s = sensitivity.load(_study(tmp_path, 46, 2048))
    assert len(s.parameters) == 46
    assert sensitivity.run_count(s.method, s.samples, len(s.parameters)) == 98_304 <= sensitivity.MAX_RUNS


def test_the_api_refuses_a_repeated_site_and_reads_an_endless_iterator_of_sites_no_further_than_the_model():
    from generator.studies import compare

    m = Model.named("paper")
    with pytest.raises(InputError) as err:
        compare.check_sites(m, ["asc_aorta", "r_radial", "asc_aorta"])
    assert ("sites: site 'asc_aorta' given twice (at position 3; first at position 1) (value 'asc_aorta'); "
            "allowed: each site at most once") in str(err.value), str(err.value)
    n = len(m.vessel_names) + len(m.data.beds) + len([b for b in m.data.blocks if not b.endswith("ventricle")])
    with pytest.raises(InputError) as err:
        compare.check_sites(m, itertools.repeat("asc_aorta"))
    assert (f"sites: more sites than the model has, each at most once (value 'more than {n}'); "
            f"allowed: ≤ {n} sites, each at most once") in str(err.value), str(err.value)
    with pytest.raises(InputError) as err:
        compare.check_sites(m, ["asc_aorta"] * 20000)
    assert "(value '20000')" in str(err.value)
    assert compare.check_sites(m, iter(["r_radial", "asc_aorta"])) == ("r_radial", "asc_aorta")


@pytest.mark.parametrize("values, shown", [(range(10 ** 9), "1000000000"), (itertools.count(), "more than 1000"),
                                           ((x for x in itertools.count()), "more than 1000")])
def test_a_sweep_of_endless_or_huge_values_is_refused_after_reading_one_more_than_the_limit(values, shown):
    import generator as hs

    m = Model.named("paper")
    with pytest.raises(InputError) as err:
        hs.sweep(m, "heart_rate_hz", values)
    assert (f"option --values: sweep size out of range (value '{shown}'); allowed: ≥ 1 and ≤ 1000 points "
            "(MAX_SWEEP_POINTS in generator/studies/compare.py)") in str(err.value), str(err.value)
    if not isinstance(values, range):
        assert next(values) <= 1002  # no more than MAX_SWEEP_POINTS + 1 were read


def test_a_grid_of_several_paths_is_counted_before_its_combinations_are_made():
    import generator as hs

    m = Model.named("paper")
    with pytest.raises(InputError) as err:
        hs.sweep(m, {"heart_rate_hz": range(1000), "stressed_volume_ml": range(1000),
                     "vessel.asc_aorta.length_cm": range(1000)})  # 10^9 combinations were made first
    assert "sweep size out of range (value '1000000000'); allowed: ≥ 1 and ≤ 1000 points" in str(err.value)
