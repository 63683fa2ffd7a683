"""Global sensitivity analysis: which parameters drive which outputs. Sampling and analysis are
SALib's (Morris screening; Sobol first- and total-order indices with bootstrap confidence
intervals); the runs go through the cohort machinery (chunks on an executor, resumable parts).

    hemospice sensitivity SA.toml [--engine local|dask] [--scheduler ADDRESS] [--jobs N]

A study file (TOML):

    name = "..."
    model = "physiological"
    method = "sobol"               # or "morris"
    samples = 64                   # Sobol: N base samples, N (D + 2) runs (a power of 2);
                                   # Morris: N trajectories, N (D + 1) runs; at most
                                   # MAX_RUNS runs and MAX_PARAMETERS parameters
    seed = 1
    chunk_subjects = 8
    outputs = ["vessels.asc_aorta.pulse_mmhg", "aorta_mean_mmhg", "cardiac_output_ml_s"]
    [[parameter]]
    path = "stiffening_factor"     # the paths of a cohort file (generator.studies.cohort)
    low = 0.5
    high = 2.0
    source = "..."

Convergence (Sobol): the indices are computed again from the first half of the base samples;
the study has converged when no total-order index moves by more than its confidence interval.
Output (``--results``, default ``results/sensitivity/<file stem>/``): ``indices.csv``,
``sensitivity.png`` (bars with their intervals), ``runs.parquet`` (every run's inputs and outputs).
"""

from __future__ import annotations

import csv
import io
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from generator.io import shipped, tomlfile
from generator.io.ranges import count_range
from generator.errors import HemospiceError, suggest
from generator.io.files import publish
from generator.model import provenance
from generator.model.model import Model
from generator.simulation.solution import metric_paths, null_or_yes_no_paths
from generator.studies import cohort as cohorts
from generator.studies import cohort_file, cohort_parts
from generator.run import executor as executors

TOP_KEYS = {"name", "note", "model", "method", "samples", "seed", "chunk_subjects", "outputs", "parameter"}
PARAMETER_KEYS = {"path", "low", "high", "source"}
METHODS = ("sobol", "morris")
RESAMPLES = 1000  # bootstrap resamples of the confidence intervals
MIN_SOBOL_SAMPLES = 16  # below, the intervals are so wide that any index "converges" (S1 = 1.25 seen at N = 4)
CONFIDENCE = 0.95
# bounded work (issue 21): the samples and every run's inputs are made in memory before the first run
# (about 4 kB a run at 72 parameters: 303 104 runs were 1.5 GB); both are checked when the file is read
MAX_PARAMETERS = 50
MAX_RUNS = 100_000
LIMITS_FILE = "generator/studies/sensitivity.py"


def run_count(method: str, samples: int, parameters: int) -> int:
    """The runs a study makes: Sobol N (D + 2) (first and total order), Morris N (D + 1)."""
    return samples * (parameters + (2 if method == "sobol" else 1))


@dataclass(frozen=True)
class Study:
    name: str
    path: str
    model: str
    method: str
    samples: int
    seed: int
    chunk_subjects: int
    outputs: tuple[str, ...]
    parameters: tuple[tuple[str, float, float, str], ...]  # (path, low, high, source)
    text: str = field(repr=False, default="")

    @property
    def problem(self) -> dict:
        return {"num_vars": len(self.parameters), "names": [p[0] for p in self.parameters],
                "bounds": [[p[1], p[2]] for p in self.parameters]}


def load(path: Path | str) -> Study:
    path = shipped.find(path, "sensitivity study")  # a file, or a shipped one by name (io/shipped.py)
    file = str(path)
    text, raw = tomlfile.read(path, "study")
    checks = cohort_file.FileChecks(file)
    problem = checks.problem
    checks.known_keys(raw, TOP_KEYS)
    model_name = checks.model_name(raw)
    method = raw.get("method", "sobol")
    if method not in METHODS:
        problem(f"unknown method{suggest(str(method), METHODS)}", "method", method, ", ".join(METHODS))
        method = "sobol"
    n = raw.get("samples")
    least = MIN_SOBOL_SAMPLES if method == "sobol" else 4
    if isinstance(n, bool) or not isinstance(n, int) or not least <= n <= 65536 or (method == "sobol" and n & (n - 1)):
        problem(f"'samples' must be a whole number from {least} to 65536 (a power of 2 for Sobol)", "samples", n)
        n = least
    seed = checks.whole(raw, "seed", 0, 2 ** 63 - 1, 0)
    checks.text(raw, ("name", "note"))
    chunk = checks.whole(raw, "chunk_subjects", 1, 10_000, 8)
    model = Model.named(model_name)
    known = sorted(metric_paths(model))
    outputs = raw.get("outputs", [])
    if not isinstance(outputs, list) or not outputs or not all(isinstance(o, str) for o in outputs):
        problem("'outputs' must be a list of summary.json key paths", "outputs", outputs)
        outputs = []
    unusable = null_or_yes_no_paths(model)
    for o in outputs:
        if o not in known:
            problem(f"no number of summary.json for the {model_name} model{suggest(o, known)}", "outputs", o)
        elif o in unusable:
            problem(f"null or a yes/no for the {model_name} model: no output to analyse", "outputs", o)
    if len(set(outputs)) != len(outputs):
        problem("an output given twice", "outputs")
    params = []
    entries = raw.get("parameter", [])
    if not isinstance(entries, list) or len(entries) < 2 or not all(isinstance(e, dict) for e in entries):
        problem("a study needs at least two [[parameter]] tables", "parameter")
        entries = []
    entries = _bounded(checks, method, n, entries)
    for i, e in enumerate(entries):
        where = f"parameter {i + 1}"
        checks.known_keys(e, PARAMETER_KEYS, f"{where}: ")
        p = str(e.get("path"))
        if not checks.parameter_path(model, p, where):
            continue
        p = cohort_file.canonical_path(p)
        checks.text(e, ("source",), f"{where}: ")
        lo, hi = (checks.number(e, k, None, where) for k in ("low", "high"))
        if lo is None or hi is None:
            continue
        if not lo < hi:
            problem(f"{where}: needs numbers low < high", "low", f"{lo:g}, {hi:g}")
            continue
        plo, phi = cohort_file.physical_range(model, p)
        if lo < plo or hi > phi:
            problem(f"{where}: [low, high] leaves the physical range", "low", f"{lo}, {hi}", f"{plo:g} to {phi:g}")
        params.append((p, float(lo), float(hi), str(e.get("source", ""))))
    for i, a in enumerate(params):
        first = next((k for k, b in enumerate(params[:i]) if cohort_file.same_parameter(a[0], b[0])), None)
        if first is not None:
            problem(f"parameter {i + 1}: '{a[0]}' given twice (as parameter {first + 1} already)", "path", a[0])
    checks.overridden(model, [p[0] for p in params])
    checks.raise_any()
    return Study(str(raw.get("name", Path(path).stem)), file, str(model_name), str(method), n, seed, chunk,
                 tuple(outputs), tuple(params), text)


def _bounded(checks: cohort_file.FileChecks, method: str, n: int, entries: list) -> list:
    """The parameter count and the run count within their limits, checked before any parameter is
    read (the entries to read: none where a limit is passed)."""
    d = count_range(2, MAX_PARAMETERS, "parameters")
    if len(entries) > MAX_PARAMETERS:
        checks.problem("too many [[parameter]] tables", "parameter", len(entries),
                       f"{d.text()} (MAX_PARAMETERS in {LIMITS_FILE})")
        return []
    runs = run_count(method, n, len(entries))
    size = count_range(1, MAX_RUNS, "runs")
    if not size.contains(runs):
        per = "(D + 2)" if method == "sobol" else "(D + 1)"
        checks.problem(f"too many runs: samples x {per} = {n} x {len(entries) + (2 if method == 'sobol' else 1)}",
                       "samples", runs, f"{size.text()} (MAX_RUNS in {LIMITS_FILE})")
    return entries


def sample(study: Study) -> np.ndarray:
    if study.method == "sobol":
        from SALib.sample import sobol

        return sobol.sample(study.problem, study.samples, calc_second_order=False, seed=study.seed)
    from SALib.sample import morris

    return morris.sample(study.problem, study.samples, seed=study.seed)


def analyse(study: Study, x: np.ndarray, y: np.ndarray) -> dict:
    """Indices of one output (a NaN run makes its output unanalysable: reported, not hidden)."""
    if study.method == "sobol":
        from SALib.analyze import sobol

        r = sobol.analyze(study.problem, y, calc_second_order=False, num_resamples=RESAMPLES,
                          conf_level=CONFIDENCE, seed=study.seed)
        return {"S1": r["S1"], "S1_conf": r["S1_conf"], "ST": r["ST"], "ST_conf": r["ST_conf"]}
    from SALib.analyze import morris

    r = morris.analyze(study.problem, x, y, num_resamples=RESAMPLES, conf_level=CONFIDENCE, seed=study.seed)
    return {"mu_star": np.asarray(r["mu_star"]), "mu_star_conf": np.asarray(r["mu_star_conf"]),
            "sigma": np.asarray(r["sigma"])}


@dataclass
class SensitivityResult:
    study: Study
    x: np.ndarray
    outputs: dict[str, np.ndarray]
    indices: dict[str, dict]
    convergence: dict[str, dict]  # Sobol: per output, the largest |ST(N) - ST(N/2)| and its interval
    rows: list[dict]
    elapsed_s: float

    @property
    def unsteady(self) -> list[dict]:
        """Runs that did not meet the steady criterion (their last beat is used)."""
        return [r for r in self.rows if r["error"] == cohorts.UNSTEADY]

    @property
    def converged(self) -> bool:
        return all(c["converged"] for c in self.convergence.values())

    def table(self) -> str:
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        keys = ["S1", "S1_conf", "ST", "ST_conf"] if self.study.method == "sobol" else ["mu_star", "mu_star_conf", "sigma"]
        w.writerow(["output", "parameter"] + keys)
        for o, ind in self.indices.items():
            for j, (p, *_rest) in enumerate(self.study.parameters):
                w.writerow([o, p] + [f"{float(ind[k][j]):.6g}" for k in keys])
        return out.getvalue()


def run(study: Study | Path | str, folder: Path | str | None = None, ex: executors.Executor | None = None,
        figures: bool = True, progress: bool = False) -> SensitivityResult:
    s = study if isinstance(study, Study) else load(study)
    folder = Path(os.path.abspath(folder)) if folder is not None else None  # as cohort.run
    x = sample(s)
    subjects = [{"subject": i, **{p[0]: float(v) for p, v in zip(s.parameters, row)}} for i, row in enumerate(x)]
    start = time.perf_counter()
    base = Model.named(s.model)  # loaded once: every run of the one model the fingerprint is of
    rows = cohorts.run_subjects(base, subjects, s.chunk_subjects, s.text, folder, ex, progress, s.outputs, seed=s.seed)
    # a run that did not meet the steady criterion keeps the metrics of its last beat (counted and
    # reported with its largest beat-to-beat change); a run without metrics stops the analysis
    failed = [r for r in rows if r["error"] and r["error"] != cohorts.UNSTEADY]
    if failed:
        raise HemospiceError(f"{len(failed)} of {len(rows)} runs failed (first: subject {failed[0]['subject']}: "
                             f"{failed[0]['error']}); the indices need every run: narrow the ranges")
    outputs = {o: np.array([r[o] for r in rows], dtype=float) for o in s.outputs}
    indices = {o: analyse(s, x, y) for o, y in outputs.items()}
    convergence = {}
    if s.method == "sobol":
        d = len(s.parameters)
        half = (s.samples // 2) * (d + 2)
        for o, y in outputs.items():
            small = analyse(Study(**{**s.__dict__, "samples": s.samples // 2}), x[:half], y[:half])
            moved = np.abs(indices[o]["ST"] - small["ST"])
            ind = indices[o]
            # an index outside [0, 1] by more than its interval is no estimate yet
            inside = bool(np.all((ind["ST"] >= -ind["ST_conf"]) & (ind["ST"] <= 1 + ind["ST_conf"])
                                 & (ind["S1"] >= -ind["S1_conf"]) & (ind["S1"] <= 1 + ind["S1_conf"])))
            convergence[o] = {"max_change": float(moved.max()), "parameter": s.parameters[int(moved.argmax())][0],
                              "conf": float(ind["ST_conf"][int(moved.argmax())]),
                              "converged": bool(np.all(moved <= ind["ST_conf"])) and inside}
    result = SensitivityResult(s, x, outputs, indices, convergence, rows, time.perf_counter() - start)
    if any(not np.all(np.isfinite(y)) for y in outputs.values()):
        bad = [o for o, y in outputs.items() if not np.all(np.isfinite(y))]
        raise HemospiceError(f"{', '.join(bad)}: not a number in some run (null in summary.json): choose other outputs")
    if folder is not None:
        prov = cohort_parts.study_fingerprint(base, s.text, s.seed, s.chunk_subjects, tuple(s.outputs))
        files = {"indices.csv": result.table().encode(), "runs.parquet": cohorts._parquet_bytes(rows, prov),
                 "provenance.json": provenance.text(prov).encode()}
        if figures:
            files["sensitivity.png"] = figure(result)
        publish(Path(folder), files)
    return result


def figure(result: SensitivityResult) -> bytes:
    from generator.results.labels import label, unit_of
    from generator.results.plots import plt, png_bytes  # plots sets the Agg backend first

    s = result.study
    names = [p[0] for p in s.parameters]
    fig, axes = plt.subplots(1, len(s.outputs), figsize=(4 * len(s.outputs), 4), squeeze=False)
    for ax, o in zip(axes[0], s.outputs):
        ind = result.indices[o]
        pos = np.arange(len(names))
        if s.method == "sobol":
            ax.barh(pos - 0.2, ind["S1"], 0.4, xerr=ind["S1_conf"], label="first order")
            ax.barh(pos + 0.2, ind["ST"], 0.4, xerr=ind["ST_conf"], label="total order")
        else:
            ax.barh(pos, ind["mu_star"], 0.6, xerr=ind["mu_star_conf"], label="mu*")
        ax.set_yticks(pos, names, fontsize=7)
        ax.set_title(label(o), fontsize=8)
        unit = f" ({unit_of(o)})" if unit_of(o) else ""
        ax.set_xlabel("Sobol index" if s.method == "sobol" else f"Morris mu*{unit}", fontsize=8)
        ax.legend(fontsize=7)
    fig.suptitle(f"{s.name} ({s.method}, {len(result.rows)} runs)")
    fig.tight_layout()
    return png_bytes(fig, dpi=90)
