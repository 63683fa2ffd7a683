"""Scenarios: changes to the base model, read from TOML, validated, applied to a copy.

A scenario file (gallery in ``scenarios/``; every key below is optional except ``name``):

    name = "70 % right internal carotid stenosis"
    note = "why, and what physiology predicts"
    sites = ["r_int_carotid", "asc_aorta"]        # waveforms to overlay (vessels or blocks)

    [model]                                      # circuit choices
    convention = "paper"                         # or "consistent"
    valve_set = "default"
    compartments = 1

    [[stenosis]]                                 # also an occlusion (up to 99.9 %)
    vessel = "r_int_carotid"
    area_reduction_percent = 70                  # 0 <= x < 100
    length_fraction = 1.0                        # the narrowed part of the vessel, 0 < f <= 1

    [[aneurysm]]
    vessel = "abdominal_aorta_2"
    area_increase_percent = 150                  # 0 < x <= 1000
    length_fraction = 0.5

    [stiffening]                                 # Young's modulus x factor
    factor = 2.0                                 # 0.1 <= factor <= 10
    vessels = ["asc_aorta", "thoracic_aorta"]    # default: every vessel

    [peripheral_resistance]                      # arterioles (default) or named beds
    factor = 1.4                                 # 0.1 <= factor <= 10
    beds = ["coeliac"]                           # terminal vessels; default: the arteriole block

    [heart_rate]
    hz = 2.0                                     # 0.5 <= hz <= 3.5

    [[valve_stenosis]]                           # an added series resistance
    valve = "aortic"
    resistance_pa_s_per_ml = 20                  # > 0

    [[valve_regurgitation]]                      # a leak across the valve
    valve = "mitral"
    leak_resistance_pa_s_per_ml = 150            # > 0

    [[expect]]                                   # direction tests (tests/model/test_scenario.py)
    metric = "terminal_bed_flow_ml_s.r_int_carotid"   # a key path of summary.json
    change = "decrease"                          # "increase" or "decrease"
    at_least_percent = 50                        # optional: the relative change, at least
    models = ["paper"]                           # optional: the models it is for (default: both)

Stenosis and aneurysm recompute R, L and C from formulas (1)-(3) with the changed area
over the changed part of the vessel (the radius follows the area; the wall keeps its
thickness and modulus). Heart rate: the beat is rescaled by Bazett's rule, the duration
of contraction and relaxation proportional to the square root of the period
(S' = S sqrt(T'/T)), diastole taking the rest; at most 0.85 of the beat.
In the physiological model a stenosis also gets Young and Tsai's nonlinear expansion loss
(``generator.netlist.blocks.vessel.young_tsai_elements``); the paper model keeps formula (1) alone.

Each change is applied by the ``Model`` method of the same name (``generator.model.model``):
a scenario file and a script make the same model.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from generator.io import shipped, tomlfile
from generator.io.text import RULE as TEXT_RULE, unprintable
from generator.errors import InputError, Problem, suggest
from generator.io.numbers import NotANumber, real_number, shown
from generator.io.frozen import FrozenDict
from generator.io.ranges import Range, count_range
from generator.model import data, units
from generator.model import sites as model_sites
from generator.model.checks import first_repeat
from generator.model.data import VALVES, DataSet
from generator.model.model import CHANGE_RANGES, Model
from generator.model.variants import DEFAULT, MODELS

MAX_SCENARIO_BYTES = 1_000_000
TOP_KEYS = {"name", "note", "sites", "model", "stenosis", "aneurysm", "stiffening", "peripheral_resistance",
            "heart_rate", "valve_stenosis", "valve_regurgitation", "expect"}
TABLE_KEYS = {
    "model": {"convention", "valve_set", "compartments"},
    "stenosis": {"vessel", "area_reduction_percent", "length_fraction"},
    "aneurysm": {"vessel", "area_increase_percent", "length_fraction"},
    "stiffening": {"factor", "vessels"},
    "peripheral_resistance": {"factor", "beds"},
    "heart_rate": {"hz"},
    "valve_stenosis": {"valve", "resistance_pa_s_per_ml"},
    "valve_regurgitation": {"valve", "leak_resistance_pa_s_per_ml"},
    "expect": {"metric", "change", "at_least_percent", "at_most_percent", "models"},
}
RANGES = FrozenDict({  # key: its Range (io/ranges.py): the model changes' own, and the scenario's
    **CHANGE_RANGES,
    "compartments": count_range(1, 64),
    "at_least_percent": Range(0.0, 1e6, True, True, "%"),
    "at_most_percent": Range(0.0, 1e6, True, True, "%"),
})


@dataclass
class Expectation:
    metric: str
    change: str
    at_least_percent: float | None = None
    at_most_percent: float | None = None
    models: tuple[str, ...] = MODELS  # the models this expectation is for (variants.MODELS)
    line: int | None = None  # its 'metric' line in the scenario file


@dataclass
class Scenario:
    name: str
    note: str
    path: str
    raw: dict
    choices: dict  # the [model] table's choices (convention, valve_set, compartments); absent: the model's own
    sites: list[str] = field(default_factory=list)
    expectations: list[Expectation] = field(default_factory=list)


def _entries(raw: dict, table: str) -> list:
    """The entries of [table] or [[table]] as a list (empty when absent)."""
    value = raw.get(table)
    return [] if value is None else value if isinstance(value, list) else [value]


def _line_of(text: str, table: str | None, index: int, key: str | None) -> int | None:
    """Best-effort line number (1-based) of ``key`` in the index-th [table] / [[table]]."""
    lines = text.splitlines()
    start, count = 0, -1
    if table is not None:
        header = re.compile(r"^\s*\[\[?\s*" + re.escape(table) + r"\s*\]\]?\s*(#.*)?$")
        for i, line in enumerate(lines):
            if header.match(line):
                count += 1
                if count == index:
                    start = i
                    break
        else:
            return None
        if key is None:
            return start + 1
    keypat = re.compile(r"^\s*" + re.escape(key or "") + r"\s*=")
    for i in range(start + (1 if table else 0), len(lines)):
        if table is not None and i > start and re.match(r"^\s*\[", lines[i]):
            break
        if keypat.match(lines[i]):
            return i + 1
    return start + 1 if table else None


def load(path: Path | str, ds: "DataSet | Model | None" = None) -> Scenario:
    """Read and validate a scenario against a data set (``ds``; a model's data; default: the paper
    model's, ``data.load()``); one InputError lists every problem (file, line, value). ``path`` is a
    scenario file or the name of a shipped one (``"carotid_stenosis_70"``; ``io.shipped``)."""
    path = shipped.find(path, "scenario")
    ds = ds.data if isinstance(ds, Model) else data.load() if ds is None else ds
    file = str(path)
    text, raw = tomlfile.read(path, "scenario", MAX_SCENARIO_BYTES)
    return from_dict(raw, text, file, ds)


class _Reader:
    """One scenario's checks, each collecting its problems (file, line, key, value) in file order."""

    def __init__(self, raw: dict, text: str, file: str, ds: DataSet):
        self.raw, self.text, self.file, self.ds = raw, text, file, ds
        self.problems: list[Problem] = []
        self.vessels = [v.name for v in ds.vessels]

    def where(self, table, index, key):
        return _line_of(self.text, table, index, key)

    def problem(self, msg, table=None, index=0, key=None, value=None, allowed=None, unit=None):
        self.problems.append(Problem(self.file, msg, None, key, None if value is None else str(value), unit, allowed,
                                     line=self.where(table, index, key)))

    def number(self, table, i, entry, key, required=True):
        if key not in entry:
            if required:
                self.problem(f"[{table}] needs '{key}'", table, i, None)
            return None
        v = entry[key]
        r = RANGES[key]
        try:  # the API's one rule (io/numbers.py): a TOML string is never a number
            x = real_number(v)
        except NotANumber as exc:
            self.problem(f"'{key}' {exc.reason}", table, i, key, shown(v), allowed=r.text(), unit=r.unit)
            return None
        if not r.contains(x):
            self.problem(f"'{key}' out of range", table, i, key, shown(v), allowed=r.text(), unit=r.unit)
            return None
        return x

    def name_in(self, table, i, entry, key, choices, what):
        v = entry.get(key)
        if v is None:
            self.problem(f"[{table}] needs '{key}'", table, i, None)
            return None
        if v not in choices:
            self.problem(f"unknown {what}{suggest(str(v), choices)}", table, i, key, v)
            return None
        return v

    def keys(self) -> None:
        """Known top-level keys, a name, and known keys in every table."""
        for key in self.raw:
            if key not in TOP_KEYS:
                self.problem(f"unknown key '{key}'{suggest(key, TOP_KEYS)}", key=key, allowed=", ".join(sorted(TOP_KEYS)))
        if not isinstance(self.raw.get("name"), str) or not self.raw.get("name", "").strip():
            self.problem("a scenario needs a name (name = \"...\")", key="name")
        for key, lines in (("name", False), ("note", True)):  # printed and written: printable text only
            value = self.raw.get(key)
            if key == "note" and value is not None and not isinstance(value, str):
                self.problem("'note' must be text", key=key, value=shown(value))
            elif isinstance(value, str) and unprintable(value, lines):
                self.problem(f"'{key}' holds the character {unprintable(value, lines)}", key=key,
                             value=shown(value), allowed=TEXT_RULE + ("" if lines else ", on one line"))
        for table, keys in TABLE_KEYS.items():
            for i, entry in enumerate(_entries(self.raw, table)):
                if not isinstance(entry, dict):
                    self.problem(f"'{table}' must be a table", table, i)
                    continue
                for k in entry:
                    if k not in keys:
                        self.problem(f"unknown key '{k}' in [{table}]{suggest(k, keys)}", table, i, k,
                                     allowed=", ".join(sorted(keys)))

    def model_choices(self) -> tuple[dict, float | None]:
        """The [model] table's convention, valve set and compartment count, checked against the data."""
        raw, ds = self.raw, self.ds
        for table in ("model", "stiffening", "peripheral_resistance", "heart_rate"):  # [table], not [[table]]
            if isinstance(raw.get(table), list):
                self.problem(f"[{table}] is one table: write [{table}], not [[{table}]]", table, 0)
        m = raw.get("model", {}) if isinstance(raw.get("model", {}), dict) else {}
        for key in ("convention", "valve_set"):
            if key in m and not isinstance(m[key], str):
                self.problem(f"'{key}' must be a name in quotes", "model", 0, key, m[key])
                m = {k: v for k, v in m.items() if k != key}
        if "compartments" in m and (isinstance(m["compartments"], bool) or not isinstance(m["compartments"], int)):
            self.problem("'compartments' must be a whole number", "model", 0, "compartments", m["compartments"],
                         allowed=RANGES["compartments"].text())
            m = {k: v for k, v in m.items() if k != "compartments"}
        convention = m.get("convention", units.DEFAULT_CONVENTION)
        restricted = set(ds.variant.conventions) != set(units.CONVENTIONS)
        if "convention" in m and restricted and convention not in ds.variant.conventions:
            self.problem(f"the {ds.variant.name} model is built in the {' or '.join(ds.variant.conventions)} convention",
                         "model", 0, "convention", convention, allowed=", ".join(ds.variant.conventions))
        if convention not in units.CONVENTIONS:
            self.problem(f"unknown unit convention{suggest(str(convention), units.CONVENTIONS)}", "model", 0,
                         "convention", convention, allowed=", ".join(units.CONVENTIONS))
        valve_set = m.get("valve_set", "default")
        if valve_set not in ds.valve_sets:
            self.problem(f"unknown valve set{suggest(str(valve_set), ds.valve_sets)}", "model", 0, "valve_set",
                         valve_set, allowed=", ".join(sorted(ds.valve_sets)))
        n = self.number("model", 0, m, "compartments", required=False) if "compartments" in m else 1
        return m, n

    def area_changes(self) -> None:
        """[[stenosis]] and [[aneurysm]]: one change of area per vessel."""
        touched: dict[str, str] = {}
        for table in ("stenosis", "aneurysm"):
            for i, entry in enumerate(_entries(self.raw, table)):
                if not isinstance(entry, dict):
                    continue
                v = self.name_in(table, i, entry, "vessel", self.vessels, "vessel")
                self.number(table, i, entry, "area_reduction_percent" if table == "stenosis" else "area_increase_percent")
                if "length_fraction" in entry:
                    self.number(table, i, entry, "length_fraction")
                if v is not None:
                    if v in touched:
                        self.problem(f"conflicting changes to vessel '{v}': {touched[v]} and {table}", table, i,
                                     "vessel", v, allowed="one stenosis or aneurysm per vessel")
                    touched[v] = table

    def factors(self) -> None:
        """[stiffening] and [peripheral_resistance]: a factor, and the vessels or beds it acts on."""
        terminals = self.ds.terminal_vessels()
        for table in ("stiffening", "peripheral_resistance"):
            for i, entry in enumerate(_entries(self.raw, table)):
                if not isinstance(entry, dict):
                    continue
                self.number(table, i, entry, "factor")
                key = "vessels" if table == "stiffening" else "beds"
                listed = entry.get(key, [])
                choices = self.vessels if table == "stiffening" else terminals
                if not isinstance(listed, list):
                    self.problem(f"'{key}' must be a list of names, e.g. {key} = [\"{choices[0]}\"]", table, i, key,
                                 listed)
                    listed = []
                elif key in entry and not listed:
                    self.problem(f"'{key}' is an empty list (leave the key out to mean every one)", table, i, key, listed)
                for name in listed:
                    if name not in choices:
                        what = "vessel" if table == "stiffening" else "terminal vessel (bed)"
                        self.problem(f"unknown {what}{suggest(str(name), choices)}", table, i, key, name)

    def heart_and_valves(self) -> None:
        """[heart_rate], [[valve_stenosis]] and [[valve_regurgitation]] (one change per valve)."""
        for i, entry in enumerate(_entries(self.raw, "heart_rate")):
            if isinstance(entry, dict):
                self.number("heart_rate", i, entry, "hz")
        for table, key in (("valve_stenosis", "resistance_pa_s_per_ml"),
                           ("valve_regurgitation", "leak_resistance_pa_s_per_ml")):
            seen = set()
            for i, entry in enumerate(_entries(self.raw, table)):
                if isinstance(entry, dict):
                    valve = self.name_in(table, i, entry, "valve", VALVES, "valve")
                    self.number(table, i, entry, key)
                    if valve in seen:
                        self.problem(f"conflicting changes: valve '{valve}' given twice in [[{table}]]", table, i,
                                     "valve", valve)
                    seen.add(valve)

    def expectations(self) -> list[Expectation]:
        """[[expect]]: a metric path, a direction, optional bounds, the models it is for."""
        out = []
        models_text = " and/or ".join(f'\"{m}\"' for m in MODELS)
        for i, entry in enumerate(_entries(self.raw, "expect")):
            if not isinstance(entry, dict):
                continue
            change = entry.get("change")
            if change not in ("increase", "decrease"):
                self.problem("'change' must be \"increase\" or \"decrease\"", "expect", i, "change", change)
            bounds = [self.number("expect", i, entry, k) if k in entry else None
                      for k in ("at_least_percent", "at_most_percent")]
            if None not in bounds and bounds[0] > bounds[1]:
                self.problem(f"'at_least_percent' ({bounds[0]:g} %) above 'at_most_percent' ({bounds[1]:g} %): "
                             "no change can meet both", "expect", i, "at_most_percent", shown(entry["at_most_percent"]),
                             allowed=f"at_most_percent ≥ at_least_percent ({bounds[0]:g} %)", unit="%")
            models = entry.get("models", list(MODELS))
            if not isinstance(models, list) or not models or any(m not in MODELS for m in models):
                self.problem(f"'models' must be a list of {models_text}", "expect", i, "models", models)
                models = []
            if not isinstance(entry.get("metric"), str):
                self.problem("[[expect]] needs 'metric', a key path of summary.json", "expect", i, "metric")
            else:
                out.append(Expectation(entry["metric"], str(change), bounds[0], bounds[1], tuple(models),
                                       self.where("expect", i, "metric")))
        return out

    def sites(self) -> list:
        sites = self.raw.get("sites", [self.ds.root_vessel()])  # by default the tree's root (Table 1's asc_aorta)
        site_choices = self.vessels + list(self.ds.blocks)
        if not isinstance(sites, list) or not sites:
            self.problem('\'sites\' must be a list of names, e.g. sites = ["asc_aorta"]', None, 0, "sites", sites)
            sites = []
        if len(sites) > len(site_choices):  # each site at most once: no more than the model has
            self.problem("more sites than the model has, each at most once", None, 0, "sites", len(sites),
                         allowed=f"≤ {len(site_choices)} sites, each at most once")
            return []
        root = self.ds.root_vessel()  # abbreviations (Ao, LV, RA) as a comparison's sites take them (model/sites.py)
        sites = [model_sites.resolve(s, site_choices, root) for s in sites]
        for s in sites:
            if s not in site_choices:
                self.problem(f"unknown site{suggest(str(s), site_choices)}{model_sites.note(s, root)}", None, 0,
                             "sites", s)
        repeat = first_repeat(sites)
        if repeat is not None:
            self.problem(f"site '{repeat[0]}' given twice (at position {repeat[1]}; first at position {repeat[2]})",
                         None, 0, "sites", repeat[0], allowed="each site at most once")
        return list(sites)


def from_dict(raw: dict, text: str, file: str, ds: DataSet) -> Scenario:
    """Validate a parsed scenario (``text``: its source, for line numbers): every check of ``_Reader``
    in file order, one InputError with all their problems."""
    r = _Reader(raw, text, file, ds)
    r.keys()
    m, n = r.model_choices()
    r.area_changes()
    r.factors()
    r.heart_and_valves()
    expectations = r.expectations()
    sites = r.sites()
    if r.problems:
        raise InputError(r.problems)
    return Scenario(raw["name"], str(raw.get("note", "")), file, raw,
                    {k: (int(n or 1) if k == "compartments" else m[k]) for k in ("convention", "valve_set", "compartments")
                     if k in m}, sites, expectations)


def base_model(model: Model, sc: Scenario) -> Model:
    """The base of a comparison: ``model`` with the scenario's [model] choices (those it makes)."""
    return model.with_options(**sc.choices) if sc.choices else model


def apply(model: Model, sc: Scenario) -> Model:
    """The model with the scenario's changes, in a fixed order: areas, stiffening,
    resistances, heart rate, valves."""
    raw, m = sc.raw, model
    for e in _entries(raw, "stenosis"):
        m = m.with_stenosis(e["vessel"], e["area_reduction_percent"], e.get("length_fraction", 1.0))
    for e in _entries(raw, "aneurysm"):
        m = m.with_aneurysm(e["vessel"], e["area_increase_percent"], e.get("length_fraction", 1.0))
    for e in _entries(raw, "stiffening"):
        m = m.with_stiffening(e["factor"], e.get("vessels") or None)
    for e in _entries(raw, "peripheral_resistance"):
        m = m.with_peripheral_resistance(e["factor"], e.get("beds") or None)
    for e in _entries(raw, "heart_rate"):
        m = m.with_heart_rate(e["hz"])
    for e in _entries(raw, "valve_stenosis"):
        m = m.with_valve_stenosis(e["valve"], e["resistance_pa_s_per_ml"])
    for e in _entries(raw, "valve_regurgitation"):
        m = m.with_valve_regurgitation(e["valve"], e["leak_resistance_pa_s_per_ml"])
    return m


def metric(summary: dict, path: str) -> float:
    """A value of summary.json by its key path, e.g. ``vessels.r_femoral.mean_mmhg``."""
    node = summary
    for part in path.split("."):
        node = node[part]
    return float(node)


def check_expectations(sc: Scenario, base: dict, changed: dict) -> list[tuple[Expectation, float, float, bool]]:
    """(expectation, base value, scenario value, met) for each [[expect]] of the base's model."""
    out = []
    for e in sc.expectations:
        if base.get("model", DEFAULT.name) not in e.models:
            continue
        try:
            b, s = metric(base, e.metric), metric(changed, e.metric)
        except (KeyError, TypeError, ValueError):
            raise InputError([Problem(sc.path, "[[expect]] 'metric' is no number of summary.json", column="metric",
                                      value=e.metric, allowed="a key path to a number, e.g. vessels.r_femoral.mean_mmhg")]
                             ) from None
        rel = (s - b) / abs(b) * 100 if b else math.inf
        ok = (s > b) if e.change == "increase" else (s < b)
        if e.at_least_percent is not None:
            ok = ok and abs(rel) >= e.at_least_percent
        if e.at_most_percent is not None:
            ok = ok and abs(rel) <= e.at_most_percent
        out.append((e, b, s, ok))
    return out
