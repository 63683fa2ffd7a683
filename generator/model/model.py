"""``Model``: data plus circuit options, checked once when made, then passed down unchanged.

A model is immutable all the way down (its data's mappings read-only, ``io.frozen``). Every
change (a stiffer aorta, a stenosis, a faster heart) is a method that returns a new, checked model
and records the change in ``changes``:

    model = Model.default()                                   # data/, paper convention
    stiff = model.with_vessel("thoracic_aorta", youngs_modulus_mpa=0.8).with_heart_rate(1.5)

Names are checked against the data (an unknown vessel raises ``InputError`` with the
closest name); values against the ranges of ``CHANGE_RANGES`` (shared with the TOML
scenarios of ``generator.model.scenario``). Everything is SI inside; the method
arguments carry their unit in their name.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping

from generator import resources
from generator.errors import InputError, Problem, suggest
from generator.io.frozen import FrozenDict, frozen
from generator.io.ranges import Range
from generator.io.numbers import NotANumber, real_number, shown
from generator.model import checks, data, describe, heart, provenance, units, variants
from generator.model.data import VALVES, Block, DataSet, Vessel
from generator.model.options import DEFAULT_VALVE_SET, Options

# the value of each change (``io.ranges.Range``: the one representation of a range)
CHANGE_RANGES: dict[str, Range] = FrozenDict({
    "area_reduction_percent": Range(0.0, 100.0, True, False, "%"),
    "area_increase_percent": Range(0.0, 1000.0, False, True, "%"),
    "length_fraction": Range(1e-3, 1.0, True, True),
    "factor": Range(0.1, 10.0, True, True),
    "hz": variants.HEART_RATE_HZ,  # model.csv's heart_rate too (Variant.parameters)
    "resistance_pa_s_per_ml": Range(0.01, 1e4, True, True, "Pa s/ml"),  # below that the valve is no stenosis at all
    "leak_resistance_pa_s_per_ml": Range(1.0, 1e6, True, True, "Pa s/ml"),  # a leak of 1 Pa s/ml is a missing valve
})
# Vessel properties a user may set (with_vessel): the vessel table's columns and their SI factor.
VESSEL_PROPERTIES = FrozenDict({"area_cm2": units.M2_PER_CM2, "length_cm": units.M_PER_CM, "thickness_cm": units.M_PER_CM,
                                "radius_cm": units.M_PER_CM, "youngs_modulus_mpa": units.PA_PER_MPA})
_VESSEL_FIELDS = {"area_cm2": "area_m2", "length_cm": "length_m", "thickness_cm": "thickness_m",
                  "radius_cm": "radius_m", "youngs_modulus_mpa": "modulus_pa"}
MODELS = variants.MODELS
BLOCK_PROPERTIES = ("r_pa_s_per_ml", "l_pa_s2_per_ml", "c_ml_per_pa")
def check_range(what: str, key: str, value: object, file: str = "model change") -> float:
    """``value`` as a float within CHANGE_RANGES[key], or an InputError naming it (``checks.in_range``)."""
    return checks.in_range(what, key, value, CHANGE_RANGES[key], file)


@dataclass(frozen=True)
class Model:
    """A checked, immutable model: the data set, the circuit options and the valve changes.

    ``valve_series_r`` / ``valve_leak_r``: (valve, resistance in Pa s/m^3) of an added series
    resistance (valve stenosis) or a leak across the valve (regurgitation)."""

    data: DataSet
    options: Options = Options()
    valve_series_r: tuple[tuple[str, float], ...] = ()
    valve_leak_r: tuple[tuple[str, float], ...] = ()
    changes: tuple[str, ...] = ()
    loaded: DataSet | None = None  # the data as loaded, before any change (None: ``data`` itself)

    __repr__ = describe.model_repr  # one line (model.describe); the dataclass's own was 39 795 characters
    _repr_html_ = describe.model_html  # a notebook's view: variant, convention, size, heart rate, changes
    label = property(describe.label, doc="The model in a few words (a legend's label): variant and changes.")
    convention_note = property(describe.convention_note, doc="'' unless the convention is not the one the data "
                               "folder's convention.csv names: then what that does to the inductances.")

    @property
    def reference(self) -> DataSet:
        """The data as loaded, before any change (heart-rate changes start from its beats)."""
        return self.loaded if self.loaded is not None else self.data

    def __post_init__(self) -> None:
        if not isinstance(self.data, DataSet):  # hs.Model("physiological") raised AttributeError: 'str' ... 'kind'
            hint = f"({str(self.data)!r})" if str(self.data) in variants.NAMED else f"(name), name: {', '.join(variants.NAMED)}"
            raise InputError([Problem("model", "Model(...) takes a data set (Model.load(folder), Model.default()); for a "
                                      f"named model: Model.of_identity{hint}", value=shown(self.data), allowed="a DataSet")])
        for name in ("valve_series_r", "valve_leak_r", "changes"):  # sequences given as lists: tuples
            if not isinstance(getattr(self, name), tuple):
                object.__setattr__(self, name, frozen(tuple(getattr(self, name))))
        problems: list[Problem] = []
        problems += self.variant.convention_problems(self.options.convention)
        names = self.vessel_names
        for vessel, _ in self.options.compartments_for:
            if vessel not in names:
                problems.append(Problem("option --compartments-for", f"unknown vessel{suggest(vessel, names)}",
                                        value=vessel, allowed="a vessel of the topology"))
        sets = self.data.valve_sets
        if self.options.valve_set not in sets:
            problems.append(Problem("option --valve-set",
                                    f"unknown valve set{suggest(self.options.valve_set, sets)}",
                                    value=self.options.valve_set, allowed=", ".join(sorted(sets))))
        for valve, _ in self.valve_series_r + self.valve_leak_r:
            if valve not in VALVES:
                problems.append(Problem("model change", f"unknown valve{suggest(valve, VALVES)}", value=valve,
                                        allowed=", ".join(VALVES)))
        if problems:
            raise InputError(problems)

    # --- making a model ------------------------------------------------------------

    @classmethod
    def load(cls, data_dir: Path | str = resources.DATA_DIR, *, overlay: Path | str | None = None,
             vessels: Path | str | None = None,
             topology: Path | str | None = None, convention: str | None = None,
             valve_set: str = DEFAULT_VALVE_SET, compartments: int = 1,
             compartments_for: Mapping[str, int] | Iterable[tuple[str, int]] = (),
             variant: variants.Variant | None = None) -> "Model":
        """The model of a data folder (every file checked; one InputError lists all problems); ``variant``
        None: the one its overlay makes (``variants.of_overlay``); ``convention`` None: the folder's
        (its convention.csv) where the variant allows it, else the variant's (``DataSet.default_convention``)."""
        pairs = tuple(compartments_for.items()) if isinstance(compartments_for, Mapping) else tuple(compartments_for)
        loaded = data.load(data_dir, overlay=overlay, vessels=vessels, topology=topology, variant=variant)
        options = Options(convention or loaded.default_convention, compartments, pairs, valve_set)
        return cls(loaded, options)

    @classmethod
    def default(cls, **options) -> "Model":
        """The default model: the shipped data (Table 1 and its reconstruction), paper convention."""
        return cls.load(resources.DATA_DIR, **options)

    @classmethod
    def physiological(cls, **options) -> "Model":
        """The physiological model: Table 1's vessels in the consistent convention, a three-element
        Windkessel per bed, time-varying elastance ventricles (data/physiological/, docs/physiology.md)."""
        return cls.of_variant(variants.PHYSIOLOGICAL, **options)

    @classmethod
    def of_variant(cls, variant: variants.Variant, data_dir: Path | str = resources.DATA_DIR, **options) -> "Model":
        """The model of ``variant`` from ``data_dir`` and its overlay, in the folder's convention (its
        convention.csv) where the variant allows it, else the variant's own, unless ``convention`` is given."""
        return cls.load(data_dir, overlay=variant.overlay_dir(data_dir), variant=variant, **options)

    @classmethod
    def named(cls, name: str, **options) -> "Model":
        """A variant by its name (``variants.MODELS``: ``paper``, the default, or ``physiological``)."""
        return cls.of_variant(variants.named(name), **options)

    @classmethod
    def of_identity(cls, identity: str) -> "Model":
        """A named model by its identity (``variants.NAMED``: ``paper``, ``consistent``, ``physiological``):
        the model of a committed netlist and a stored periodic state."""
        if identity not in variants.NAMED:
            raise InputError([Problem("named model", f"unknown named model{suggest(str(identity), variants.NAMED)}",
                                      value=str(identity), allowed=", ".join(variants.NAMED))])
        variant, convention = variants.NAMED[identity]
        return cls.of_variant(variant, convention=convention)

    def with_options(self, **changes) -> "Model":
        """The same model with other circuit options (convention, compartments, compartments_for, valve_set)."""
        if "compartments_for" in changes and isinstance(changes["compartments_for"], Mapping):
            changes["compartments_for"] = tuple(changes["compartments_for"].items())
        unknown = [k for k in changes if k not in {f.name for f in dataclasses.fields(Options)}]
        if unknown:
            fields = [f.name for f in dataclasses.fields(Options)]
            raise InputError([Problem("model options", f"unknown option{suggest(unknown[0], fields)}", value=unknown[0],
                                      allowed=", ".join(fields))])
        return dataclasses.replace(self, options=dataclasses.replace(self.options, **changes))

    # --- what it holds -----------------------------------------------------------------

    @property
    def variant(self) -> variants.Variant:
        """What the model is made of (``variants.PAPER`` or ``variants.PHYSIOLOGICAL``): the data decide."""
        return self.data.variant

    @property
    def identity(self) -> str:
        """The name of its committed netlist, stored periodic state and default step (``Variant.identity``)."""
        return self.variant.identity(self.options.convention)

    def fingerprint(self, **run) -> dict:
        """What made a result of this model (``generator.model.provenance``): its data files by content
        hash, its content and changes, its options, the code; ``run``: how it is simulated or studied."""
        return provenance.fingerprint(self, **run)

    @property
    def default_steps_per_beat(self) -> int:
        return self.variant.default_steps_per_beat(self.options.convention)

    @property
    def convention(self) -> str:
        return self.options.convention

    @property
    def heart_rate_hz(self) -> float:
        return self.data.parameters["heart_rate"].value

    @property
    def period_s(self) -> float:
        return 1.0 / self.heart_rate_hz

    @property
    def vessel_names(self) -> list[str]:
        return [v.name for v in self.data.vessels]

    @property
    def terminal_vessels(self) -> list[str]:
        return self.data.terminal_vessels()

    @property
    def root_vessel(self) -> str:
        """The tree's root, its one vessel without a parent (Table 1's ``asc_aorta``): the default site."""
        return self.data.root_vessel()

    def vessel(self, name: str) -> Vessel:
        """The vessel called ``name``; an InputError with the closest name otherwise."""
        try:
            return self.data.vessel(name)
        except (KeyError, TypeError):  # TypeError: an unhashable name
            pass
        raise InputError([Problem("model", f"unknown vessel{suggest(shown(name), self.vessel_names)}",
                                  value=shown(name), allowed="a vessel of the topology")])

    def block(self, name: str) -> Block:
        return self.data.blocks[checks.name_in("block", name, self.data.blocks, "model")]

    # --- changes -----------------------------------------------------------------------

    def _changed(self, note: str, **data_changes) -> "Model":
        return dataclasses.replace(self, data=dataclasses.replace(self.data, **data_changes),
                                   changes=self.changes + (note,), loaded=self.reference)

    def _with_vessels(self, new: dict[str, Vessel], note: str) -> "Model":
        return self._changed(note, vessels=tuple(new.get(v.name, v) for v in self.data.vessels))

    def with_vessel(self, name: str, **properties: float) -> "Model":
        """A vessel with other wall or geometry values, in the vessel table's units: ``area_cm2``,
        ``length_cm``, ``thickness_cm``, ``radius_cm``, ``youngs_modulus_mpa``. The radius follows
        a new area (and the area a new radius), as formula (3) assumes a round vessel. A tapered
        vessel (the physiological model's geometry.csv) keeps its taper: the new area is its inlet's,
        and its outlet's scales with it."""
        v = self.vessel(name)
        if not properties:
            raise InputError([Problem("model change", f"vessel {name}: no property given",
                                      allowed=", ".join(VESSEL_PROPERTIES))])
        unknown = [k for k in properties if k not in VESSEL_PROPERTIES]
        if unknown:
            raise InputError([Problem("model change", f"unknown vessel property{suggest(k, VESSEL_PROPERTIES)}",
                                      value=k, allowed=", ".join(VESSEL_PROPERTIES)) for k in unknown])
        columns = {c.name: c for c in data.VESSEL_COLUMNS}
        si = {}
        given = {}
        for k, x in properties.items():  # the vessel table's own plausible ranges
            given[k] = checks.positive(f"vessel {name}", k, x, columns[k].unit)
            checks.in_column(f"vessel {name}", k, given[k], columns[k])
            si[_VESSEL_FIELDS[k]] = given[k] * VESSEL_PROPERTIES[k]
        if "area_m2" in si and "radius_m" not in si:
            si["radius_m"] = math.sqrt(si["area_m2"] / math.pi)
        elif "radius_m" in si and "area_m2" not in si:
            si["area_m2"] = math.pi * si["radius_m"] ** 2
        elif "radius_m" in si:
            expected = math.sqrt(si["area_m2"] / math.pi)
            if abs(si["radius_m"] - expected) > data.RADIUS_TOLERANCE * expected:
                raise InputError([Problem("model change", f"vessel {name}: radius inconsistent with the area",
                                          value=f"{given['radius_cm']:g}", unit="cm",
                                          allowed=f"sqrt(area_cm2/pi) = {expected * 100:.6g} cm within 1%")])
        props = dataclasses.replace(v.properties, **si)
        note = f"vessel {name}: " + ", ".join(f"{k} = {x:g}" for k, x in given.items())
        return self._with_vessels({name: dataclasses.replace(v, properties=props)}, note)

    def _with_area_change(self, vessel: str, factor: float, length_fraction: object, note: str) -> "Model":
        v = self.vessel(vessel)
        f = check_range(f"vessel {vessel}", "length_fraction", length_fraction)
        note = note.format(length_fraction=f)
        segments = ((f, factor),) if f >= 1.0 else ((1 - f, 1.0), (f, factor))
        return self._with_vessels({vessel: dataclasses.replace(v, segments=segments)}, note)

    def with_stenosis(self, vessel: str, area_reduction_percent: float, length_fraction: float = 1.0) -> "Model":
        """Narrow ``length_fraction`` of a vessel by ``area_reduction_percent`` of its area (an
        occlusion up to 99.9 %): R, L, C from formulas (1)-(3) over the narrowed part."""
        self.vessel(vessel)
        x = check_range(f"stenosis of {vessel}", "area_reduction_percent", area_reduction_percent)
        if 0 < x < 1:  # 0.7 meant as 70 % narrowed nothing a model shows, without a word (issue 22)
            raise InputError([Problem("model change", f"stenosis of {vessel}: 'area_reduction_percent' is a percent of the "
                                      f"area, and below 1 % narrows it by nothing a model shows (did you mean {x * 100:g} %?)",
                                      value=shown(area_reduction_percent), unit="%", allowed="0 (none), or at least 1 and below 100 %")])
        return self._with_area_change(vessel, 1 - x / 100, length_fraction,
                                      f"stenosis of {vessel}: {x:g} % of the area over {{length_fraction:g}} of its length")

    def with_aneurysm(self, vessel: str, area_increase_percent: float, length_fraction: float = 1.0) -> "Model":
        """Widen ``length_fraction`` of a vessel by ``area_increase_percent`` of its area."""
        self.vessel(vessel)
        x = check_range(f"aneurysm of {vessel}", "area_increase_percent", area_increase_percent)
        return self._with_area_change(vessel, 1 + x / 100, length_fraction,
                                      f"aneurysm of {vessel}: +{x:g} % of the area over {{length_fraction:g}} of its length")

    def with_stiffening(self, factor: float, vessels: Iterable[str] | None = None) -> "Model":
        """Young's modulus x ``factor`` in the named vessels (default: every vessel)."""
        f = check_range("stiffening", "factor", factor)
        names = checks.names_in("vessel", vessels, self.vessel_names) if vessels is not None else self.vessel_names
        if not names:
            raise InputError([Problem("model change", "stiffening: an empty list of vessels",
                                      allowed="at least one vessel (or none given: every vessel)")])
        new = {}
        for name in names:
            v = self.vessel(name)
            new[name] = dataclasses.replace(v, properties=dataclasses.replace(
                v.properties, modulus_pa=v.properties.modulus_pa * f))
        return self._with_vessels(new, f"stiffening x {f:g} of " + (", ".join(names) if vessels is not None else "every vessel"))

    def with_peripheral_resistance(self, factor: float, beds: Iterable[str] | None = None) -> "Model":
        """Resistance x ``factor``: of the arteriole block (default) or of the named terminal vessels."""
        f = check_range("peripheral resistance", "factor", factor)
        if beds is not None:
            beds = checks.names_in("vessel", beds, self.vessel_names)
        if self.variant.vessel_beds:
            return self._with_bed_resistance(f, beds)
        if beds is None:
            b = self.block("arterioles")
            blocks = dict(self.data.blocks)
            blocks["arterioles"] = dataclasses.replace(b, r_pa_s_per_m3=b.r_pa_s_per_m3 * f)
            return self._changed(f"arteriole resistance x {f:g}", blocks=blocks)
        new, terminals = {}, self.terminal_vessels
        for name in beds:
            v = self.vessel(name)
            if not self.data.is_terminal(name):
                raise InputError([Problem("model change", f"not a terminal vessel (bed){suggest(name, terminals)}",
                                          value=name, allowed=", ".join(terminals))])
            new[name] = dataclasses.replace(v, r_factor=v.r_factor * f)
        return self._with_vessels(new, f"bed resistance x {f:g} of {', '.join(new)}")

    def _with_bed_resistance(self, f: float, vessels: Iterable[str] | None) -> "Model":
        names = None if vessels is None else list(vessels)
        for name in names or []:
            self.vessel(name)
            if not self.data.beds_at(name):
                raise InputError([Problem("model change", "no bed at this vessel", value=name,
                                          allowed=", ".join(sorted({b.attach_to for b in self.data.beds})))])
        beds = tuple(dataclasses.replace(b, r1_pa_s_per_m3=b.r1_pa_s_per_m3 * f, r2_pa_s_per_m3=b.r2_pa_s_per_m3 * f)
                     if names is None or b.attach_to in names else b for b in self.data.beds)
        return self._changed(f"bed resistance x {f:g} of " + (", ".join(names) if names else "every bed"), beds=beds)

    def with_heart_rate(self, hz: float) -> "Model":
        """Another heart rate; both ventricle beats rescaled in time by Bazett's rule
        (``generator.model.heart``)."""
        try:
            new = check_range("heart rate", "hz", hz)
        except InputError as exc:  # 72 Hz: a rate in beats per minute, said so
            try:  # only a value that is a number (the API's rule) can look like one in other units
                per_s = real_number(hz) / 60
            except NotANumber:
                per_s = math.nan
            if not CHANGE_RANGES["hz"].contains(per_s):
                raise exc from None
            p = exc.problems[0]
            raise InputError([dataclasses.replace(p, allowed=f"{p.allowed} (the rate is in Hz: {shown(hz)} looks like "
                                                             f"beats per minute, {per_s:.4g} Hz)")]) from None
        old = self.heart_rate_hz
        # always from the data's own beat at its own rate: two changes give what one gives
        ref = self.reference
        params = dict(self.data.parameters)
        params["heart_rate"] = dataclasses.replace(params["heart_rate"], value=float(new), source="changed in the model")
        beats = {c: heart.at_heart_rate(b, ref.parameters["heart_rate"].value, new) for c, b in ref.beats.items()}
        elastance = {c: heart.elastance_at_heart_rate(e, ref.parameters["heart_rate"].value, new)
                     for c, e in ref.elastance.items()}
        capped = [c for c, b in beats.items() if heart.systole_fraction(b) >= heart.MAX_SYSTOLE_FRACTION - 1e-9]
        note = f"heart rate {new:g} Hz (was {old:g})" + (
            f"; systole capped at {heart.MAX_SYSTOLE_FRACTION:g} of the beat" if capped else "")
        return self._changed(note, parameters=params, beats=beats, elastance=elastance)

    def with_contractility(self, factor: float, chamber: str = "left") -> "Model":
        """End-systolic elastance Ees x ``factor`` of an elastance ventricle (``left`` or ``right``;
        the physiological model: the paper model's ventricles are pressure sources)."""
        f = check_range("contractility", "factor", factor)
        if not self.variant.elastance_ventricles:
            raise InputError([Problem("model change", "contractility needs elastance ventricles: the paper model's "
                                      "ventricles are pressure sources", value=self.variant.name,
                                      allowed="the physiological model (Model.physiological())")])
        checks.name_in("ventricle", chamber, self.data.elastance)
        el = dict(self.data.elastance)
        el[chamber] = dataclasses.replace(el[chamber], ees_pa_per_m3=el[chamber].ees_pa_per_m3 * f)
        return self._changed(f"{chamber} ventricular contractility (Ees) x {f:g}", elastance=el)

    def with_stressed_volume(self, ml: float) -> "Model":
        """Another stressed (stored) blood volume of the closed loop, ml."""
        r = data.MODEL_PARAMETERS["stressed_volume"]
        v = checks.positive("stressed volume", "ml", ml, "ml")
        if not r.contains(v):
            raise InputError([Problem("model change", "stressed volume out of range", value=shown(ml), unit="ml",
                                      allowed=r.text())])
        params = dict(self.data.parameters)
        params["stressed_volume"] = dataclasses.replace(params["stressed_volume"], value=v, source="changed in the model")
        return self._changed(f"stressed volume {v:g} ml", parameters=params)

    def with_block(self, name: str, **properties: float) -> "Model":
        """A periphery, lung or heart block with other values: ``r_pa_s_per_ml``,
        ``l_pa_s2_per_ml`` (0 allowed), ``c_ml_per_pa``."""
        b = self.block(name)
        unknown = [k for k in properties if k not in BLOCK_PROPERTIES]
        if unknown:
            raise InputError([Problem("model change", f"unknown block property{suggest(k, BLOCK_PROPERTIES)}",
                                      value=k, allowed=", ".join(BLOCK_PROPERTIES)) for k in unknown])
        columns = {c.name: c for c in data.BLOCK_COLUMNS}
        given = {k: checks.in_column(f"block {name}", k, x, columns[k])  # the block table's own plausible ranges
                 for k, x in properties.items()}
        self._check_block_columns_used(name, given)
        problem = data.group_compliance_problem(name, b.group, float(given.get(
            "c_ml_per_pa", units.compliance_si_to_ml_per_pa(b.c_m3_per_pa))))
        if problem:
            raise InputError([problem])
        si = {}
        if "r_pa_s_per_ml" in given:
            si["r_pa_s_per_m3"] = units.resistance_pa_s_per_ml_to_si(
                checks.positive(f"block {name}", "r_pa_s_per_ml", given["r_pa_s_per_ml"], "Pa s/ml"))
        if "c_ml_per_pa" in given:
            si["c_m3_per_pa"] = units.compliance_ml_per_pa_to_si(
                checks.positive(f"block {name}", "c_ml_per_pa", given["c_ml_per_pa"], "ml/Pa"))
        if "l_pa_s2_per_ml" in given:
            si["l_pa_s2_per_m3"] = units.inertance_pa_s2_per_ml_to_si(given["l_pa_s2_per_ml"])
        blocks = dict(self.data.blocks)
        blocks[name] = dataclasses.replace(b, **si)
        return self._changed(f"block {name}: " + ", ".join(f"{k} = {x:g}" for k, x in given.items()), blocks=blocks)

    def _check_block_columns_used(self, name: str, properties: Iterable[str]) -> None:
        """Refuse a block property the deck does not use (it would be a recorded change that changes nothing)."""
        used = self.variant.block_columns_used(name)
        unused = [k for k in properties if k not in used]
        if unused:
            raise InputError([Problem("model change", f"block {name} has no {variants.BLOCK_ELEMENT[k]} element in "
                                      f"the {self.variant.name} model's circuit: '{k}' would change nothing", value=k,
                                      allowed=", ".join(used) or "nothing of this block") for k in unused])

    def _with_valve(self, field: str, valve: str, key: str, value: object, note: str) -> "Model":
        checks.name_in("valve", valve, VALVES)
        x = check_range(f"{valve} valve", key, value)
        note = note.format(x)
        r = units.resistance_pa_s_per_ml_to_si(x)
        pairs = tuple((v, x) for v, x in getattr(self, field) if v != valve) + ((valve, r),)
        return dataclasses.replace(self, **{field: tuple(sorted(pairs))}, changes=self.changes + (note,),
                                   loaded=self.reference)

    def with_valve_stenosis(self, valve: str, resistance_pa_s_per_ml: float) -> "Model":
        """An added series resistance at a valve."""
        return self._with_valve("valve_series_r", valve, "resistance_pa_s_per_ml", resistance_pa_s_per_ml,
                                f"{valve} valve stenosis: + {{:g}} Pa s/ml")

    def with_valve_regurgitation(self, valve: str, leak_resistance_pa_s_per_ml: float) -> "Model":
        """A leak of ``leak_resistance_pa_s_per_ml`` across a valve."""
        return self._with_valve("valve_leak_r", valve, "leak_resistance_pa_s_per_ml", leak_resistance_pa_s_per_ml,
                                f"{valve} valve regurgitation: leak of {{:g}} Pa s/ml")

    def with_parameter(self, path: str, value: float) -> "Model":
        """One number changed by its path (sweeps, cohorts): the one grammar of ``model.parameter_paths``
        (``heart_rate_hz``, ``vessel.<vessel>.<property>``, ``stenosis.<vessel>.area_reduction_percent``, ...)."""
        from generator.model import parameter_paths

        return parameter_paths.apply(self, path, value)

    def check_parameter_path(self, path: str) -> None:
        """Refuse a path of ``with_parameter`` whose form or names are wrong (before a sweep runs); its values
        are checked point by point."""
        from generator.model import parameter_paths

        parameter_paths.check(self, path)

    def valve_series_r_of(self, valve: str) -> float | None:
        return dict(self.valve_series_r).get(valve)

    def valve_leak_r_of(self, valve: str) -> float | None:
        return dict(self.valve_leak_r).get(valve)
