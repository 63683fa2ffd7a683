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
failed) and ``wall_s`` (the only column that differs between runs); ``cohort.png``.
Chunks are written to ``parts/`` as they finish (Parquet, atomically); a rerun of the same file
skips finished chunks, so an interrupted study resumes where it stopped.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from generator._version import __version__
from generator.io import tomlfile
from generator.errors import HemospiceError, InputError, Problem, suggest
from generator.io.files import atomic_write_bytes, atomic_write_text, publish
from generator.model import data
from generator.model.model import CHANGE_RANGES, MODELS, VESSEL_PROPERTIES, Model
from generator.simulation.solution import simulate
from generator.run import executor as executors
from generator.studies.compare import sweep_csv

TOP_KEYS = {"name", "note", "model", "subjects", "seed", "chunk_subjects", "age", "parameter"}
PARAMETER_KEYS = {"path", "distribution", "mean", "sd", "median", "sigma", "low", "high", "age_slope_per_year",
                  "age_reference_years", "min", "max", "source"}
DISTRIBUTIONS = {"normal": ("mean", "sd"), "lognormal": ("median", "sigma"), "uniform": ("low", "high")}
FACTOR_PATHS = ("stiffening_factor", "peripheral_resistance_factor", "contractility_factor")
MAX_SUBJECTS = 1_000_000
UNSTEADY = "no periodic steady state"  # the metrics are those of the last beat simulated
# what each subject's row reports (key paths of summary.json)
COHORT_METRICS = ("aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg", "vessels.asc_aorta.pulse_mmhg",
                  "aortic_root_systolic_mmhg", "aortic_root_pulse_mmhg",
                  "cardiac_output_ml_s", "stroke_volume_ml", "heart_rate_hz", "pwv_cf_m_s", "lv_ejection_fraction",
                  "flow_share_percent.brain", "beats_simulated")


@dataclass(frozen=True)
class Parameter:
    path: str
    distribution: str
    a: float  # mean / median / low
    b: float  # sd / sigma / high
    slope_per_year: float = 0.0
    reference_years: float = 0.0
    low: float = -math.inf  # truncation (the file's bounds and the physical range)
    high: float = math.inf
    source: str = ""


@dataclass(frozen=True)
class Cohort:
    name: str
    path: str
    model: str
    subjects: int
    seed: int
    chunk_subjects: int
    age_years: tuple[float, float] | None
    parameters: tuple[Parameter, ...]
    text: str = field(repr=False, default="")


def _inside(lo: float, lo_in: bool, hi: float, hi_in: bool) -> tuple[float, float]:
    """A closed interval inside a range whose ends may be open (a value on an open end is refused)."""
    eps = 1e-9
    return (lo if lo_in or math.isinf(lo) else lo + eps * max(1.0, abs(lo)),
            hi if hi_in or math.isinf(hi) else hi - eps * max(1.0, abs(hi)))


NAMED_FACTORS = ("stiffening_factor", "peripheral_resistance_factor")  # factors that take [names]


def split_path(path: str) -> tuple[str, tuple[str, ...] | None]:
    """``"stiffening_factor[a, b]"`` -> ("stiffening_factor", ("a", "b")); any other path -> (path, None)."""
    path = str(path).strip()
    if path.endswith("]") and "[" in path:
        base, _, inside = path[:-1].partition("[")
        return base.strip(), tuple(n.strip() for n in inside.split(","))
    return path, None


def canonical_path(path: str) -> str:
    """The one spelling of a parameter path, its column in the table: blanks around the names
    of a vessel list dropped (the names stay in the order written)."""
    base, names = split_path(path)
    return base if names is None else f"{base}[{','.join(names)}]"


def same_parameter(a: str, b: str) -> bool:
    """Two paths that set the same thing (a list of vessels in any order)."""
    (ba, na), (bb, nb) = split_path(a), split_path(b)
    return ba == bb and (na is None) == (nb is None) and (na is None or set(na) == set(nb))


def physical_range(model: Model, path: str) -> tuple[float, float]:
    """The closed range a parameter's values must lie in (within the Model's own checks)."""
    path = split_path(path)[0]
    if path in FACTOR_PATHS:
        return _inside(*CHANGE_RANGES["factor"][:4])
    if path == "heart_rate_hz":
        return _inside(*CHANGE_RANGES["hz"][:4])
    parts = path.split(".")
    if len(parts) == 3 and parts[0] == "stenosis":
        return _inside(*CHANGE_RANGES["area_reduction_percent"][:4])
    if path == "stressed_volume_ml":
        lo, hi = data.MODEL_PARAMETERS["stressed_volume"][1:]
        return lo, hi
    col = None
    if len(parts) == 3 and parts[0] == "vessel" and parts[2] in VESSEL_PROPERTIES:
        col = next(c for c in data.VESSEL_COLUMNS if c.name == parts[2])
    if len(parts) == 3 and parts[0] == "block":
        col = next((c for c in data.BLOCK_COLUMNS if c.name == parts[2]), None)
    if col is not None:
        return _inside(col.minimum if col.minimum is not None else -math.inf, col.minimum_inclusive,
                       col.maximum if col.maximum is not None else math.inf, True)
    return -math.inf, math.inf


def apply(model: Model, path: str, value: float) -> Model:
    path, names = split_path(path)
    if path == "stiffening_factor":
        return model.with_stiffening(value, names)
    if path == "peripheral_resistance_factor":
        return model.with_peripheral_resistance(value, names)
    if path == "contractility_factor":
        return model.with_contractility(value)
    return model.with_parameter(path, value)


class FileChecks:
    """The checks that cohort and study files share (``load`` here, ``sensitivity.load``):
    every problem collected with its key and value, raised at once by ``raise_any``."""

    def __init__(self, file: str):
        self.file, self.problems = file, []

    def problem(self, msg, key=None, value=None, allowed=None) -> None:
        self.problems.append(Problem(self.file, msg, column=key, value=None if value is None else str(value),
                                     allowed=allowed))

    def known_keys(self, table: dict, allowed, where: str = "") -> None:
        for key in table:
            if key not in allowed:
                self.problem(f"{where}unknown key '{key}'{suggest(key, allowed)}", key,
                             allowed=", ".join(sorted(allowed)))

    def whole(self, raw: dict, key: str, lo: int, hi: int, default=None) -> int:
        v = raw.get(key, default)
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            self.problem(f"'{key}' must be a whole number from {lo} to {hi}", key, v)
            return lo
        return v

    def text(self, table: dict, keys, where: str = "") -> None:
        for key in keys:
            if key in table and not isinstance(table[key], str):
                self.problem(f"{where}'{key}' must be text", key, table[key])

    def model_name(self, raw: dict) -> str:
        name = raw.get("model", "paper")
        if name not in MODELS:
            self.problem(f"unknown model{suggest(str(name), MODELS)}", "model", name, ", ".join(MODELS))
            return "paper"
        return str(name)

    def parameter_path(self, model: Model, path, where: str) -> bool:
        """A path of ``apply`` that this model takes (``with_parameter``'s, or a factor, on named
        vessels for the factors of ``NAMED_FACTORS``)."""
        base, names = split_path(str(path))
        if names is None and ("[" in str(path) or "]" in str(path)):
            self.problem(f"{where}: a list of vessels is written base[vessel,vessel] at the end of the path", "path",
                         path, ", ".join(f"{f}[vessel,...]" for f in NAMED_FACTORS))
            return False
        if names is not None:
            if base not in NAMED_FACTORS:
                self.problem(f"{where}: only {' and '.join(NAMED_FACTORS)} take a list of vessels in brackets",
                             "path", path, ", ".join(f"{f}[vessel,...]" for f in NAMED_FACTORS))
                return False
            if len(set(names)) != len(names) or not all(names):
                self.problem(f"{where}: the list in brackets needs distinct vessel names, comma-separated", "path", path)
                return False
            try:  # the Model's own checks name an unknown vessel or bed and suggest one
                apply(model, str(path), 1.0)
            except InputError as exc:
                self.problem(f"{where}: {exc.problems[0].message}", "path", exc.problems[0].value or path,
                             exc.problems[0].allowed)
                return False
            return True
        try:
            if path not in FACTOR_PATHS:
                model.check_parameter_path(str(path))
        except InputError as exc:
            self.problem(f"{where}: {exc.problems[0].message}", "path", path, exc.problems[0].allowed)
            return False
        if path == "contractility_factor" and not model.variant.elastance_ventricles:
            self.problem(f"{where}: contractility needs elastance ventricles (the physiological model)", "path", path)
            return False
        return True

    def overridden(self, model: Model, paths: list[str]) -> None:
        """A factor whose every target a later parameter sets outright acts on nothing
        (parameters apply in file order): refused. Stiffening: the vessels' moduli; the paper
        model's peripheral resistance: the arteriole block's R."""
        for i, p in enumerate(paths):
            base, names = split_path(p)
            later = paths[i + 1:]
            if base == "stiffening_factor":
                targets = [f"vessel.{v}.youngs_modulus_mpa" for v in (names or model.vessel_names)]
            elif base == "peripheral_resistance_factor" and names is None and not model.variant.vessel_beds:
                targets = ["block.arterioles.r_pa_s_per_ml"]
            else:
                continue
            if all(t in later for t in targets):
                self.problem(f"parameter {i + 1}: '{p}' acts on nothing: later parameters set every value it scales "
                             f"outright ({', '.join(targets[:3])}{', ...' if len(targets) > 3 else ''})", "path", p)

    def raise_any(self) -> None:
        if self.problems:
            raise InputError(self.problems)


def load(path: Path | str) -> Cohort:
    """Read and check a cohort file: every problem at once, with its line, value and range."""
    file = str(path)
    text, raw = tomlfile.read(path, "cohort")
    checks = FileChecks(file)
    problem = checks.problem
    checks.known_keys(raw, TOP_KEYS)

    def whole(key, lo, hi, default=None):
        return checks.whole(raw, key, lo, hi, default)

    name = raw.get("name")
    if not isinstance(name, str) or not name.strip():
        problem("a cohort needs a name (name = \"...\")", "name")
    model_name = checks.model_name(raw)
    subjects = whole("subjects", 1, MAX_SUBJECTS)
    seed = whole("seed", 0, 2 ** 63 - 1)
    chunk = whole("chunk_subjects", 1, 10_000, 10)
    age = None
    if "age" in raw:
        a = raw["age"]
        checks.known_keys(a if isinstance(a, dict) else {}, ("min_years", "max_years"), "[age]: ")
        lo, hi = (a.get("min_years"), a.get("max_years")) if isinstance(a, dict) else (None, None)
        if not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in (lo, hi)) or not 0 <= lo <= hi <= 120:
            problem("[age] needs min_years and max_years, 0 <= min <= max <= 120", "age", a)
        else:
            age = (float(lo), float(hi))
    model = Model.named(model_name)
    params = []
    entries = raw.get("parameter", [])
    if not isinstance(entries, list) or not all(isinstance(e, dict) for e in entries):
        problem("[[parameter]] must be an array of tables", "parameter")
        entries = []
    if not entries:
        problem("a cohort needs at least one [[parameter]]", "parameter")
    seen: list[str] = []
    for i, e in enumerate(entries):
        where = f"parameter {i + 1}"
        checks.known_keys(e, PARAMETER_KEYS, f"{where}: ")
        p = e.get("path")
        if not checks.parameter_path(model, p, where):
            continue
        p = canonical_path(p)
        first = next((k for k, q in enumerate(seen) if same_parameter(p, q)), None)
        if first is not None:
            problem(f"{where}: '{p}' given twice (as parameter {first + 1} already)", "path", p)
        seen.append(p)
        dist = e.get("distribution")
        if not isinstance(dist, str) or dist not in DISTRIBUTIONS:
            problem(f"{where}: unknown distribution{suggest(str(dist), DISTRIBUTIONS)}", "distribution", dist,
                    ", ".join(DISTRIBUTIONS))
            continue
        nums = {}
        for key in DISTRIBUTIONS[dist] + ("age_slope_per_year", "age_reference_years", "min", "max"):
            v = e.get(key, {"age_slope_per_year": 0.0, "age_reference_years": 0.0, "min": -math.inf,
                            "max": math.inf}.get(key))
            if v is None or isinstance(v, bool) or not isinstance(v, (int, float)) or (
                    math.isnan(v) or (math.isinf(v) and key not in ("min", "max"))):
                problem(f"{where}: '{key}' must be a number", key, v)
                v = 0.0
            nums[key] = float(v)
        for key in e:
            if key in {k for d in DISTRIBUTIONS.values() for k in d} - set(DISTRIBUTIONS[dist]):
                problem(f"{where}: '{key}' is not a parameter of the {dist} distribution", key,
                        allowed=", ".join(DISTRIBUTIONS[dist]))
        if "age_reference_years" in e and age is None:
            problem(f"{where}: 'age_reference_years' needs an [age] table", "age_reference_years")
        checks.text(e, ("source",), f"{where}: ")
        a, b = (nums[k] for k in DISTRIBUTIONS[dist])
        if dist in ("normal", "lognormal") and b <= 0:
            problem(f"{where}: '{DISTRIBUTIONS[dist][1]}' must be positive", DISTRIBUTIONS[dist][1], b)
        if dist == "lognormal" and a <= 0:
            problem(f"{where}: 'median' must be positive", "median", a)
        if dist == "uniform" and not a < b:
            problem(f"{where}: 'low' must be below 'high'", "low", a)
        plo, phi = physical_range(model, str(p))
        lo, hi = max(plo, nums["min"]), min(phi, nums["max"])
        if nums["min"] >= nums["max"]:
            problem(f"{where}: 'min' must be below 'max'", "min", f"{nums['min']:g}, {nums['max']:g}")
        elif not lo < hi:
            problem(f"{where}: its bounds leave no values within the physical range", "max",
                    f"{nums['min']:g}, {nums['max']:g}", f"{plo:g} to {phi:g}")
        elif dist == "uniform" and not (lo <= a + min(0.0, _age_shift(nums, age)) and
                                        b + max(0.0, _age_shift(nums, age)) <= hi):
            problem(f"{where}: [low, high] (moved by the age trend) leaves the allowed range", "low",
                    f"{a:g}, {b:g}", f"{lo:g} to {hi:g}")
        elif dist != "uniform" and b > 0 and (dist == "normal" or a > 0) and \
                (not lo <= a <= hi or _age_shift(nums, age)) and _mass(dist, a, b, lo, hi, nums, age) < MIN_MASS:
            problem(f"{where}: less than {MIN_MASS:.0%} of the distribution lies within the allowed range "
                    "(its samples would pile up on a bound)", DISTRIBUTIONS[dist][0], a, f"{lo:g} to {hi:g}")
        if nums["age_slope_per_year"] and age is None:
            problem(f"{where}: 'age_slope_per_year' needs an [age] table", "age_slope_per_year")
        params.append(Parameter(str(p), str(dist), a, b, nums["age_slope_per_year"], nums["age_reference_years"],
                                lo, hi, str(e.get("source", ""))))
    paths = [p.path for p in params]
    for v in model.vessel_names:
        if f"vessel.{v}.radius_cm" in paths and f"vessel.{v}.area_cm2" in paths:
            problem(f"vessel.{v}.radius_cm and vessel.{v}.area_cm2 set the same geometry (the later would undo "
                    "the earlier): vary one", "path")
    checks.overridden(model, paths)
    checks.text(raw, ("name", "note"))
    checks.raise_any()
    return Cohort(str(name), file, str(model_name), subjects, seed, chunk, age, tuple(params), text)


MIN_MASS = 0.01  # of a distribution within the allowed range, at least


def _age_shift(nums: dict, age) -> float:
    """The largest move of the centre by the age trend over the cohort's ages (signed)."""
    if age is None or not nums["age_slope_per_year"]:
        return 0.0
    shifts = [nums["age_slope_per_year"] * (x - nums["age_reference_years"]) for x in age]
    return max(shifts, key=abs)


def _mass(dist: str, a: float, b: float, lo: float, hi: float, nums: dict, age) -> float:
    """The smallest share of the distribution within [lo, hi] over the cohort's ages (checked
    when its centre lies outside the range: a spread far wider than the range is fine, it is
    then nearly uniform within it)."""
    from scipy import stats

    ends = [0.0] if age is None else [nums["age_slope_per_year"] * (x - nums["age_reference_years"]) for x in age]
    out = 1.0
    for shift in ends:
        if dist == "normal":
            d = stats.norm(a + shift, b)
            out = min(out, float(d.cdf(hi) - d.cdf(lo)))
        else:
            d = stats.norm(math.log(a) + shift, b)
            out = min(out, float(d.cdf(math.log(hi)) - (d.cdf(math.log(lo)) if lo > 0 else 0.0)) if hi > 0 else 0.0)
    return out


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
    (model name, subjects) or (model name, subjects, metric key paths)."""
    model_name, subjects = task[0], task[1]
    metrics = tuple(task[2]) if len(task) > 2 else COHORT_METRICS
    base = Model.named(model_name)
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
            row["error"] = "" if summary["steady_state"] else UNSTEADY
        except HemospiceError as exc:
            row.update({k: float("nan") for k in metrics if k not in s})
            row["steady_state"] = False
            row["max_beat_change_mmhg"] = float("nan")
            problems = getattr(exc, "problems", None)
            row["error"] = (str(problems[0]) if problems else str(exc).splitlines()[0])[:300]
        row["wall_s"] = time.perf_counter() - start
        rows.append(row)
    return rows


def run_subjects(model_name: str, subjects: list[dict], chunk_subjects: int, source_text: str,
                 folder: Path | str | None, ex: executors.Executor | None, progress: bool = False,
                 metrics: tuple[str, ...] = COHORT_METRICS) -> list[dict]:
    """Every subject's row, sorted by subject: chunks on ``ex``; each finished chunk written to
    ``folder/parts`` at once, and chunks found there (of the same study file and hemospice
    version) not run again."""
    ex = ex or executors.LocalExecutor(1)
    chunks = [(model_name, subjects[i: i + chunk_subjects], tuple(metrics))
              for i in range(0, len(subjects), chunk_subjects)]
    done: dict[int, list[dict]] = {}
    # "x/../y" normalised: mkdir would make x on its way, and only the folders listed in made are removed
    folder = Path(os.path.abspath(folder)) if folder is not None else None
    parts = folder / "parts" if folder is not None else None
    made = []  # folders this call made: removed again if nothing was written into them
    if parts is not None:
        made = [d for d in (*reversed(folder.parents), folder, parts) if not d.exists()]
        try:
            parts.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise HemospiceError(f"cannot make the parts folder {parts}: {exc.strerror or exc}") from None
        stamp = parts / "COHORT"
        if stamp.exists() and not stamp.is_file():
            raise HemospiceError(f"{stamp} is not a file: remove it")
        fingerprint = hashlib.sha256((source_text + __version__).encode()).hexdigest()[:16]
        if stamp.exists() and stamp.read_text().strip() != fingerprint:
            raise HemospiceError(f"{parts} holds chunks of another cohort file or hemospice version: remove it, "
                                 "or write this cohort elsewhere (--results)")
        atomic_write_text(stamp, fingerprint + "\n")
        for i in range(len(chunks)):
            f = parts / f"chunk-{i:05d}.parquet"
            if f.is_file():
                try:
                    rows = _read_parquet(f)
                except Exception:  # a part cut short: run it again
                    rows = None
                # a part is reused only when it holds exactly its own subjects
                if rows is not None and [r.get("subject") for r in rows] == [x["subject"] for x in chunks[i][1]]:
                    done[i] = rows
                else:
                    f.unlink()
            elif f.exists():
                raise HemospiceError(f"{f} is not a file: remove it")
    start = time.perf_counter()
    failed = sum(1 for rows in done.values() for r in rows if r["error"])
    finished = sum(len(rows) for rows in done.values())

    def on_done(i: int, rows: list[dict]) -> None:
        nonlocal failed, finished
        if i in done:  # a chunk run twice (a retried task): the first result stands
            return
        done[i] = rows
        if parts is not None:
            atomic_write_bytes(parts / f"chunk-{i:05d}.parquet", _parquet_bytes(rows))
        finished += len(rows)
        failed += sum(1 for r in rows if r["error"])
        executors.show(executors.progress_line(finished, failed, len(subjects), time.perf_counter() - start), progress)

    todo = [i for i in range(len(chunks)) if i not in done]
    try:
        ex.run(run_chunk, [chunks[i] for i in todo], lambda k, rows: on_done(todo[k], rows))
    except BaseException:  # no chunk finished (a scheduler that cannot be reached): leave nothing behind
        if made and not done:
            (parts / "COHORT").unlink(missing_ok=True)
            for d in reversed(made):
                try:
                    d.rmdir()
                except OSError:
                    break
        raise
    if progress:
        print(file=sys.stderr)
    return sorted((r for rs in done.values() for r in rs), key=lambda r: r["subject"])


@dataclass
class CohortResult:
    cohort: Cohort
    rows: list[dict]
    folder: Path | None
    elapsed_s: float
    engine: str

    @property
    def failures(self) -> list[dict]:
        return [r for r in self.rows if r["error"]]

    def to_dataframe(self):
        import pandas as pd

        return pd.DataFrame(self.rows)


def _parquet_bytes(rows: list[dict]) -> bytes:
    import io

    import pyarrow as pa
    import pyarrow.parquet as pq

    buf = io.BytesIO()
    pq.write_table(pa.Table.from_pylist(rows), buf)
    return buf.getvalue()


def _read_parquet(path: Path) -> list[dict]:
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


def run(cohort: Cohort | Path | str, folder: Path | str | None = None, ex: executors.Executor | None = None,
        fmt: str = "parquet", figures: bool = True, progress: bool = False) -> CohortResult:
    """Simulate every subject (resuming from ``folder/parts``) and write the table."""
    c = cohort if isinstance(cohort, Cohort) else load(cohort)
    folder = Path(os.path.abspath(folder)) if folder is not None else None  # as run_subjects: no stray "x" of x/..
    if fmt not in ("parquet", "csv"):
        raise InputError([Problem("option --format", "unknown table format", value=str(fmt), allowed="parquet, csv")])
    ex = ex or executors.LocalExecutor(1)
    start = time.perf_counter()
    rows = run_subjects(c.model, sample(c), c.chunk_subjects, c.text, folder, ex, progress)
    result = CohortResult(c, rows, Path(folder) if folder is not None else None, time.perf_counter() - start, ex.name)
    if folder is not None:
        files = {f"cohort.{fmt}": _parquet_bytes(rows) if fmt == "parquet" else sweep_csv(rows, digits=9).encode()}
        if figures:
            files["cohort.png"] = figure(result)
        publish(Path(folder), files, stale=frozenset({"cohort.parquet", "cohort.csv", "cohort.png"}))
    return result


def figure(result: CohortResult) -> bytes:
    """Distributions of four outputs, and pulse wave velocity and pulse pressure against age."""
    import io

    from generator.results.plots import plt, png_bytes  # plots sets the Agg backend first

    ok = [r for r in result.rows if not r["error"]]
    fig, axes = plt.subplots(2, 3, figsize=(12, 7))
    for ax, key in zip(axes[0], ("aortic_root_pulse_mmhg", "aorta_mean_mmhg", "cardiac_output_ml_s")):
        ax.hist([r[key] for r in ok], bins=20, color="0.6")
        ax.set_xlabel(key)
        ax.set_ylabel("subjects")
    aged = [r for r in ok if "age_years" in r]
    for ax, key in zip(axes[1], ("pwv_cf_m_s", "aortic_root_pulse_mmhg", "flow_share_percent.brain")):
        if aged:
            ax.plot([r["age_years"] for r in aged], [r[key] for r in aged], ".", ms=3)
            ax.set_xlabel("age (years)")
        ax.set_ylabel(key)
    fig.suptitle(f"{result.cohort.name}: {len(ok)} of {len(result.rows)} subjects")
    fig.tight_layout()
    return png_bytes(fig, dpi=90)


def same_table(a: list[dict], b: list[dict], timing: tuple[str, ...] = ("wall_s",)) -> bool:
    """Equal apart from the timing columns (NaN equal to NaN)."""
    def clean(rows):
        return json.dumps([{k: v for k, v in r.items() if k not in timing} for r in rows], sort_keys=True)
    return clean(a) == clean(b)
