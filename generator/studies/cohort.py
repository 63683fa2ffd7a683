"""Virtual cohorts: many subjects, each the base model with its parameters drawn from stated
distributions (and trends with age), simulated on an executor (``generator.run.executor``).

    hemospice cohort COHORT.toml [--engine local|dask] [--scheduler tcp://HOST:8786] [--jobs N]
    hs.cohort("cohorts/x.toml")  ->  CohortResult (table, failures, the folder it wrote)

A cohort file (TOML):

    name = "..."
    model = "paper"                 # or "physiological"
    subjects = 200
    seed = 2026                     # same seed, same subjects, same table
    chunk_subjects = 10             # subjects per task: what a lost worker loses
    [age]                           # optional: ages uniform in [min, max]
    min_years = 25
    max_years = 75
    [[parameter]]                   # applied in file order: a later parameter that sets a quantity
                                    # outright (a vessel's modulus) overrides an earlier factor on it;
                                    # factors multiply (stiffening_factor, then stiffening_factor[a])
    path = "stiffening_factor"      # stiffening_factor, peripheral_resistance_factor,
                                    # contractility_factor (left Ees; physiological model), or a path of
                                    # Model.with_parameter (heart_rate_hz, stressed_volume_ml,
                                    # vessel.<v>.<property>, block.<b>.<property>); the first two
                                    # also on named vessels (beds) only, one value for all of them:
                                    # "stiffening_factor[asc_aorta,thoracic_aorta]"
    distribution = "lognormal"      # normal (mean, sd), lognormal (median, sigma of ln),
    median = 1.0                    # uniform (low, high)
    sigma = 0.15
    age_slope_per_year = 0.02       # optional: the centre moves with age (lognormal: its ln), from
    age_reference_years = 25        #   age_reference_years on
    min = 0.5                       # optional bounds; always also the model's physical range:
    max = 4.0                       #   samples are drawn from the distribution truncated to both
    source = "citation or 'assumed'"

Sampling: one ``numpy.random.Generator(seed)``; ages first, then each parameter in file order,
by the inverse distribution function of the truncated distribution (``scipy.stats``), so a
subject's values depend on the seed and the file alone. Output (``--results``, default
``results/cohort/<file stem>/``): ``cohort.parquet`` (or ``.csv``), one row per subject: its
inputs, its summary metrics (``COHORT_METRICS``), ``steady_state``, ``error`` (empty, or why it
failed) and ``wall_s`` (the only column that differs between runs); ``cohort.png``;
``provenance.json`` (the study's fingerprint: code, data files by content hash, options, cohort file,
seed, and each part's subjects and draws; ``generator.model.provenance``).
Chunks are written to ``parts/`` as they finish (Parquet, atomically, each with its fingerprint); a
rerun of the same study skips finished chunks, so an interrupted study resumes where it stopped. A
rerun whose fingerprint differs (a data file edited, another seed or hemospice) is refused and names
the difference; a part that is not this study's is run again (``generator.studies.cohort_parts``).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generator import extras
from generator.errors import HemospiceError, InputError, Problem
from generator.io.files import publish
from generator.model import provenance
from generator.model.model import Model
from generator.simulation import plausibility
from generator.simulation.solution import simulate
from generator.run import executor as executors
from generator.studies import cohort_parts
from generator.studies.compare import sweep_csv
from generator.studies.cohort_file import (  # noqa: F401 (the cohort file's reader and records, named here too)
    apply, canonical_path, Cohort, DISTRIBUTIONS, FACTOR_PATHS, FileChecks, load, MAX_SUBJECTS, MIN_MASS,
    NAMED_FACTORS, Parameter, PARAMETER_KEYS, physical_range, same_parameter, split_path, TOP_KEYS,
)


UNSTEADY = "no periodic steady state"  # the metrics are those of the last beat simulated
NO_CIRCULATION = "no circulation"  # the start of the error of a subject that fails a plausibility check
# what each subject's row reports (key paths of summary.json)
COHORT_METRICS = ("aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg", "vessels.asc_aorta.pulse_mmhg",
                  "aortic_root_systolic_mmhg", "aortic_root_pulse_mmhg",
                  "cardiac_output_ml_s", "stroke_volume_ml", "heart_rate_hz", "pwv_cf_m_s", "lv_ejection_fraction",
                  "flow_share_percent.brain", "beats_simulated")


def sample(c: Cohort) -> list[dict]:
    """Every subject's inputs: {"subject", "age_years" (or absent), <path>: value, ...}."""
    from scipy import stats

    rng = np.random.default_rng(c.seed)
    n = c.subjects
    ages = rng.uniform(c.age_years[0], c.age_years[1], n) if c.age_years else np.zeros(n)
    columns = {}
    for p in c.parameters:
        u = rng.random(n)
        shift = p.slope_per_year * (ages - p.reference_years) if c.age_years else np.zeros(n)
        if p.distribution == "uniform":
            columns[p.path] = (p.a + shift) + u * (p.b - p.a)  # within the range: checked at load
            continue
        if p.distribution == "normal":
            centre, scale, lo, hi = p.a + shift, p.b, p.low, p.high
        else:  # lognormal: a normal of ln(value)
            centre = math.log(p.a) + shift
            scale = p.b
            lo = math.log(p.low) if p.low > 0 else -math.inf
            hi = math.log(p.high) if p.high > 0 else -math.inf
        za, zb = (lo - centre) / scale, (hi - centre) / scale
        flat = (zb - za) < 1e-6  # a spread far wider than the range: uniform within it
        x = np.where(flat, lo + u * (hi - lo), stats.truncnorm.ppf(u, za, zb, loc=centre, scale=scale))
        columns[p.path] = np.exp(x) if p.distribution == "lognormal" else x
    out = []
    for i in range(n):
        row = {"subject": i}
        if c.age_years:
            row["age_years"] = float(ages[i])
        row.update({k: float(v[i]) for k, v in columns.items()})
        out.append(row)
    return out


def _metric(summary: dict, path: str):
    node = summary
    for part in path.split("."):
        node = node[part]
    return node


def run_chunk(task: tuple) -> list[dict]:
    """Simulate one chunk of subjects (in a worker): their rows, failures included. ``task`` is
    (model, subjects) or (model, subjects, metric key paths); the model is the study's base ``Model``
    (the one the study's fingerprint is of: a worker does not read the data files again) or a name."""
    model, subjects = task[0], task[1]
    metrics = tuple(task[2]) if len(task) > 2 else COHORT_METRICS
    base = Model.named(model) if isinstance(model, str) else model
    rows = []
    for s in subjects:
        row = dict(s)
        start = time.perf_counter()
        try:
            m = base
            for key, value in s.items():
                if key not in ("subject", "age_years"):
                    m = apply(m, key, value)
            summary = simulate(m).summary
            for k in metrics:
                if k not in s:  # an input of the same name (heart_rate_hz) stays the input
                    v = _metric(summary, k)
                    row[k] = float("nan") if v is None else float(v)
            row["steady_state"] = bool(summary["steady_state"])
            row["max_beat_change_mmhg"] = float(summary["max_beat_change_mmhg"])
            implausible = plausibility.failures(summary)  # as simulate judges it: no circulation before unsteady
            row["plausible"] = not implausible
            row["error"] = (f"{NO_CIRCULATION}: {'; '.join(implausible)}"[:300] if implausible else
                            "" if summary["steady_state"] else UNSTEADY)
        except HemospiceError as exc:
            row.update({k: float("nan") for k in metrics if k not in s})
            row["steady_state"] = False
            row["plausible"] = False
            row["max_beat_change_mmhg"] = float("nan")
            problems = getattr(exc, "problems", None)
            row["error"] = (str(problems[0]) if problems else str(exc).splitlines()[0])[:300]
        row["wall_s"] = time.perf_counter() - start
        rows.append(row)
    return rows


def run_subjects(model: Model | str, subjects: list[dict], chunk_subjects: int, source_text: str,
                 folder: Path | str | None, ex: executors.Executor | None, progress: bool = False,
                 metrics: tuple[str, ...] = COHORT_METRICS, seed: int | None = None,
                 recomputed: list[str] | None = None) -> list[dict]:
    """Every subject's row, sorted by subject: chunks on ``ex``, every chunk of the one base ``model``
    (a name: loaded once, here); each finished chunk written to ``folder/parts`` at once with its
    fingerprint, and chunks found there not run again where their fingerprint is this study's
    (``generator.studies.cohort_parts``: a changed study refused, a foreign part run again and the
    reason appended to ``recomputed``)."""
    ex = ex or executors.LocalExecutor(1)
    base = Model.named(model) if isinstance(model, str) else model
    chunks = [(base, subjects[i: i + chunk_subjects], tuple(metrics))
              for i in range(0, len(subjects), chunk_subjects)]
    done: dict[int, list[dict]] = {}
    # "x/../y" normalised: mkdir would make x on its way, and only the folders listed in made are removed
    folder = Path(os.path.abspath(folder)) if folder is not None else None
    parts = folder / "parts" if folder is not None else None
    made = []  # folders this call made: removed again if nothing was written into them
    store = None
    if parts is not None:
        made = [d for d in (*reversed(folder.parents), folder, parts) if not d.exists()]
        try:
            parts.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise HemospiceError(f"cannot make the parts folder {parts}: {exc.strerror or exc}") from None
        store = cohort_parts.Parts(parts, cohort_parts.study_fingerprint(base, source_text, seed, chunk_subjects,
                                                                          tuple(metrics)))
        for i, chunk in enumerate(chunks):
            rows = store.reuse(i, chunk[1])
            if rows is not None:
                done[i] = rows
        if recomputed is not None:
            recomputed.extend(store.recomputed)
    start = time.perf_counter()
    count = {"finished": sum(len(rows) for rows in done.values()), "failed": 0, "unsteady": 0, "implausible": 0}
    for rows in done.values():
        _count(count, rows)

    def on_done(i: int, rows: list[dict]) -> None:
        if i in done:  # a chunk run twice (a retried task): the first result stands
            return
        done[i] = rows
        if store is not None:
            store.write(i, chunks[i][1], rows)
        count["finished"] += len(rows)
        _count(count, rows)
        executors.show(executors.progress_line(count["finished"], count["failed"], len(subjects),
                                               time.perf_counter() - start, unsteady=count["unsteady"],
                                               implausible=count["implausible"]), progress)

    todo = [i for i in range(len(chunks)) if i not in done]
    try:
        ex.run(run_chunk, [chunks[i] for i in todo], lambda k, rows: on_done(todo[k], rows))
    except BaseException:  # no chunk finished (a scheduler that cannot be reached): leave nothing behind
        if made and not done:
            (parts / cohort_parts.STAMP).unlink(missing_ok=True)
            for d in reversed(made):
                try:
                    d.rmdir()
                except OSError:
                    break
        raise
    if progress:
        print(file=sys.stderr)
    return sorted((r for rs in done.values() for r in rs), key=lambda r: r["subject"])


def _count(count: dict, rows: list[dict]) -> None:
    """Failed, unsteady and implausible subjects counted apart, as the summary line counts them."""
    for key, n in tally(rows).items():
        count[key] += n


def tally(rows: list[dict]) -> dict[str, int]:
    """How many of ``rows`` failed, ran without a periodic steady state, or are no circulation (apart)."""
    out = {"failed": 0, "unsteady": 0, "implausible": 0}
    for r in rows:
        if r["error"] == UNSTEADY:
            out["unsteady"] += 1
        elif is_no_circulation(r):
            out["implausible"] += 1
        elif r["error"]:
            out["failed"] += 1
    return out


def is_no_circulation(row: dict) -> bool:
    """A subject that ran but is no circulation (``generator.simulation.plausibility``)."""
    return str(row.get("error", "")).startswith(NO_CIRCULATION + ":")


@dataclass
class CohortResult:
    cohort: Cohort
    rows: list[dict]
    folder: Path | None
    elapsed_s: float
    engine: str
    recomputed: tuple[str, ...] = ()  # parts found in the folder but run again, and why (cohort_parts)

    @property
    def failures(self) -> list[dict]:
        return [r for r in self.rows if r["error"]]

    def to_dataframe(self):
        """The rows as a pandas DataFrame (``pip install 'hemospice[pandas]'``: MissingExtra without it)."""
        extras.require(["pandas"], "CohortResult.to_dataframe")
        import pandas as pd

        return pd.DataFrame(self.rows)


def _parquet_bytes(rows: list[dict], fingerprint: dict | None = None) -> bytes:
    return cohort_parts.parquet_bytes(rows, fingerprint)


def _read_parquet(path: Path) -> list[dict]:
    return cohort_parts.read_part(path)[0]


def run(cohort: Cohort | Path | str, folder: Path | str | None = None, ex: executors.Executor | None = None,
        fmt: str = "parquet", figures: bool = True, progress: bool = False, model: Model | None = None) -> CohortResult:
    """Simulate every subject (resuming from ``folder/parts`` what matches this study's fingerprint)
    and write the table and ``provenance.json`` (what made it). ``model``: the base model (default:
    the cohort file's named model, loaded once here); it must be of the file's model."""
    c = cohort if isinstance(cohort, Cohort) else load(cohort)
    folder = Path(os.path.abspath(folder)) if folder is not None else None  # as run_subjects: no stray "x" of x/..
    if fmt not in ("parquet", "csv"):
        raise InputError([Problem("option --format", "unknown table format", value=str(fmt), allowed="parquet, csv")])
    base = model if model is not None else Model.named(c.model)
    if base.variant.name != c.model:
        raise InputError([Problem(c.file, "the base model is not the cohort file's model", column="model",
                                  value=base.variant.name, allowed=c.model)])
    ex = ex or executors.LocalExecutor(1)
    start = time.perf_counter()
    again: list[str] = []
    subjects = sample(c)
    rows = run_subjects(base, subjects, c.chunk_subjects, c.text, folder, ex, progress, seed=c.seed, recomputed=again)
    result = CohortResult(c, rows, Path(folder) if folder is not None else None, time.perf_counter() - start, ex.name,
                          tuple(again))
    if folder is not None:
        prov = provenance_json(base, c, subjects)
        files = {f"cohort.{fmt}": _parquet_bytes(rows, json.loads(prov)) if fmt == "parquet"
                 else sweep_csv(rows, digits=9).encode(), "provenance.json": prov.encode()}
        if figures:
            files["cohort.png"] = figure(result)
        publish(Path(folder), files,
                stale=frozenset({"cohort.parquet", "cohort.csv", "cohort.png", "provenance.json"}))
    return result


def provenance_json(base: Model, c: Cohort, subjects: list[dict]) -> str:
    """What made a cohort's table: the study's fingerprint and each part's (its subjects and draws)."""
    study = cohort_parts.study_fingerprint(base, c.text, c.seed, c.chunk_subjects, COHORT_METRICS)
    parts = [cohort_parts.part_fingerprint(study, subjects[i: i + c.chunk_subjects])
             for i in range(0, len(subjects), c.chunk_subjects)]
    return provenance.text({"study": study, "parts": parts})


COHORT_HISTOGRAMS = ("aortic_root_pulse_mmhg", "aorta_mean_mmhg", "cardiac_output_ml_s")
COHORT_BY_AGE = ("pwv_cf_m_s", "aortic_root_pulse_mmhg", "flow_share_percent.brain")


def draw(result: CohortResult):
    """The cohort's Figure: distributions of three outputs, and (a cohort with ages) three against
    age; each axis labelled in words with its unit, no offset on its ticks."""
    from generator.results.labels import label, plain_axis
    from generator.results.plots import plt  # plots sets the Agg backend first

    ok = [r for r in result.rows if not r["error"]]
    aged = [r for r in ok if "age_years" in r]
    fig, axes = plt.subplots(2 if aged else 1, 3, figsize=(12, 7 if aged else 3.8), squeeze=False)
    for ax, key in zip(axes[0], COHORT_HISTOGRAMS):
        ax.hist([r[key] for r in ok], bins=20, color="0.6")
        ax.set_xlabel(label(key))
        ax.set_ylabel("subjects")
        plain_axis(ax)
    if aged:
        for ax, key in zip(axes[1], COHORT_BY_AGE):
            ax.plot([r["age_years"] for r in aged], [r[key] for r in aged], ".", ms=3)
            ax.set_xlabel(label("age_years"))
            ax.set_ylabel(label(key))
            plain_axis(ax)
    fig.suptitle(f"{result.cohort.name}: {len(ok)} of {len(result.rows)} subjects")
    fig.tight_layout()
    return fig


def figure(result: CohortResult) -> bytes:
    """cohort.png (``draw``)."""
    from generator.results.plots import png_bytes

    return png_bytes(draw(result), dpi=90)


def same_table(a: list[dict], b: list[dict], timing: tuple[str, ...] = ("wall_s",)) -> bool:
    """Equal apart from the timing columns (NaN equal to NaN)."""
    def clean(rows):
        return json.dumps([{k: v for k, v in r.items() if k not in timing} for r in rows], sort_keys=True)
    return clean(a) == clean(b)
