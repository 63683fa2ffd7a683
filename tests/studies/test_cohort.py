"""Virtual cohorts: the cohort file's checks, seeded sampling, the two engines, resuming, and a
real Dask cluster that loses a worker in the middle of a study."""

import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from generator import cli
from generator.errors import InputError
from generator.studies import cohort
from generator.run import executor
from conftest import ROOT
from simulators import require_ngspice

COHORT = """name = "test cohort"
model = "paper"
subjects = {n}
seed = 7
chunk_subjects = {chunk}
[age]
min_years = 25
max_years = 75
[[parameter]]
path = "stiffening_factor"
distribution = "lognormal"
median = 1.0
sigma = 0.2
age_slope_per_year = 0.01
age_reference_years = 25
max = 1.6
source = "assumed, for a test"
[[parameter]]
path = "heart_rate_hz"
distribution = "uniform"
low = 1.0
high = 1.4
source = "assumed, for a test"
"""


def write(tmp_path, n=6, chunk=2, text=COHORT) -> Path:
    f = tmp_path / "c.toml"
    f.write_text(text.format(n=n, chunk=chunk))
    return f


def test_every_problem_of_a_cohort_file_at_once(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('name = "x"\nsubjects = 0\nseeds = 1\n[[parameter]]\npath = "heart_rate_hx"\ndistribution = "normal"\n'
                 'mean = 1\nsd = 0.1\n[[parameter]]\npath = "stiffening_factor"\ndistribution = "gauss"\n'
                 '[[parameter]]\npath = "peripheral_resistance_factor"\ndistribution = "lognormal"\nmedian = -1\n'
                 'sigma = 0.1\n')
    with pytest.raises(InputError) as e:
        cohort.load(f)
    msg = str(e.value)
    assert "unknown key 'seeds' (did you mean 'seed'?)" in msg
    assert "'subjects' must be a whole number from 1 to 1000000 (value '0')" in msg
    assert "parameter 1: unknown parameter path (did you mean 'heart_rate_hz'?)" in msg
    assert "parameter 2: unknown distribution" in msg and "allowed: normal, lognormal, uniform" in msg
    assert "parameter 3: 'median' must be positive" in msg


def test_sampling_is_seeded_and_truncated_to_the_physical_range(tmp_path):
    c = cohort.load(write(tmp_path, n=2000))
    a, b = cohort.sample(c), cohort.sample(c)
    assert a == b  # same seed, same subjects
    stiff = np.array([s["stiffening_factor"] for s in a])
    hr = np.array([s["heart_rate_hz"] for s in a])
    ages = np.array([s["age_years"] for s in a])
    assert stiff.max() <= 1.6 and stiff.min() >= 0.1  # the file's max, the model's factor range
    assert 1.0 <= hr.min() and hr.max() <= 1.4 and abs(hr.mean() - 1.2) < 0.01
    assert 25 <= ages.min() and ages.max() <= 75
    # the median moves with age: ln(median) = 0.01 (age - 25); young subjects below the cut
    young = np.log(stiff[(ages < 30) & (stiff < 1.5)])
    assert abs(np.median(young) - 0.01 * 2.5) < 0.04
    other = cohort.load(write(tmp_path, n=2000, text=COHORT.replace("seed = 7", "seed = 8")))
    assert cohort.sample(other)[0] != a[0]


@pytest.mark.simulator
def test_a_cohort_on_one_and_two_workers_and_its_resume(tmp_path):
    require_ngspice()
    f = write(tmp_path)
    one = cohort.run(f, tmp_path / "one", executor.LocalExecutor(1), figures=False)
    two = cohort.run(f, tmp_path / "two", executor.LocalExecutor(2), figures=False)
    assert [r["subject"] for r in one.rows] == list(range(6))
    assert cohort.same_table(one.rows, two.rows)
    assert not one.failures and all(r["steady_state"] for r in one.rows)
    # a stiffer tree raises the pulse pressure (hand-checked direction; the table is physics, not noise)
    rows = sorted(one.rows, key=lambda r: r["stiffening_factor"])
    assert rows[-1]["vessels.asc_aorta.pulse_mmhg"] > rows[0]["vessels.asc_aorta.pulse_mmhg"]
    # resume: a lost chunk is run again, the others are read back
    parts = tmp_path / "two" / "parts"
    kept = parts / "chunk-00000.parquet"
    before = kept.stat().st_mtime_ns
    (parts / "chunk-00001.parquet").unlink()
    again = cohort.run(f, tmp_path / "two", executor.LocalExecutor(1), figures=False)
    assert kept.stat().st_mtime_ns == before and (parts / "chunk-00001.parquet").exists()
    assert cohort.same_table(again.rows, one.rows)
    # another cohort file into the same folder is refused
    with pytest.raises(Exception, match="holds chunks of another cohort file"):
        cohort.run(write(tmp_path, n=4), tmp_path / "two", figures=False)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.simulator
def test_a_dask_cluster_that_loses_a_worker_loses_no_subject(tmp_path):
    """A real scheduler and two worker processes over TCP (the `dask scheduler` and `dask worker`
    commands); one worker is killed while the study runs; every subject appears exactly once and
    the table equals the local engine's."""
    require_ngspice()
    pytest.importorskip("distributed")
    dask = str(Path(sys.executable).parent / "dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, start_new_session=True)]
    try:
        for _ in range(2):
            procs.append(subprocess.Popen([dask, "worker", address, "--nworkers", "1", "--nthreads", "1",
                                           "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                          env=env, start_new_session=True))
        from distributed import Client

        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        f = write(tmp_path, n=12, chunk=1)  # 12 chunks, as many as 24 subjects in twos: half the runs
        out = tmp_path / "dask"
        run = subprocess.Popen([sys.executable, "-m", "generator", "cohort", str(f), "--scheduler", address,
                                "--results", str(out), "--no-figures"], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=env)
        deadline = time.monotonic() + 120
        while not list((out / "parts").glob("chunk-*.parquet")) and time.monotonic() < deadline:
            time.sleep(0.05)
        at_kill = len(list((out / "parts").glob("chunk-*.parquet")))
        os.killpg(procs[1].pid, signal.SIGKILL)  # a worker (and its nanny) lost mid-study
        stdout, stderr = run.communicate(timeout=300)
        assert run.returncode == 0, stderr[-2000:]
        done = len(list((out / "parts").glob("chunk-*.parquet")))
        assert done == 12 and at_kill < 12, at_kill  # killed in the middle, and still all chunks
        rows = cohort._read_parquet(out / "cohort.parquet")
        assert sorted(r["subject"] for r in rows) == list(range(12))  # each exactly once
        local = cohort.run(f, None, executor.LocalExecutor(2), figures=False)
        assert cohort.same_table(rows, local.rows)
    finally:
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=30)


def test_engine_options_are_checked(capsys):
    assert cli.main(["cohort", "x.toml", "--scheduler", "localhost:8786"]) == 2
    assert "not a scheduler address" in capsys.readouterr().err
    with pytest.raises(InputError, match="worker count out of range"):
        executor.LocalExecutor(0)
    line = executor.progress_line(5, 1, 20, 10.0)
    assert "5/20 done, 1 failed, 15 remaining, 30 s left" in line
    assert not math.isnan(len(line))


def test_sobol_indices_of_the_ishigami_function():
    """The analysis against a closed form: Ishigami (a = 7, b = 0.1) has S1 = (0.314, 0.442, 0)
    and ST = (0.558, 0.442, 0.244) (Saltelli et al. 2008, Global Sensitivity Analysis, 4.2)."""
    from generator.studies import sensitivity

    s = sensitivity.Study("ishigami", "-", "paper", "sobol", 1024, 3, 8, ("y",),
                          tuple((f"x{i}", -math.pi, math.pi, "") for i in range(3)))
    x = sensitivity.sample(s)
    y = np.sin(x[:, 0]) + 7 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])
    ind = sensitivity.analyse(s, x, y)
    assert ind["S1"] == pytest.approx([0.314, 0.442, 0.0], abs=0.04)
    assert ind["ST"] == pytest.approx([0.558, 0.442, 0.244], abs=0.04)
    assert np.all(ind["ST_conf"] > 0)


def test_a_study_file_is_checked(tmp_path):
    from generator.studies import sensitivity

    f = tmp_path / "s.toml"
    f.write_text('name = "s"\nmethod = "sobl"\nsamples = 10\noutputs = ["aorta_mean_mhg"]\n'
                 '[[parameter]]\npath = "heart_rate_hz"\nlow = 0.2\nhigh = 2\n')
    with pytest.raises(InputError) as e:
        sensitivity.load(f)
    msg = str(e.value)
    assert "unknown method (did you mean 'sobol'?)" in msg
    assert "'samples' must be a whole number from 16 to 65536 (a power of 2 for Sobol)" in msg
    assert "no number of summary.json for the paper model (did you mean 'aorta_mean_mmhg'?)" in msg
    assert "a study needs at least two [[parameter]] tables" in msg


@pytest.mark.simulator
def test_a_small_sobol_study_of_the_paper_model(tmp_path):
    """Cardiac output: the heart rate drives it (CO = SV x HR with the PWL ventricle), the arteries'
    stiffness hardly; pulse pressure: stiffness matters."""
    from generator.studies import sensitivity

    require_ngspice()
    f = tmp_path / "s.toml"
    f.write_text('name = "s"\nmodel = "paper"\nmethod = "sobol"\nsamples = 16\nseed = 1\nchunk_subjects = 16\n'
                 'outputs = ["cardiac_output_ml_s", "vessels.asc_aorta.pulse_mmhg"]\n'
                 '[[parameter]]\npath = "heart_rate_hz"\nlow = 1.0\nhigh = 1.4\n'
                 '[[parameter]]\npath = "stiffening_factor"\nlow = 0.7\nhigh = 1.5\n')
    r = sensitivity.run(f, tmp_path / "out", executor.LocalExecutor(2), figures=False)
    assert len(r.rows) == 16 * (2 + 2)
    co, pp = r.indices["cardiac_output_ml_s"], r.indices["vessels.asc_aorta.pulse_mmhg"]
    assert co["ST"][0] > 0.5 and co["ST"][0] > 3 * co["ST"][1], co
    assert pp["ST"][1] > 0.2, pp
    assert (tmp_path / "out" / "indices.csv").read_text().startswith("output,parameter,S1,S1_conf,ST,ST_conf\n")


def test_contractility_scales_the_left_ventricles_ees_only():
    from generator.model.model import Model

    m = Model.physiological()
    c = m.with_contractility(1.25)
    assert c.data.elastance["left"].ees_pa_per_m3 == pytest.approx(1.25 * m.data.elastance["left"].ees_pa_per_m3)
    assert c.data.elastance["right"] == m.data.elastance["right"]
    assert c.changes == ("left ventricular contractility (Ees) x 1.25",)
    with pytest.raises(InputError, match="contractility needs elastance ventricles"):
        Model.default().with_contractility(1.25)
    with pytest.raises(InputError, match="out of range"):
        m.with_contractility(20)


@pytest.mark.simulator
def test_engine_dask_without_a_scheduler_starts_a_local_cluster(tmp_path):
    """`--engine dask` alone: a local Dask cluster for the run, the same table as the pool's;
    a sweep goes through the same interface."""
    require_ngspice()
    pytest.importorskip("distributed")
    f = write(tmp_path, n=4, chunk=1)
    dask = cohort.run(f, None, executor.executor("dask", 2), figures=False)
    local = cohort.run(f, None, executor.LocalExecutor(1), figures=False)
    assert dask.engine == "dask" and cohort.same_table(dask.rows, local.rows)


BASE = 'name = "t"\nmodel = "paper"\nsubjects = 4\nseed = 1\n'


@pytest.mark.parametrize("body,message", [
    ('[[parameter]]\npath = "heart_rate_hz"\ndistribution = ["normal"]\nmean = 1\nsd = 0.1\n', "unknown distribution"),
    ('[[parameter]]\npath = "heart_rate_hz"\ndistribution = "uniform"\nlow = 100\nhigh = 200\n',
     "[low, high] (moved by the age trend) leaves the allowed range"),
    ('[[parameter]]\npath = "heart_rate_hz"\ndistribution = "normal"\nmean = 50\nsd = 0.1\n',
     "less than 1% of the distribution lies within the allowed range"),
    ('[[parameter]]\npath = "contractility_factor"\ndistribution = "normal"\nmean = 1\nsd = 0.1\n',
     "contractility needs elastance ventricles"),
    ('[[parameter]]\npath = "heart_rate_hz"\ndistribution = "normal"\nmean = 1.2\nsd = 0.1\nmedian = 5\n',
     "'median' is not a parameter of the normal distribution"),
    ('[age]\nmin_years = 20\nmax_years = 30\nmean_years = 5\n[[parameter]]\npath = "heart_rate_hz"\n'
     'distribution = "normal"\nmean = 1.2\nsd = 0.1\n', "[age]: unknown key 'mean_years'"),
    ('[[parameter]]\npath = "stenosis.r_femoral.area_reduction_percent"\ndistribution = "uniform"\nlow = 50\n'
     'high = 120\n', "leaves the allowed range"),
    ('[[parameter]]\npath = "vessel.asc_aorta.radius_cm"\ndistribution = "uniform"\nlow = 1\nhigh = 2\n'
     '[[parameter]]\npath = "vessel.asc_aorta.area_cm2"\ndistribution = "uniform"\nlow = 5\nhigh = 6\n',
     "set the same geometry"),
])
def test_cohort_files_with_wrong_shapes_ranges_or_keys_are_refused_by_name(tmp_path, body, message):
    f = tmp_path / "c.toml"
    f.write_text(BASE + body)
    with pytest.raises(InputError) as e:
        cohort.load(f)
    assert message in str(e.value)


def test_a_spread_far_wider_than_the_range_is_uniform_within_it(tmp_path):
    f = tmp_path / "c.toml"
    f.write_text(BASE.replace("subjects = 4", "subjects = 2000") +
                 '[[parameter]]\npath = "stiffening_factor"\ndistribution = "normal"\nmean = 1\nsd = 1e20\n')
    x = np.array([s["stiffening_factor"] for s in cohort.sample(cohort.load(f))])
    assert 0.1 <= x.min() < 0.2 and 9.8 < x.max() <= 10 and abs(x.mean() - 5.05) < 0.3


def test_study_outputs_that_are_null_or_yes_no_are_refused(tmp_path):
    from generator.studies import sensitivity

    f = tmp_path / "s.toml"
    f.write_text('name = "s"\nsamples = 16\noutputs = ["lv_ejection_fraction", "steady_state", "aorta_mean_mmhg",'
                 ' "aorta_mean_mmhg"]\n[[parameter]]\npath = "heart_rate_hz"\nlow = 1\nhigh = 1.4\n'
                 '[[parameter]]\npath = "contractility_factor"\nlow = 0.8\nhigh = 1.2\n')
    with pytest.raises(InputError) as e:
        sensitivity.load(f)
    msg = str(e.value)
    assert "null or a yes/no for the paper model" in msg and "'lv_ejection_fraction'" in msg and "'steady_state'" in msg
    assert "an output given twice" in msg and "contractility needs elastance ventricles" in msg


def test_bad_scheduler_addresses_and_engine_conflicts(capsys):
    for address in ("tcp://", "inproc://x", "tcp://127.0.0.1:99999"):
        with pytest.raises(InputError, match="not a scheduler address"):
            executor.DaskExecutor(address)
    with pytest.raises(InputError, match="a scheduler address is for the Dask engine"):
        executor.executor("local", 1, "tcp://127.0.0.1:8786")


@pytest.mark.simulator
def test_reused_parts_must_hold_their_own_subjects_and_errors_say_why(tmp_path, capsys):
    import shutil

    require_ngspice()
    f = write(tmp_path, n=4, chunk=2)
    out = tmp_path / "out"
    first = cohort.run(f, out, figures=False)
    parts = out / "parts"
    shutil.copy(parts / "chunk-00001.parquet", parts / "chunk-00000.parquet")  # subjects 2, 3 in chunk 0
    again = cohort.run(f, out, figures=False)
    assert [r["subject"] for r in again.rows] == [0, 1, 2, 3] and cohort.same_table(again.rows, first.rows)
    # a results path that is a file: our message, exit 2
    (tmp_path / "file").write_text("x")
    assert cli.main(["cohort", str(f), "--results", str(tmp_path / "file"), "--jobs", "1", "--no-figures"]) == 2
    assert f"cannot write to the results folder {tmp_path / 'file'}: it exists and is not a folder" in capsys.readouterr().err
    # a failed subject keeps its drawn input and says why (the problem, not the InputError's header)
    row = cohort.run_chunk(("paper", [{"subject": 0, "heart_rate_hz": 100.0}]))[0]
    assert row["heart_rate_hz"] == 100.0 and "heart rate" in row["error"] and "out of range" in row["error"], row


# --- factors on named vessels; reference bands; the shipped studies, small ----------------------

def test_a_factor_on_named_vessels_changes_those_only(tmp_path):
    from generator.model.model import Model

    m = Model.physiological()
    aorta = ("asc_aorta", "thoracic_aorta")
    s = cohort.apply(m, "stiffening_factor[asc_aorta,thoracic_aorta]", 2.0)
    for v in m.vessel_names:
        ratio = s.vessel(v).properties.modulus_pa / m.vessel(v).properties.modulus_pa
        assert ratio == pytest.approx(2.0 if v in aorta else 1.0), v
    r = cohort.apply(m, "peripheral_resistance_factor[r_int_carotid]", 1.5)
    changed = [(a.attach_to, b.r1_pa_s_per_m3 / a.r1_pa_s_per_m3) for a, b in zip(m.data.beds, r.data.beds)
               if b != a]
    assert changed == [("r_int_carotid", pytest.approx(1.5))]
    assert cohort.physical_range(m, "stiffening_factor[asc_aorta]") == cohort.physical_range(m, "stiffening_factor")
    f = write(tmp_path, text=COHORT.replace('path = "stiffening_factor"', 'path = "stiffening_factor[asc_aorta,thoracic_aort]"')
              .replace('path = "heart_rate_hz"', 'path = "heart_rate_hz[asc_aorta]"'))
    with pytest.raises(InputError) as e:
        cohort.load(f)
    msg = str(e.value)
    assert "parameter 1: unknown vessel (did you mean 'thoracic_aorta'?) (value 'thoracic_aort')" in msg
    assert ("parameter 2: only stiffening_factor and peripheral_resistance_factor take a list of vessels in brackets "
            "(value 'heart_rate_hz[asc_aorta]')") in msg


def test_the_shipped_reference_bands_and_a_broken_copy(tmp_path):
    from generator.studies import reference_bands as rb

    bands = rb.load()
    assert len(bands) == 126
    pwv = [b for b in bands if b.quantity == "cf_pwv" and "optimal BP" in b.population]
    assert [b.label for b in pwv] == ["< 30", "30-39", "40-49", "50-59", "60-69", ">= 70"]
    assert [b.centre for b in pwv] == [6.0, 6.5, 6.8, 7.5, 8.7, 10.1]
    assert [b for b in bands if b.suspect] == [b for b in bands if b.quantity == "central_pp" and b.sex == "female"
                                               and b.age_min_years == 70]
    lines = rb.resources.REFERENCE_BANDS.read_text().splitlines()
    lines[1] = lines[1].replace("median(p10-p90),6.0,5.2,7.0", "median(p10-p90),8.0,5.2,7.0")
    lines[2] = lines[2].replace("median(p10-p90)", "mean+-2SD")
    lines[3] = lines[3].replace("cf_pwv,m/s,all,40,49", "cf_pwv,m/s,all,49,40")
    lines[4] = lines[4].replace("cf_pwv,m/s,all", "cf_pvw,m/s,all")
    lines[5] = lines[5].replace("cf_pwv,m/s,all", "cf_pwv,m/s,both")
    lines[7] = lines[7].replace("cf_pwv,m/s,all,,29", "cf_pwv,m/s,all,,29.5")
    (tmp_path / "b.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError) as e:
        rb.load(tmp_path / "b.csv")
    msg = str(e.value)
    assert "row 1, column 'centre': the centre must lie between low and high (value '5.2 <= 8 <= 7')" in msg
    assert "row 2, column 'statistic': unknown statistic (value 'mean+-2SD'); allowed: mean+-SD, median(p10-p90)" in msg
    assert "row 3, column 'age_min_years': age_min_years above age_max_years (value '49 > 40')" in msg
    assert "row 4, column 'quantity': unknown quantity (did you mean 'cf_pwv'?) (value 'cf_pvw')" in msg
    assert "row 5, column 'sex': unknown sex (value 'both'); allowed: all, male, female" in msg
    assert "row 7, column 'age_max_years': ages of a band are whole years (value '29.5')" in msg


def test_a_cohort_against_bands_hand_derived():
    """Ages 30.0 and 39.9 fall in 30-39, 40.0 in 40-49; numpy's percentiles (linear) of three values;
    the share inside the band's [low, high], ends included."""
    from generator.studies import reference_bands as rb

    band = lambda lo, hi: rb.Band("cf_pwv", "m/s", "all", lo, hi, "median(p10-p90)", 7.0, 6.0, 8.0, "p", "s")
    rows = [{"age_years": 30.0, "pwv_cf_m_s": 6.0, "error": ""}, {"age_years": 35.0, "pwv_cf_m_s": 8.5, "error": ""},
            {"age_years": 39.9, "pwv_cf_m_s": 7.0, "error": ""}, {"age_years": 40.0, "pwv_cf_m_s": 9.0, "error": ""},
            {"age_years": 60.0, "pwv_cf_m_s": 7.5, "error": ""}, {"age_years": 70.0, "pwv_cf_m_s": 1.0, "error": "x"}]
    # bands beyond the ages of the finished subjects (30 to 60) are left out; one within them may be empty
    out = rb.compare(rows, [band(30, 39), band(40, 49), band(50, 59), band(None, 29), band(61, None), band(60, None)],
                     "cf_pwv")
    assert [(c.band.label, c.subjects) for c in out] == [("30-39", 3), ("40-49", 1), ("50-59", 0), (">= 60", 1)]
    first = out[0]
    assert (first.median, first.p10, first.p90) == (7.0, pytest.approx(6.2), pytest.approx(8.2))
    assert first.inside == pytest.approx(2 / 3)  # 6.0 and 7.0 inside, 8.5 above
    assert out[1].inside == 0.0 and math.isnan(out[2].median)


def test_element_pwv_doubles_when_every_wall_is_four_times_stiffer():
    """C is proportional to 1/E (formula 3), L does not depend on E: every sqrt(L C) halves."""
    from generator.model.model import Model
    from generator.reports import cohort_report

    m = Model.physiological()
    assert cohort_report.element_pwv_m_s(m.with_stiffening(4.0)) == pytest.approx(2 * cohort_report.element_pwv_m_s(m))


@pytest.mark.simulator
def test_the_shipped_healthy_adults_cohort_small(tmp_path):
    """cohorts/healthy_adults.toml with 4 subjects (two chunks of 2, one a worker; aged 34, 57, 48 and 44):
    every subject runs; the comparison tables have the bands the cohort reaches."""
    import dataclasses

    from generator import resources
    from generator.studies import reference_bands as rb
    from generator.reports import cohort_report

    require_ngspice()
    c = cohort.load(resources.CHECKOUT / "cohorts" / "healthy_adults.toml")
    assert (c.model, c.subjects, c.age_years) == ("physiological", 200, (25.0, 75.0))
    small = dataclasses.replace(c, subjects=4, chunk_subjects=2)
    r = cohort.run(small, tmp_path / "h", executor.LocalExecutor(2), figures=False)
    assert not r.failures
    for row in r.rows:
        assert 4.0 < row["pwv_cf_m_s"] < 15.0 and 25 <= row["age_years"] <= 75
    comparisons = cohort_report.healthy_comparisons(r, rb.load())
    lines = cohort_report.healthy_section(r, comparisons)
    assert sum(x.subjects for x in comparisons[("cf_pwv", "optimal BP")]) == 4
    assert any(line.startswith("| 30-39 |") or line.startswith("| 40-49 |") for line in lines)


@pytest.mark.simulator
def test_the_shipped_sensitivity_study_small(tmp_path):
    """cohorts/sensitivity_physiological.toml as a Morris screening of 2 trajectories (18 runs, in two
    chunks of 9: one chunk a worker): the brain's flow share is driven by the internal carotid's area, the mean
    pressure not by it. Two are enough: each of the first four trajectories (the first two of a 4-trajectory
    design are this design) has both orders in its own elementary effects (measured 2026-12-17: the carotid's
    |EE| on the brain share 1.8 to 5 times the next one's, on the mean pressure at least 200 times below
    the peripheral resistance's), so every mean of them has them too."""
    import dataclasses

    from generator import resources
    from generator.studies import sensitivity

    require_ngspice()
    s = sensitivity.load(resources.CHECKOUT / "cohorts" / "sensitivity_physiological.toml")
    small = dataclasses.replace(s, method="morris", samples=2, chunk_subjects=len(s.parameters) + 1)
    r = sensitivity.run(small, tmp_path / "s", executor.LocalExecutor(2), figures=False)
    assert len(r.rows) == 2 * (len(s.parameters) + 1)
    names = [p[0] for p in s.parameters]
    brain = r.indices["flow_share_percent.brain"]["mu_star"]
    carotid = names.index("vessel.r_int_carotid.area_cm2")
    assert int(np.argmax(brain)) == carotid
    mean = r.indices["aortic_root_mean_mmhg"]["mu_star"]
    assert mean[names.index("peripheral_resistance_factor")] > mean[carotid]


def test_a_cohort_file_with_a_byte_order_mark_reads_as_without(tmp_path):
    plain = cohort.load(write(tmp_path))
    f = tmp_path / "bom.toml"
    f.write_bytes(b"\xef\xbb\xbf" + COHORT.format(n=6, chunk=2).encode())
    assert cohort.sample(cohort.load(f)) == cohort.sample(plain)


@pytest.mark.slow
def test_a_scheduler_that_cannot_be_reached_leaves_no_folder(tmp_path):
    c = cohort.load(write(tmp_path))
    ex = executor.DaskExecutor(f"tcp://127.0.0.1:{_free_port()}", connect_timeout_s=1.0)
    with pytest.raises(Exception, match="cannot reach the Dask scheduler"):
        cohort.run(c, tmp_path / "out", ex, figures=False)
    assert not (tmp_path / "out").exists()
    # a folder that was there before stays, its earlier chunks too
    (tmp_path / "kept" / "parts").mkdir(parents=True)
    (tmp_path / "kept" / "parts" / "note.txt").write_text("x")
    with pytest.raises(Exception, match="cannot reach the Dask scheduler"):
        cohort.run(c, tmp_path / "kept", ex, figures=False)
    assert (tmp_path / "kept" / "parts" / "note.txt").exists()


def test_cohort_exit_codes_tell_failed_from_unsteady(tmp_path, monkeypatch, capsys):
    """1: a subject failed; 4: all ran, some without a periodic steady state (as simulate); 0: all steady."""
    f = write(tmp_path)

    def fake_run(errors):
        def run(c, out, ex, fmt, figures, progress):
            rows = [{"subject": i, "error": e} for i, e in enumerate(errors)]
            return cohort.CohortResult(c, rows, out, 0.1, "local")
        return run

    for errors, code, said in ((["", ""], 0, "0 failed, 0 without"), (["", cohort.UNSTEADY], 4, "0 failed, 1 without"),
                               ([cohort.UNSTEADY, "ngspice failed"], 1, "1 failed, 1 without")):
        monkeypatch.setattr(cohort, "run", fake_run(errors))
        assert cli.main(["cohort", str(f), "--jobs", "1", "--results", str(tmp_path / "o")]) == code
        assert f"2 subjects in 0.1 s on the local engine; {said} a periodic steady state" in capsys.readouterr().out


@pytest.mark.simulator
def test_calibration_jacobian_on_two_workers_gives_the_serial_fit(tmp_path):
    """Two evaluations of the paper fit (one step, one Jacobian of 10 columns): on two local
    workers the same parameters to the last bit as in this process, and a step was taken."""
    from generator.model.data import load
    from generator.studies import calibrate

    require_ngspice()
    data = load()  # its values are the fit's optimum: start from a stressed volume 20 % above it
    theta0 = calibrate.current(data)
    ds = calibrate.apply(data, {**theta0, "stressed_volume": 1.2 * theta0["stressed_volume"]})
    quiet = lambda *a: None
    serial, _ = calibrate.fit(ds, max_evaluations=2, log=quiet)
    parallel, _ = calibrate.fit(ds, max_evaluations=2, log=quiet, ex=executor.LocalExecutor(2))
    assert parallel == serial
    start = calibrate.current(ds)
    assert any(abs(serial[k] - start[k]) > 1e-6 * max(1.0, abs(start[k])) for k in start)


@pytest.mark.slow
def test_kept_starts_a_local_dask_cluster_once_for_a_block():
    """calibrate's Jacobians: many short runs on one cluster; its address is gone after the block."""
    pytest.importorskip("distributed")
    with executor.kept(executor.DaskExecutor(None, jobs=1)) as ex:
        address = ex.scheduler
        assert address.startswith("tcp://")
        assert executor.map_items(ex, math.sqrt, [4.0, 9.0]) == [2.0, 3.0]
        assert executor.map_items(ex, math.sqrt, [16.0]) == [4.0] and ex.scheduler == address
    gone = executor.DaskExecutor(address, connect_timeout_s=1.0)
    with pytest.raises(Exception, match="cannot reach the Dask scheduler"):
        executor.map_items(gone, math.sqrt, [1.0])
    local = executor.LocalExecutor(1)
    with executor.kept(local) as same:
        assert same is local


def test_one_vessel_list_two_spellings_is_one_parameter(tmp_path):
    """Blanks and order inside the brackets do not make another parameter (the draws would multiply)."""
    from generator.studies import sensitivity

    text = COHORT.replace('path = "stiffening_factor"', 'path = " stiffening_factor[ asc_aorta , thoracic_aorta ]"')
    c = cohort.load(write(tmp_path, text=text))
    assert c.parameters[0].path == "stiffening_factor[asc_aorta,thoracic_aorta]"
    assert "stiffening_factor[asc_aorta,thoracic_aorta]" in cohort.sample(c)[0]
    twice = text.replace('path = "heart_rate_hz"\ndistribution = "uniform"\nlow = 1.0\nhigh = 1.4',
                         'path = "stiffening_factor[thoracic_aorta,asc_aorta]"\ndistribution = "uniform"\nlow = 1.0\n'
                         'high = 1.4')
    with pytest.raises(InputError, match=r"parameter 2: 'stiffening_factor\[thoracic_aorta,asc_aorta\]' given twice \(as parameter 1 already\)"):
        cohort.load(write(tmp_path, text=twice))
    study = tmp_path / "s.toml"
    study.write_text('name = "s"\nmodel = "paper"\nmethod = "morris"\nsamples = 4\noutputs = ["aorta_mean_mmhg"]\n'
                     '[[parameter]]\npath = "stiffening_factor[asc_aorta,thoracic_aorta]"\nlow = 0.5\nhigh = 2\n'
                     '[[parameter]]\npath = "stiffening_factor[thoracic_aorta, asc_aorta]"\nlow = 0.5\nhigh = 2\n')
    with pytest.raises(InputError, match=r"parameter 2: 'stiffening_factor\[thoracic_aorta,asc_aorta\]' given twice"):
        sensitivity.load(study)
    for bad in ("stiffening_factor[", "stiffening_factor[asc_aorta]x"):
        with pytest.raises(InputError, match="a list of vessels is written base\\[vessel,vessel\\] at the end"):
            cohort.load(write(tmp_path, text=COHORT.replace('path = "stiffening_factor"', f'path = "{bad}"')))


def test_an_input_error_comes_back_from_a_worker_whole():
    import pickle

    from generator.errors import Problem

    e = InputError([Problem("f.toml", "bad value", column="x", value="1")])
    back = pickle.loads(pickle.dumps(e))
    assert type(back) is InputError and back.problems == e.problems and str(back) == str(e)


def test_bands_of_one_population_and_a_report_of_sparse_data():
    """'normal BP' is not 'high-normal BP'; the healthy-adults section says nothing the numbers do not
    carry (no subject ran; no ages; one age band) and does not fail."""
    import dataclasses

    from generator import resources
    from generator.studies import reference_bands as rb
    from generator.reports import cohort_report

    bands = rb.load()
    normal = [b for b in bands if b.quantity == "cf_pwv" and rb.in_population(b, "normal BP")]
    assert [b.centre for b in normal] == [6.4, 6.7, 7.4, 8.1, 9.3, 11.1]
    c = cohort.load(resources.CHECKOUT / "cohorts" / "healthy_adults.toml")
    row = {"subject": 0, "age_years": 44.0, "pwv_cf_m_s": 7.0, "aortic_root_pulse_mmhg": 36.0, "error": "",
           "max_beat_change_mmhg": 0.01}
    cases = {"failed": [dict(row, error="ngspice failed")], "one band": [row, dict(row, subject=1, age_years=46.0)],
             "unsteady": [dict(row, error=cohort.UNSTEADY, max_beat_change_mmhg=0.3)]}
    for name, rows in cases.items():
        r = cohort.CohortResult(c, rows, None, 1.0, "local")
        text = "\n".join(cohort_report.healthy_section(r, cohort_report.healthy_comparisons(r, bands)))
        assert "rises" not in text, name  # a trend needs two bands
        if name == "unsteady":
            assert "| 40-49 | 1 | 7.0 (7.0-7.0) |" in text and "their last beat is compared" in text
        if name == "failed":
            assert "| 40-49 |" not in text and "1 failed" in text  # no subject ran: no band rows
    falling = [dict(row, age_years=26.0, pwv_cf_m_s=8.0), dict(row, subject=1, age_years=72.0, pwv_cf_m_s=6.0,
                                                               **{"aortic_root_pulse_mmhg": 110.0})]
    r = cohort.CohortResult(dataclasses.replace(c, model="paper"), falling, None, 1.0, "local")
    text = "\n".join(cohort_report.healthy_section(r, cohort_report.healthy_comparisons(r, bands)))
    assert "the model's PWV falls to 0.75 of it where the measured one rises 1.68-fold" in text
    r = cohort.CohortResult(dataclasses.replace(c, age_years=None), [row], None, 1.0, "local")
    assert cohort_report.healthy_section(r, {})[-1] == "The cohort has no ages: nothing to compare with bands by age."


@pytest.mark.slow
def test_an_unreachable_scheduler_leaves_no_nested_folders(tmp_path):
    c = cohort.load(write(tmp_path))
    ex = executor.DaskExecutor(f"tcp://127.0.0.1:{_free_port()}", connect_timeout_s=1.0)
    with pytest.raises(Exception, match="cannot reach the Dask scheduler"):
        cohort.run(c, tmp_path / "deep" / "a" / "b", ex, figures=False)
    assert not (tmp_path / "deep").exists()
    with pytest.raises(Exception, match="cannot reach the Dask scheduler"):
        cohort.run(c, tmp_path / "x" / ".." / "y" / "z", ex, figures=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_a_factor_whose_vessels_are_all_set_later_is_refused(tmp_path):
    text = COHORT.replace('path = "stiffening_factor"', 'path = "stiffening_factor[asc_aorta]"').replace(
        'path = "heart_rate_hz"\ndistribution = "uniform"\nlow = 1.0\nhigh = 1.4',
        'path = "vessel.asc_aorta.youngs_modulus_mpa"\ndistribution = "uniform"\nlow = 0.3\nhigh = 0.5')
    with pytest.raises(InputError, match=r"parameter 1: 'stiffening_factor\[asc_aorta\]' acts on nothing"):
        cohort.load(write(tmp_path, text=text))
    # a factor on every vessel before one modulus set outright acts on the others: allowed
    cohort.load(write(tmp_path, text=text.replace("stiffening_factor[asc_aorta]", "stiffening_factor")))
    # the paper model's peripheral resistance factor scales the arteriole block's R alone
    block = COHORT.replace('path = "stiffening_factor"', 'path = "peripheral_resistance_factor"').replace(
        'path = "heart_rate_hz"\ndistribution = "uniform"\nlow = 1.0\nhigh = 1.4',
        'path = "block.arterioles.r_pa_s_per_ml"\ndistribution = "uniform"\nlow = 60\nhigh = 80')
    with pytest.raises(InputError, match=r"parameter 1: 'peripheral_resistance_factor' acts on nothing: later "
                                         r"parameters set every value it scales outright \(block.arterioles"):
        cohort.load(write(tmp_path, text=block))


@pytest.mark.simulator
def test_segment_delays_follow_a_stiffened_thoracic_aorta():
    """Walls x4 in the thoracic aorta: its sqrt(L C) halves exactly (C ~ 1/E, formula 3) and the
    foot's delay over it shrinks; the common iliac, unchanged, keeps its sqrt(L C)."""
    from generator.model.model import Model
    from generator.simulation.solution import simulate
    from generator.reports import cohort_report

    require_ngspice()
    m = Model.physiological()
    s = m.with_stiffening(4.0, ["thoracic_aorta"])
    a, b = cohort_report.segment_delays(m, simulate(m)), cohort_report.segment_delays(s, simulate(s))
    assert list(a) == ["thoracic_aorta", "abdominal_aorta_1", "abdominal_aorta_2", "r_common_iliac"]
    assert b["thoracic_aorta"][1] == pytest.approx(a["thoracic_aorta"][1] / 2)
    assert b["r_common_iliac"][1] == pytest.approx(a["r_common_iliac"][1])
    assert b["thoracic_aorta"][0] < 0.8 * a["thoracic_aorta"][0]
    assert all(d > 0 for d, _ in a.values())


@pytest.mark.parametrize("value,shown", [("nan", "nan"), ('"0.1"', "0.1"), ("true", "True"), ("[0.1]", "[0.1]")])
def test_a_bad_number_of_a_cohort_is_reported_as_given(tmp_path, value, shown):
    """sd = nan was reported as "value '0.0'" (a stand-in the later checks saw)."""
    f = write(tmp_path, text=COHORT.replace("sigma = 0.2", f"sigma = {value}"))
    with pytest.raises(InputError) as e:
        cohort.load(f)
    msg = str(e.value)
    assert f"parameter 1: 'sigma' must be a number: not a " in msg and f"(value '{shown}')" in msg
    assert "'0.0'" not in msg and "must be positive" not in msg
    f = write(tmp_path, text=COHORT.replace("median = 1.0", "median = 1.0\nmax = inf").replace("max = 1.6\n", ""))
    assert cohort.load(f).parameters[0].high == pytest.approx(10.0)  # an open bound is the physical range's


@pytest.mark.parametrize("key,old", [("name", 'name = "test cohort"'), ("source", 'source = "assumed, for a test"')])
def test_terminal_escapes_in_a_cohort_file_are_refused(tmp_path, key, old):
    f = write(tmp_path, text=COHORT.replace(old, f'{key} = "\\u001b]0;title\\u0007x"', 1))
    with pytest.raises(InputError) as e:
        cohort.load(f)
    assert f"'{key}' holds the character U+001B" in str(e.value) and "\x1b" not in str(e.value)


def test_a_study_file_follows_the_number_and_text_rules(tmp_path):
    from generator.studies import sensitivity

    f = tmp_path / "s.toml"
    f.write_text('name = "s"\nmethod = "morris"\nsamples = 4\noutputs = ["aorta_mean_mmhg"]\n'
                 '[[parameter]]\npath = "heart_rate_hz"\nlow = "1"\nhigh = 2\n'
                 '[[parameter]]\npath = "stiffening_factor"\nlow = 1\nhigh = 2\nsource = "\\u001b[2J"\n')
    with pytest.raises(InputError) as e:
        sensitivity.load(f)
    msg = str(e.value)
    assert "parameter 1: 'low' must be a number: not a real number (a str) (value '1')" in msg
    assert "parameter 2: 'source' holds the character U+001B" in msg
