"""How the engines scale: ``make cohorts`` writes docs/cohorts.md from one run.

Measured: the wall time of a cohort (``cohorts/paper_spread.toml``, 1000 subjects of the paper
model) on 1 and 2 local workers and on a two-worker Dask cluster over TCP (``dask scheduler``
and ``dask worker`` processes, as a user runs them); the cost per subject (median of the
table's ``wall_s``); the scheduler's overhead per task (a batch of empty tasks on the same
cluster). From those, on paper, a 100 000-subject study on 10 and 100 machines. The shipped
healthy-adults cohort (``cohorts/healthy_adults.toml``, physiological model) against the
published reference bands of carotid-femoral PWV and central pulse pressure by age
(``generator.studies.reference_bands``), and the shipped sensitivity study.
"""

from __future__ import annotations

import math
import os
import platform
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from generator import resources
from generator.model import units, variants
from generator.studies import cohort as cohorts
from generator.run import executor

COHORT_FILE = (resources.CHECKOUT or Path(".")) / "cohorts" / "paper_spread.toml"
STUDY_FILE = (resources.CHECKOUT or Path(".")) / "cohorts" / "sensitivity_physiological.toml"
HEALTHY_FILE = (resources.CHECKOUT or Path(".")) / "cohorts" / "healthy_adults.toml"
PWV_POPULATIONS = ("optimal BP", "normal BP")  # of the RVASC rows: the healthy end of the reference population
EMPTY_TASKS = 400


def _nothing(x):
    return x


class Cluster:
    """A scheduler and ``workers`` single-threaded worker processes on localhost, over TCP."""

    def __init__(self, workers: int = 2):
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.address = f"tcp://127.0.0.1:{port}"
        dask = str(Path(sys.executable).parent / "dask")
        from generator.run.engines import parent_death_signal

        # its own session (a Ctrl-C reaches it through close()), but gone with this process (Linux), even killed
        quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL, "start_new_session": True,
                 "preexec_fn": parent_death_signal(signal.SIGTERM)}
        self.procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                        "--no-dashboard"], **quiet)]
        self.procs += [subprocess.Popen([dask, "worker", self.address, "--nworkers", "1", "--nthreads", "1",
                                         "--no-dashboard"], **quiet) for _ in range(workers)]
        from distributed import Client

        with Client(self.address, timeout=60) as client:
            client.wait_for_workers(workers, timeout=60)

    def overhead_s(self, tasks: int = EMPTY_TASKS) -> float:
        from distributed import Client, wait

        with Client(self.address) as client:
            start = time.perf_counter()
            wait(client.map(_nothing, range(tasks), pure=False))
            return (time.perf_counter() - start) / tasks

    def close(self) -> None:
        for p in self.procs:
            try:
                os.killpg(p.pid, signal.SIGTERM)
            except ProcessLookupError:
                pass
        for p in self.procs:
            p.wait(timeout=30)


def measure(path: Path = COHORT_FILE) -> dict:
    c = cohorts.load(path)
    out = {"subjects": c.subjects, "chunk": c.chunk_subjects, "file": str(path)}
    tables = {}
    for name, make in (("local, 1 worker", lambda: executor.LocalExecutor(1)),
                       ("local, 2 workers", lambda: executor.LocalExecutor(2))):
        r = cohorts.run(c, None, make(), figures=False)
        out[name] = r.elapsed_s
        tables[name] = r.rows
    cluster = Cluster(2)
    try:
        r = cohorts.run(c, None, executor.DaskExecutor(cluster.address), figures=False)
        out["Dask, 2 workers over TCP"] = r.elapsed_s
        tables["dask"] = r.rows
        out["overhead_s"] = cluster.overhead_s()
    finally:
        cluster.close()
    out["per_subject_s"] = statistics.median(row["wall_s"] for row in tables["local, 1 worker"])
    out["cohort_figure"] = cohorts.figure(cohorts.CohortResult(c, tables["local, 1 worker"], None, 0.0, "local"))
    out["same_table"] = all(cohorts.same_table(tables["local, 1 worker"], t) for t in tables.values())
    out["failed"] = sum(1 for row in tables["local, 1 worker"] if row["error"])
    return out


def measure_sensitivity(path: Path = STUDY_FILE, jobs: int = 2):
    from generator.studies import sensitivity

    return sensitivity.run(path, None, executor.LocalExecutor(jobs), figures=False)


def measure_healthy(path: Path = HEALTHY_FILE, jobs: int = 2):
    return cohorts.run(path, None, executor.LocalExecutor(jobs), figures=False)


def _from_root(model, vessel: str) -> list[str]:
    """The vessels from the aortic root to ``vessel``, in that order."""
    parent = {v.name: v.parent for v in model.data.vessels}
    path = [vessel]
    while parent[path[-1]] is not None:
        path.append(parent[path[-1]])
    return path[::-1]


def _transit_s(model, vessel: str) -> float:
    """sqrt(L C) of a vessel's whole R-L-C (formulas (2) and (3))."""
    from generator.netlist import compartments

    rlc = compartments.vessel_rlc(model.data, model.data.vessel(vessel))
    return math.sqrt(rlc.l_pa_s2_per_m3 * rlc.c_m3_per_pa)


def element_pwv_m_s(model) -> float:
    """The carotid-femoral PWV the elements imply: the path difference of ``metrics.PWV_SITES``
    over the difference of their transit times, each vessel's ``_transit_s`` summed from the heart."""
    from generator.results.metrics import PWV_SITES

    def transit(site):
        path = _from_root(model, site)
        return sum(_transit_s(model, v) for v in path), sum(model.data.vessel(v).properties.length_m for v in path)

    (ta, la), (tb, lb) = transit(PWV_SITES[0]), transit(PWV_SITES[1])
    return (lb - la) / (tb - ta)


def pwv_check(cohort: cohorts.Cohort, compartment_counts=(1, 4)) -> list[dict]:
    """The base model with only the age-trended stiffening of the cohort, at its first age, its
    reference age (the model as it is; one compartment count) and its last (the trend's median):
    simulated and element-implied PWV, for each compartment count, and the root pressures."""
    from generator.model.model import Model
    from generator.simulation.solution import simulate

    trend = [p for p in cohort.parameters if p.slope_per_year and p.path.startswith("stiffening_factor")]
    if not trend or cohort.age_years is None:
        return []
    p = trend[0]
    base = Model.named(cohort.model)
    out = []
    ages = (cohort.age_years[0], p.reference_years, cohort.age_years[1]) if \
        cohort.age_years[0] < p.reference_years < cohort.age_years[1] else cohort.age_years
    for age in ages:
        factor = p.a * math.exp(p.slope_per_year * (age - p.reference_years)) if p.distribution == "lognormal" \
            else p.a + p.slope_per_year * (age - p.reference_years)
        factor = min(max(factor, p.low), p.high)  # the truncation the subjects' draws have
        m = cohorts.apply(base, p.path, factor)
        row = {"age_years": age, "factor": factor, "element_pwv_m_s": element_pwv_m_s(m)}
        for n in (compartment_counts if age != p.reference_years or age in cohort.age_years else compartment_counts[:1]):
            sol = simulate(m.with_options(compartments=n))
            row[n] = sol.summary["pwv_cf_m_s"]
            if n == compartment_counts[0]:
                row["segments"] = segment_delays(m, sol)
                row["root"] = {k: sol.summary[f"aortic_root_{k}_mmhg"] for k in ("systolic", "diastolic", "mean", "pulse")}
        out.append(row)
    return out


def segment_delays(model, sol) -> dict[str, tuple[float, float]]:
    """Along the femoral side of the PWV path, each vessel after the root: (foot-to-foot delay from
    its parent's outlet to its own, s; its sqrt(L C), s)."""
    from generator.results.metrics import PWV_SITES, foot_time_s

    path = _from_root(model, PWV_SITES[1])
    w = sol.beat
    t0 = w.time_s - w.time_s[0]
    feet = [foot_time_s(t0, w.pressure(sol.layout.vessel_node[v]), sol.layout.period_s) for v in path]
    return {v: (feet[i] - feet[i - 1], _transit_s(model, v)) for i, v in enumerate(path) if i > 0}


def compared_rows(rows: list[dict]) -> list[dict]:
    """The rows the bands are compared with: every subject that ran, the unsteady ones too (their
    last beat, as the table holds it); failed subjects have no numbers."""
    return [dict(r, error="") if r["error"] == cohorts.UNSTEADY else r for r in rows]


def healthy_comparisons(r, bands) -> dict:
    from generator.studies import reference_bands as rb

    rows = compared_rows(r.rows)
    out = {("cf_pwv", pop): rb.compare(rows, bands, "cf_pwv", population=pop) for pop in PWV_POPULATIONS}
    out.update({("central_pp", sex): rb.compare(rows, bands, "central_pp", sex=sex) for sex in ("male", "female")})
    return out


def _band_cells(c) -> str:
    b = c.band
    return f"{b.centre:g} ({b.low:g}-{b.high:g})" + (" (suspect)" if b.suspect else "")


def _sim_cells(c) -> str:
    return "none" if not c.subjects else f"{c.median:.1f} ({c.p10:.1f}-{c.p90:.1f})"


def _inside(c) -> str:
    return "-" if not c.subjects else f"{c.inside:.0%}"


def _spread(p) -> str:
    spread = {"normal": f"normal, mean {p.a:g}, SD {p.b:g}", "lognormal": f"lognormal, median {p.a:g}, "
              f"SD of ln {p.b:g}", "uniform": f"uniform {p.a:g} to {p.b:g}"}[p.distribution]
    if p.slope_per_year:
        spread += f"; centre {'ln ' if p.distribution == 'lognormal' else ''}{p.slope_per_year:+g} a year " \
                  f"from {p.reference_years:g} y"
    if math.isfinite(p.low) or math.isfinite(p.high):
        spread += f"; within {p.low:g} to {p.high:g}"
    return spread


def _pwv_lines(pwv: list, check: list[dict]) -> list[str]:
    """What the PWV table shows, each sentence only where the numbers carry it."""
    bands = [x for x in pwv if x.subjects]
    if len(bands) < 2:
        return []
    young, old = bands[0], bands[-1]
    sim, ref = old.median / young.median, old.band.centre / young.band.centre
    def move(ratio: float) -> str:
        return f"rises {ratio:.2f}-fold" if ratio >= 1 else f"falls to {ratio:.2f} of it"

    lines = [f"- PWV: {young.median:.1f} m/s at {young.band.label} y against {young.band.centre:g} measured, "
             f"{old.median:.1f} m/s at {old.band.label} y against {old.band.centre:g}: the model's PWV {move(sim)} "
             f"where the measured one {move(ref)}."]
    lo, hi = (check[0], check[-1]) if len(check) >= 2 else ({}, {})
    counts = sorted(k for k in set(lo) & set(hi) if isinstance(k, int))
    if counts:
        line = (f"  The base model with the age-trended stiffening alone, x {lo['factor']:.3g} ({lo['age_years']:g} y) and "
                f"x {hi['factor']:.3g} ({hi['age_years']:g} y, the trend's median): simulated "
                + "; ".join(f"{lo[n]:.2f} and {hi[n]:.2f} m/s with {n} compartment{'s' if n > 1 else ''} a vessel"
                            for n in counts)
                + f"; the transit times of the elements (sqrt(L C) a vessel) imply {lo['element_pwv_m_s']:.1f} and "
                  f"{hi['element_pwv_m_s']:.1f} m/s.")
        if len(counts) > 1:
            moved = max(abs(x[n] - x[counts[0]]) for x in (lo, hi) for n in counts)
            line += (f" The finer chain moves the simulated PWV by at most {moved:.2f} m/s" +
                     (": the difference is not the lumping." if moved < 0.1 * abs(hi[counts[0]] - lo[counts[0]]) + 0.05
                      else "."))
        lines.append(line)
        both = [v for v in lo.get("segments", {}) if v in hi.get("segments", {})]
        if both:
            cells = [f"{v} {lo['segments'][v][0] * units.MS_PER_S:.1f} -> {hi['segments'][v][0] * units.MS_PER_S:.1f} "
                     f"({lo['segments'][v][1] * units.MS_PER_S:.1f} -> {hi['segments'][v][1] * units.MS_PER_S:.1f})" for v in both]
            lines.append("  Segment by segment toward the femoral site, the foot's delay over each vessel at the two "
                         "ages in ms (its sqrt(L C) in brackets): " + "; ".join(cells) + ". Where the delay does not "
                         "follow sqrt(L C) the wave's foot is not travelling at the elements' speed there; why is not "
                         "established here (branches, beds and reflections are candidates).")
    return lines


def _pp_lines(pp: list, check: list[dict] = (), model: str = variants.DEFAULT.name) -> list[str]:
    bands = [x for x in pp if x.subjects]
    if not bands:
        return []
    inside = max(x.inside for x in bands)
    lines = [f"- Central pulse pressure: {min(x.median for x in bands):.0f}-{max(x.median for x in bands):.0f} mmHg "
             f"(medians by band) against {min(x.band.centre for x in bands):g}-{max(x.band.centre for x in bands):g} "
             f"measured; at most {inside:.0%} of a band's subjects inside its mean +- SD."]
    above = [x for x in bands if x.median > x.band.high]
    ref = next((r for r in check if r.get("factor") == 1.0 and "root" in r), None)
    variant = variants.VARIANTS.get(model)
    if variant is not None and variant.targets and ref and len(above) >= len(bands) / 2:
        from generator.studies import physiological_targets

        path = variant.overlay_dir(resources.DATA_DIR) / variant.targets
        t = {b.name: b for b in physiological_targets.load_targets(path)}
        r = ref["root"]
        form = (r["mean"] - r["diastolic"]) / r["pulse"]
        need = (t["aortic_root_systolic_mmhg"].low - t["aortic_root_mean_mmhg"].high) / (1 - form)
        young = next((c for c in check if c is not ref and "root" in c), None)
        lines.append(
            f"  Above {len(above)} of the {len(bands)} bands. At its reference age ({ref['age_years']:g} y) the base model's "
            f"root is {r['systolic']:.1f} / {r['diastolic']:.1f} mmHg, mean {r['mean']:.1f}: a pulse of {r['pulse']:.1f}. "
            f"Its targets (root systolic at least {t['aortic_root_systolic_mmhg'].low:g}, mean at most "
            f"{t['aortic_root_mean_mmhg'].high:g} mmHg) with its form factor (mean - diastolic) / pulse of {form:.2f} "
            f"need a pulse of at least {need:.0f} mmHg, where ACCT's means are {min(x.band.centre for x in bands):g}-"
            f"{max(x.band.centre for x in bands if not x.band.suspect):g} (central pressure from radial tonometry and a "
            "transfer function)" + (f"; the stiffening alone lowers it to {young['root']['pulse']:.1f} mmHg at "
                                     f"{young['age_years']:g} y" if young else "") + ". The model's central pulse is "
            "not yet a population's.")
    return lines


def healthy_section(r, comparisons: dict, check: list[dict] = (), workers: int = 2) -> list[str]:
    c = r.cohort
    unsteady = [row for row in r.rows if row["error"] == cohorts.UNSTEADY]
    changes = [u["max_beat_change_mmhg"] for u in unsteady if isinstance(u.get("max_beat_change_mmhg"), (int, float))
               and math.isfinite(u["max_beat_change_mmhg"])]
    failed = [row for row in r.rows if row["error"] and row["error"] != cohorts.UNSTEADY]
    ages = f"{c.age_years[0]:g}-{c.age_years[1]:g}" if c.age_years else "no ages"
    lines = ["", f"## {c.name}: against reference bands", "",
             f"`cohorts/{Path(c.path).name}`: {c.subjects} subjects, ages uniform {ages} y, seed {c.seed}; "
             f"{len(r.rows)} run{'s' if len(r.rows) != 1 else ''} in {r.elapsed_s:.0f} s on {workers} local "
             f"worker{'s' if workers > 1 else ''}; `hemospice cohort cohorts/{Path(c.path).name}`. {len(failed)} failed; "
             f"{len(unsteady)} did not meet the steady criterion" + (
                 " (their last beat is compared" + (f", largest beat-to-beat change {max(changes):.2f} mmHg" if changes
                                                    else "") + ")." if unsteady else "."),
             "", "| parameter | distribution | source |", "|---|---|---|"]
    lines += [f"| `{p.path}` | {_spread(p)} | {p.source} |" for p in c.parameters]
    if not c.age_years:
        return lines + ["", "The cohort has no ages: nothing to compare with bands by age."]
    lines += ["", "Simulated: median (10th-90th percentile) of the subjects in the band; reference: the published "
              "centre (low-high). Inside: the share of subjects within the reference's low-high (about 80 % for "
              "percentiles, 68 % for mean +- SD if the model's population were the measured one).", "",
              "**Carotid-femoral PWV (m/s)** against the Reference Values for Arterial Stiffness' Collaboration "
              "2010 (reference-value population, median (10th-90th percentile)); the model's PWV is the foot-to-foot "
              "delay between the outlets of the right common carotid and common iliac over the difference of their "
              "path lengths from the heart:", "",
              "| age (y) | subjects | simulated | " + " | ".join(f"RVASC, {p} | inside" for p in PWV_POPULATIONS) + " |",
              "|---|---|---|" + "---|---|" * len(PWV_POPULATIONS)]
    pwv = [comparisons[("cf_pwv", p)] for p in PWV_POPULATIONS]
    for row in zip(*pwv):
        lines.append(f"| {row[0].band.label} | {row[0].subjects} | {_sim_cells(row[0])} | " +
                     " | ".join(f"{_band_cells(x)} | {_inside(x)}" for x in row) + " |")
    lines += ["", "**Central (ascending-aortic) pulse pressure (mmHg)** against the Anglo-Cardiff Collaborative "
              "Trial (McEniery et al. 2005, healthy normotensive adults, mean (mean - SD to mean + SD); central "
              "pressure there from radial tonometry and a transfer function):", "",
              "| age (y) | subjects | simulated | ACCT men | inside | ACCT women | inside |",
              "|---|---|---|---|---|---|---|"]
    for m, f in zip(comparisons[("central_pp", "male")], comparisons[("central_pp", "female")]):
        lines.append(f"| {m.band.label} | {m.subjects} | {_sim_cells(m)} | {_band_cells(m)} | {_inside(m)} | "
                     f"{_band_cells(f)} | {_inside(f)} |")
    shown = pwv[0] + comparisons[("central_pp", "male")] + comparisons[("central_pp", "female")]
    suspect = [x.band for x in shown if x.band.suspect]
    said = _pwv_lines(pwv[0], list(check)) + _pp_lines(comparisons[("central_pp", "male")] +
                                                      comparisons[("central_pp", "female")], list(check), c.model)
    lines += (["", "What this run shows:"] + said if said else [])
    lines += [""] + ([f"(suspect): the bands file marks the value doubtful ("
                      + ", ".join(f"{b.sex} {b.label} y, {b.centre:g} {b.unit}" for b in suspect)
                      + "); data/cohorts/notes.md says why.", ""] if suspect else [])
    lines += ["The reference numbers are second-hand (transcribed in the pwdb code of Charlton et al. 2019; "
              "`data/cohorts/notes.md` says what was and was not checked). Figure: `docs/cohorts/healthy_adults.png`."]
    return lines


def sensitivity_section(r) -> list[str]:
    from generator.studies import sensitivity

    s = r.study
    lines = ["", "## Shipped sensitivity study", "",
             f"`cohorts/{Path(s.path).name}` ({s.name}): {s.method}, {s.samples} base samples, {len(r.rows)} runs in "
             f"{r.elapsed_s:.0f} s on 2 local workers; `hemospice sensitivity cohorts/{Path(s.path).name}`. Sampling "
             f"and analysis are SALib's; confidence intervals {sensitivity.CONFIDENCE:.0%} from "
             f"{sensitivity.RESAMPLES} bootstrap resamples. Figure: `docs/cohorts/sensitivity.png`.", "",
             (f"{len(r.unsteady)} of {len(r.rows)} runs did not meet the steady criterion within its 8 runs; their "
              "last beat is used (largest beat-to-beat change among them "
              f"{max(u['max_beat_change_mmhg'] for u in r.unsteady):.2f} mmHg)." if r.unsteady else
              "Every run met the steady criterion."), "",
             "Total-order indices (first-order in brackets), each with its interval:", "",
             "| parameter | " + " | ".join(f"`{o}`" for o in s.outputs) + " |",
             "|---|" + "---|" * len(s.outputs)]
    for j, (p, lo, hi, _) in enumerate(s.parameters):
        cells = [f"{r.indices[o]['ST'][j]:.2f} ± {r.indices[o]['ST_conf'][j]:.2f} ({r.indices[o]['S1'][j]:.2f})"
                 for o in s.outputs]
        lines.append(f"| `{p}` {lo:g} to {hi:g} | " + " | ".join(cells) + " |")
    lines += ["", "Convergence: the indices computed again from the first half of the base samples; converged when no "
              "total-order index moves by more than its interval.", "",
              "| output | largest change of a total-order index | at | its interval | converged |", "|---|---|---|---|---|"]
    for o, c in r.convergence.items():
        lines.append(f"| `{o}` | {c['max_change']:.3f} | `{c['parameter']}` | {c['conf']:.3f} | "
                     f"{'yes' if c['converged'] else 'NO'} |")
    return lines


def report(m: dict) -> str:
    per, over = m["per_subject_s"], m["overhead_s"]
    tasks_100k = 100_000 / m["chunk"]
    lines = ["# Cohorts and the engines that run them", "",
             "Generated by `make cohorts` (`python scripts/cohorts_report.py`, library "
             "`generator/reports/cohort_report.py`); every number below comes from the run that wrote this file.",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}.", "",
             "## Commands", "",
             "```",
             "hemospice cohort cohorts/paper_spread.toml                    # local process pool (the cores)",
             "hemospice cohort cohorts/paper_spread.toml --engine dask      # a local Dask cluster for the run",
             "dask scheduler &  dask worker tcp://HOST:8786 &               # or an existing cluster:",
             "hemospice cohort cohorts/paper_spread.toml --scheduler tcp://HOST:8786",
             "hemospice cohort cohorts/healthy_adults.toml                  # the shipped healthy-adults cohort",
             "hemospice sensitivity cohorts/sensitivity_physiological.toml  # [--engine ... | --scheduler ...]",
             "```", "",
             "A cohort file names the base model, the number of subjects, a seed, and each varied parameter with its "
             "distribution (normal, lognormal, uniform; truncated to the parameter's physical range) and an optional "
             "linear trend with age (`generator/studies/cohort.py`); a factor may act on named vessels only, one draw for "
             "all of them (`stiffening_factor[asc_aorta,thoracic_aorta]`). The table (`cohort.parquet`, or `--format csv`) "
             "holds every subject's inputs, its metrics, `steady_state`, `error` and `wall_s`; chunks of "
             "`chunk_subjects` subjects are written to `parts/` as they finish, and a rerun skips them. Same seed, same "
             "table (apart from `wall_s`). A chunk whose worker is lost is run again (Dask reschedules it; "
             "`tests/studies/test_cohort.py` kills a worker of a real two-worker cluster in the middle of a study and finds every "
             "subject once, and the table equal to the local engine's).", "",
             f"## Measured: {m['subjects']} subjects of the paper model, chunks of {m['chunk']}", "",
             f"Workload: `{Path(m['file']).name}` ({m['failed']} failed); the three tables equal apart from `wall_s`: "
             f"{'yes' if m['same_table'] else 'NO'}. Its distributions: `docs/cohorts/paper_spread.png`.", "",
             "| engine | wall (s) | subjects per second |", "|---|---|---|"]
    for k in ("local, 1 worker", "local, 2 workers", "Dask, 2 workers over TCP"):
        lines.append(f"| {k} | {m[k]:.1f} | {m['subjects'] / m[k]:.1f} |")
    lines += ["", f"Cost per subject (median of `wall_s`, one worker): {per * units.MS_PER_S:.0f} ms. Scheduler overhead per task "
              f"({EMPTY_TASKS} empty tasks on the same cluster): {over * units.MS_PER_S:.2f} ms, "
              f"{over / (per * m['chunk']) * 100:.2f} % of a {m['chunk']}-subject chunk.", "",
              "## On paper: 100 000 subjects", "",
              f"Time = subjects x {per * units.MS_PER_S:.0f} ms / (machines x cores) + tasks x {over * units.MS_PER_S:.2f} ms of scheduler "
              f"time ({tasks_100k:.0f} tasks of {m['chunk']}), the scheduler's share serial, assuming this machine's "
              "per-subject cost and 2 cores per machine:", "",
              "| machines | cores | compute (min) | scheduler (min) | total (min) |", "|---|---|---|---|---|"]
    for machines in (10, 100):
        cores = 2 * machines
        compute = 100_000 * per / cores / 60
        sched = tasks_100k * over / 60
        lines.append(f"| {machines} | {cores} | {compute:.1f} | {sched:.2f} | {compute + sched:.1f} |")
    lines += ["", "The shared file system is not needed: the parts are written by the process that runs the study; "
              "workers return rows. With 100 machines the scheduler still spends under a minute, so chunks of "
              f"{m['chunk']} subjects are large enough; smaller chunks lose less to a lost worker.", ""]
    return "\n".join(lines)


def main(output: Path) -> str:
    from generator.io.files import atomic_write_text

    from generator.studies import reference_bands, sensitivity

    from generator.errors import HemospiceError
    from generator.io.files import atomic_write_bytes

    m = measure()
    figures = Path(output).parent / "cohorts"
    figures.mkdir(exist_ok=True)
    atomic_write_bytes(figures / "paper_spread.png", m["cohort_figure"])
    text = report(m)
    try:  # the engine numbers stand whatever happens here; the cohort's failure is reported
        h = measure_healthy()
        comparisons = healthy_comparisons(h, reference_bands.load())
        section = "\n".join(healthy_section(h, comparisons, pwv_check(h.cohort))) + "\n"
        png = reference_bands.figure(
            compared_rows(h.rows), [("cf_pwv", comparisons[("cf_pwv", PWV_POPULATIONS[0])], "carotid-femoral PWV (m/s)"),
                                    ("central_pp", comparisons[("central_pp", "male")] +
                                     comparisons[("central_pp", "female")], "central pulse pressure (mmHg)")],
            f"{h.cohort.name}: simulated (dots) and measured bands (RVASC 2010 {PWV_POPULATIONS[0]}; ACCT 2005)")
    except Exception as exc:  # noqa: BLE001 - a report section, not the run: said in the document
        text += f"\n## {HEALTHY_FILE.name}\n\nFailed in this run: {type(exc).__name__}: {exc}\n"
    else:
        text += section
        atomic_write_bytes(figures / "healthy_adults.png", png)
    try:
        r = measure_sensitivity()
    except HemospiceError as exc:  # the cohort's numbers stand; the study's failure is reported
        text += f"\n## Shipped sensitivity study\n\nFailed in this run: {exc}\n"
    else:
        text += "\n".join(sensitivity_section(r)) + "\n"
        atomic_write_bytes(figures / "sensitivity.png", sensitivity.figure(r))
    atomic_write_text(output, text)
    return text
