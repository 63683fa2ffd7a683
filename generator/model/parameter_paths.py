"""The one grammar of parameter paths: what a sweep (``hs.sweep``, ``hemospice sweep --parameter``), a
cohort or a sensitivity study (``path = "..."``) and ``Model.with_parameter`` set, by name.

    heart_rate_hz                                        the heart rate (Hz)
    stressed_volume_ml                                   the stressed blood volume (ml)
    stiffening_factor                                    every vessel's Young's modulus x factor
    stiffening_factor[<vessel>,...]                      the named vessels' moduli x factor
    peripheral_resistance_factor                         the arteriole block's (or every bed's) resistance x factor
    peripheral_resistance_factor[<bed>,...]              the named beds' resistance x factor
    contractility_factor                                 the left ventricle's Ees x factor (elastance ventricles)
    vessel.<vessel>.<property>                           a column of the vessel table (area_cm2, youngs_modulus_mpa, ...)
    block.<block>.<property>                             r_pa_s_per_ml, l_pa_s2_per_ml, c_ml_per_pa of a block
    stenosis.<vessel>.area_reduction_percent             a stenosis of the vessel (%, of its area)
    aneurysm.<vessel>.area_increase_percent              an aneurysm of the vessel (%, of its area)
    valve_stenosis.<valve>.resistance_pa_s_per_ml        a series resistance at a valve
    valve_regurgitation.<valve>.leak_resistance_pa_s_per_ml   a leak across a valve
    stenosis.<vessel>.length_fraction, aneurysm.<vessel>.length_fraction
                                                         the narrowed (widened) part of a scenario's own
                                                         [[stenosis]] ([[aneurysm]]): in a scenario sweep only

A change is named by what it changes (``stenosis.r_int_carotid.area_reduction_percent``), never by its
position in a scenario file: ``stenosis.0.area_reduction_percent`` (the command line's form before issue
22) is refused with the named path it meant (``model.scenario_paths``), and so are ``heart_rate.hz``,
``stiffening.factor`` and ``peripheral_resistance.factor`` (with the flat name). On a scenario
(``hemospice sweep SCENARIO``) a path that names a number of the scenario's own changes sets it; any
other path is applied on top of the scenario's changes.
"""

from __future__ import annotations

from dataclasses import dataclass

from generator.errors import InputError, Problem, suggest
from generator.io.numbers import shown
from generator.model.data import VALVES

MODEL_WIDE = ("heart_rate_hz", "stressed_volume_ml", "stiffening_factor", "peripheral_resistance_factor",
              "contractility_factor")
NAMED_FACTORS = ("stiffening_factor", "peripheral_resistance_factor")  # take [name,...]
# <change>.<name>.<key>: the change, what it names (a vessel, block or valve), its keys
NAMED = {
    "vessel": ("vessel", None),  # None: the vessel table's columns (model.VESSEL_PROPERTIES)
    "block": ("block", None),  # model.BLOCK_PROPERTIES
    "stenosis": ("vessel", ("area_reduction_percent", "length_fraction")),
    "aneurysm": ("vessel", ("area_increase_percent", "length_fraction")),
    "valve_stenosis": ("valve", ("resistance_pa_s_per_ml",)),
    "valve_regurgitation": ("valve", ("leak_resistance_pa_s_per_ml",)),
}
SCENARIO_ONLY_KEYS = ("length_fraction",)  # set on a scenario's own entry (its percent is the entry's)
FORMS = (*MODEL_WIDE, "stiffening_factor[<vessel>,...]", "peripheral_resistance_factor[<bed>,...]",
         "vessel.<vessel>.<property>", "block.<block>.<property>", "stenosis.<vessel>.area_reduction_percent",
         "aneurysm.<vessel>.area_increase_percent", "valve_stenosis.<valve>.resistance_pa_s_per_ml",
         "valve_regurgitation.<valve>.leak_resistance_pa_s_per_ml")
RENAMED = {"heart_rate.hz": "heart_rate_hz", "stiffening.factor": "stiffening_factor",
           "peripheral_resistance.factor": "peripheral_resistance_factor"}  # a scenario's [table].key, before


@dataclass(frozen=True)
class Parsed:
    """A path read: its form (a MODEL_WIDE name or a NAMED change), the name and key of a NAMED one, the
    names in brackets of a NAMED_FACTORS one (None: none given)."""

    form: str
    name: str | None = None
    key: str | None = None
    names: tuple[str, ...] | None = None


def refused(path: object, why: str, close: str = "") -> InputError:
    return InputError([Problem("model parameter", f"{why}{close}", value=shown(path), allowed=", ".join(FORMS))])


def parse(path: object) -> Parsed:
    """The one reading of a path (FORMS); its names are not checked here (``check`` does)."""
    if not isinstance(path, str):
        raise refused(path, "unknown parameter path")
    text = path.strip()
    if text in RENAMED:
        raise refused(path, "a parameter is named by its flat name", f" (did you mean '{RENAMED[text]}'?)")
    if text.endswith("]") and "[" in text:
        base, _, inside = text[:-1].partition("[")
        if base.strip() in NAMED_FACTORS:
            return Parsed(base.strip(), names=tuple(n.strip() for n in inside.split(",")))
    if text in MODEL_WIDE:
        return Parsed(text)
    parts = text.split(".")
    if len(parts) == 3 and parts[0] in NAMED:
        change, (_, keys), (name, key) = parts[0], NAMED[parts[0]], parts[1:]
        if name.strip().lstrip("+-").isdigit():  # stenosis.0.area_reduction_percent: a position, not a name
            raise refused(path, f"a {change} is named by its {NAMED[change][0]}, not by a position in a scenario file",
                          f" (did you mean '{change}.<{NAMED[change][0]}>.{key}'?)")
        if keys is None or key in keys:
            return Parsed(change, name, key)
    raise refused(path, f"unknown parameter path{suggest(shown(path), FORMS)}")


def check(model, path: str, scenario_entry: bool = False) -> Parsed:
    """Refuse a path whose form or names are wrong for ``model`` (before a sweep or a cohort runs); its
    values are checked point by point. ``scenario_entry``: the path sets a scenario's own entry."""
    from generator.model.model import BLOCK_PROPERTIES, VESSEL_PROPERTIES

    p = parse(path)
    if p.form in ("vessel", "stenosis", "aneurysm"):
        model.vessel(p.name)
    if p.form == "vessel" and p.key not in VESSEL_PROPERTIES:
        raise InputError([Problem("model parameter", f"unknown vessel property{suggest(p.key, VESSEL_PROPERTIES)}",
                                  value=p.key, allowed=", ".join(VESSEL_PROPERTIES))])
    if p.form in ("valve_stenosis", "valve_regurgitation") and p.name not in VALVES:
        raise InputError([Problem("model parameter", f"unknown valve{suggest(p.name, VALVES)}", value=p.name,
                                  allowed=", ".join(VALVES))])
    if p.key in SCENARIO_ONLY_KEYS and not scenario_entry:
        raise InputError([Problem("model parameter", f"'{p.key}' is the narrowed (widened) part of a scenario's own "
                                  f"[[{p.form}]] of {p.name}: sweep it on a scenario that has one, or give "
                                  f"with_{p.form}(vessel, percent, {p.key})", value=shown(path))])
    if p.form == "block":
        model.block(p.name)
        if p.key not in BLOCK_PROPERTIES:
            raise InputError([Problem("model parameter", f"unknown block property{suggest(p.key, BLOCK_PROPERTIES)}",
                                      value=p.key, allowed=", ".join(BLOCK_PROPERTIES))])
        model._check_block_columns_used(p.name, [p.key])
    return p


def apply(model, path: str, value: float):
    """``model`` with the number at ``path`` set to ``value`` (each form by its ``Model.with_*`` method)."""
    p = check(model, path)
    one = {"heart_rate_hz": model.with_heart_rate, "stressed_volume_ml": model.with_stressed_volume,
           "contractility_factor": model.with_contractility}
    if p.form in one:
        return one[p.form](value)
    if p.form == "stiffening_factor":
        return model.with_stiffening(value, p.names)
    if p.form == "peripheral_resistance_factor":
        return model.with_peripheral_resistance(value, p.names)
    if p.form == "vessel":
        return model.with_vessel(p.name, **{p.key: value})
    if p.form == "block":
        return model.with_block(p.name, **{p.key: value})
    return {"stenosis": model.with_stenosis, "aneurysm": model.with_aneurysm, "valve_stenosis": model.with_valve_stenosis,
            "valve_regurgitation": model.with_valve_regurgitation}[p.form](p.name, value)
