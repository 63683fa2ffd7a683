"""A cohort file: what it may say, its parameters' paths and physical ranges, and the one reader
that checks it (``load``: every problem at once, with its line, value and range). The file's form is
``generator.studies.cohort``'s docstring; ``FileChecks`` also serves the sensitivity study's files."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

from generator.errors import InputError, Problem, suggest
from generator.io import shipped, tomlfile
from generator.io.numbers import NotANumber, real_number, shown
from generator.io.text import RULE as TEXT_RULE, unprintable
from generator.model import data, variants
from generator.model.model import CHANGE_RANGES, MODELS, VESSEL_PROPERTIES, Model


TOP_KEYS = {"name", "note", "model", "subjects", "seed", "chunk_subjects", "age", "parameter"}
PARAMETER_KEYS = {"path", "distribution", "mean", "sd", "median", "sigma", "low", "high", "age_slope_per_year",
                  "age_reference_years", "min", "max", "source"}
DISTRIBUTIONS = {"normal": ("mean", "sd"), "lognormal": ("median", "sigma"), "uniform": ("low", "high")}
FACTOR_PATHS = ("stiffening_factor", "peripheral_resistance_factor", "contractility_factor")
MAX_SUBJECTS = 1_000_000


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
        return CHANGE_RANGES["factor"].closed()
    if path == "heart_rate_hz":
        return CHANGE_RANGES["hz"].closed()
    parts = path.split(".")
    if len(parts) == 3 and parts[0] in ("stenosis", "aneurysm", "valve_stenosis", "valve_regurgitation") \
            and parts[2] in CHANGE_RANGES:
        return CHANGE_RANGES[parts[2]].closed()
    if path == "stressed_volume_ml":
        return data.MODEL_PARAMETERS["stressed_volume"].closed()
    col = None
    if len(parts) == 3 and parts[0] == "vessel" and parts[2] in VESSEL_PROPERTIES:
        col = next(c for c in data.VESSEL_COLUMNS if c.name == parts[2])
    if len(parts) == 3 and parts[0] == "block":
        col = next((c for c in data.BLOCK_COLUMNS if c.name == parts[2]), None)
    if col is not None:
        return col.range.closed()
    return -math.inf, math.inf


def apply(model: Model, path: str, value: float) -> Model:
    """The one grammar of parameter paths (``model.parameter_paths``), as a sweep's."""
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
        """Free text (a name, a note, a source): text, printable (``io.text``); a name on one line."""
        for key in keys:
            if key in table and not isinstance(table[key], str):
                self.problem(f"{where}'{key}' must be text", key, shown(table[key]))
            elif key in table and unprintable(table[key], lines=key != "name"):
                self.problem(f"{where}'{key}' holds the character {unprintable(table[key], lines=key != 'name')}", key,
                             shown(table[key]), TEXT_RULE + (", on one line" if key == "name" else ""))

    def number(self, table: dict, key: str, default, where: str, infinite_ok: bool = False) -> float | None:
        """A number of the file (``io.numbers.real_number``; ``infinite_ok``: also -inf and inf, an open
        bound), or None with the problem noted, naming the value as given."""
        v = table.get(key, default)
        try:
            return real_number(v)
        except NotANumber as exc:
            if infinite_ok and isinstance(v, float) and math.isinf(v):
                return v
            self.problem(f"{where}: '{key}' must be a number: {exc.reason}", key, shown(v))
            return None

    def model_name(self, raw: dict) -> str:
        name = raw.get("model", variants.DEFAULT.name)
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


def _parameter(checks: FileChecks, model: Model, e: dict, where: str, seen: list[str], age) -> Parameter | None:
    """One [[parameter]] table checked (its path, distribution, numbers, bounds against the model's
    physical range and the age trend); None where it cannot be read. ``seen``: the paths before it."""
    problem = checks.problem
    checks.known_keys(e, PARAMETER_KEYS, f"{where}: ")
    p = e.get("path")
    if not checks.parameter_path(model, p, where):
        return None
    p = canonical_path(p)
    first = next((k for k, q in enumerate(seen) if same_parameter(p, q)), None)
    if first is not None:
        problem(f"{where}: '{p}' given twice (as parameter {first + 1} already)", "path", p)
    seen.append(p)
    dist = e.get("distribution")
    if not isinstance(dist, str) or dist not in DISTRIBUTIONS:
        problem(f"{where}: unknown distribution{suggest(str(dist), DISTRIBUTIONS)}", "distribution", dist,
                ", ".join(DISTRIBUTIONS))
        return None
    nums, defaults = {}, {"age_slope_per_year": 0.0, "age_reference_years": 0.0, "min": -math.inf, "max": math.inf}
    for key in DISTRIBUTIONS[dist] + tuple(defaults):
        nums[key] = checks.number(e, key, defaults.get(key), where, infinite_ok=key in ("min", "max"))
    if None in nums.values():  # the checks below would report a stand-in, not the value given
        return None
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
    return Parameter(str(p), str(dist), a, b, nums["age_slope_per_year"], nums["age_reference_years"],
                     lo, hi, str(e.get("source", "")))


def load(path: Path | str) -> Cohort:
    """Read and check a cohort file: every problem at once, with its line, value and range."""
    path = shipped.find(path, "cohort")  # a file, or a shipped one by name (io/shipped.py)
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
        parameter = _parameter(checks, model, e, f"parameter {i + 1}", seen, age)
        if parameter is not None:
            params.append(parameter)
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
