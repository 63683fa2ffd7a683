"""The shape of an svZeroDSolver configuration, before any block is read: a JSON object whose ``vessels``,
``boundary_conditions`` (and ``junctions``, ``valves``, ``chambers``, if any) are lists of objects, ``hemospice`` (if
any) an object; the values the imports read numbers in the ranges the deck needs (``NOT_NEGATIVE``, ``POSITIVE``,
the blocks' rules); time series of one time a value, ``t`` increasing; every name a file refers to in it, and no
name on two blocks. Shared by the deck import (``svzerod.load``) and the tree import (``svzerod_model``, which also
takes a dict)."""

from __future__ import annotations

import json

from generator.errors import Problem, suggest


LISTS = ("vessels", "boundary_conditions", "junctions", "valves", "chambers")  # the first two required


def problems(config, source: str) -> list[Problem]:
    """What ``svzerod.load`` checks of a file, for a dict given too, and every entry of its lists an object."""
    if not isinstance(config, dict):
        return [Problem(f"svZeroDSolver configuration {source}", "not a JSON object (a dict)",
                        value=type(config).__name__, allowed="a JSON object with 'vessels' and 'boundary_conditions' lists")]
    out = [Problem(f"svZeroDSolver configuration {source}", f"no list of {key}", value=type(config.get(key)).__name__,
                   allowed="a JSON object with 'vessels' and 'boundary_conditions' lists (and 'junctions', 'valves', "
                           "'chambers', if any)")
           for key in LISTS if not isinstance(config.get(key, []), list) or key not in config and key in LISTS[:2]]
    for key in LISTS:
        items = config.get(key, [])
        out += [Problem(f"svZeroDSolver configuration {source}, {key}[{i}]", "not a JSON object",
                        value=json.dumps(item)[:40], allowed="an object of svZeroDSolver's format")
                for i, item in enumerate(items if isinstance(items, list) else []) if not isinstance(item, dict)]
    out += _field_problems(config, source)
    meta = [] if isinstance(config.get("hemospice", {}), dict) else [Problem(
        f"svZeroDSolver configuration {source}, hemospice", "not a JSON object: the key is hemospice's own metadata "
        "(model, version, units, convention of an export)", value=json.dumps(config["hemospice"])[:40],
        allowed="an object (a hemospice export's), or no 'hemospice' key")]
    return (out + meta + _value_problems(config, source) + _block_value_problems(config, source)
            + _series_problems(config, source) + _reference_problems(config, source)
            + _duplicate_problems(config, source) + _name_problems(config, source))


# each entry's objects and texts, when given (an entry's "values": "x" or "vessel_name": 5 was an AttributeError)
FIELDS = {"vessels": (("zero_d_element_values", "boundary_conditions"), ("vessel_name", "zero_d_element_type")),
          "boundary_conditions": (("bc_values",), ("bc_name", "bc_type")),
          "junctions": (("junction_values",), ("junction_name", "junction_type")),
          "valves": (("params",), ("name", "type")), "chambers": (("values", "activation_function"), ("name", "type"))}


def _field_problems(config: dict, source: str) -> list[Problem]:
    """Each entry's objects (``bc_values``, ``params`` ...) objects, its names and types texts, a vessel's
    ``vessel_id`` a whole number, a chamber's activation type and a valve's blocks texts."""
    out = []
    for key, (objects, texts) in FIELDS.items():
        for i, item in _items(config, key):
            where = f"svZeroDSolver configuration {source}, {key}[{i}]"
            out += [Problem(where, f"'{k}' is not a JSON object", value=json.dumps(item[k])[:40],
                            allowed="an object of svZeroDSolver's format") for k in objects
                    if k in item and not isinstance(item[k], dict)]
            inner = [(k, item[k]) for k in texts if k in item]
            inner += [(f"activation_function.{k}", item["activation_function"][k]) for k in ("type",)
                      if key == "chambers" and isinstance(item.get("activation_function"), dict) and k in item["activation_function"]]
            inner += [(f"params.{k}", item["params"][k]) for k in ("upstream_block", "downstream_block")
                      if key == "valves" and isinstance(item.get("params"), dict) and k in item["params"]]
            out += [Problem(where, f"'{k}' is not a text", value=json.dumps(v)[:40], allowed="a name or type (a JSON string)")
                    for k, v in inner if not isinstance(v, str)]
            vid = item.get("vessel_id", 0)
            if key == "vessels" and not (_is_number(vid) and float(vid).is_integer()):
                out.append(Problem(where, "'vessel_id' is not a whole number", value=json.dumps(vid)[:40],
                                   allowed="a whole number (the id junctions name it by)"))
    return out


def _reference_problems(config: dict, source: str) -> list[Problem]:
    """Every vessel a junction names (by id, ``inlet_vessels``, or by name, ``inlet_blocks``) and every boundary
    condition a vessel names is in the file (a misspelt one was 'malformed ... KeyError')."""
    vessels = [v for v in config.get("vessels", []) if isinstance(v, dict)] if isinstance(config.get("vessels"), list) else []
    bcs = config.get("boundary_conditions") if isinstance(config.get("boundary_conditions"), list) else []
    ids = [v.get("vessel_id") for v in vessels]
    names = [str(v.get("vessel_name")) for v in vessels]
    names += [str(b.get("name")) for k in ("chambers", "valves") if isinstance(config.get(k), list)  # blocks joined by
              for b in config[k] if isinstance(b, dict)]  # name, as svZeroDSolver joins them (svzerod_loop)
    bc_names = [str(b.get("bc_name")) for b in bcs if isinstance(b, dict)]
    out = []
    junctions = config.get("junctions") if isinstance(config.get("junctions"), list) else []
    for i, j in enumerate(x for x in junctions if isinstance(x, dict)):
        for key, known in (("inlet_vessels", ids), ("outlet_vessels", ids), ("inlet_blocks", names), ("outlet_blocks", names)):
            given = j.get(key, [])
            out += [Problem(f"svZeroDSolver configuration {source}, junctions[{i}] ({j.get('junction_name')}), {key}",
                            f"no {'vessel' if key.endswith('vessels') else 'vessel, chamber or valve'} of the file "
                            f"{'has the id' if key.endswith('vessels') else 'is named'} "
                            f"{x!r}{suggest(str(x), names) if key.endswith('blocks') else ''}", value=json.dumps(x)[:40],
                            allowed="a vessel's vessel_id" if key.endswith("vessels") else "a vessel's vessel_name or a block's name")
                    for x in (given if isinstance(given, list) else [given]) if x not in known]
    for i, v in enumerate(vessels):
        ends = v.get("boundary_conditions", {})
        out += [Problem(f"svZeroDSolver configuration {source}, vessels[{i}] ({v.get('vessel_name')}), boundary_conditions",
                        f"{end}: no boundary condition of the file is named {name!r}{suggest(str(name), bc_names)}",
                        value=json.dumps(name)[:40], allowed="a bc_name of boundary_conditions")
                for end, name in (ends.items() if isinstance(ends, dict) else ()) if str(name) not in bc_names]
    return out


VALUES = {"vessels": ("zero_d_element_values", "vessel_name"), "boundary_conditions": ("bc_values", "bc_name")}
VESSEL_VALUES = ("R_poiseuille", "C", "L", "stenosis_coefficient")  # what the imports read of a BloodVessel
RC_VALUES = ("Rpd", "Cp")  # a BloodVesselRC's (svzerod_blocks: its R_poiseuille and C)
# resistances, compliances and inertances, never negative (the deck would short a negative R or L: a 0 V source)
NOT_NEGATIVE = frozenset(VESSEL_VALUES + RC_VALUES + ("Rp", "C", "Rd", "R", "Ra1", "Ra2", "Rv1", "Ca", "Cc"))
ELEMENT = "≥ 0 (a resistance, compliance or inertance)"
# CORONARY_VAR_RES: the deck takes the square roots of Ra2_min, Ra2_max and divides by Ram(t) between them
POSITIVE = {"Ra2_min": "> 0 (the deck takes its square root and divides by Ram(t))",
            "Ra2_max": "> 0 (the deck takes its square root and divides by Ram(t))"}
SERIES = "a number (a time series: a list of numbers), not text or true/false"
NUMBER = "a number, not text or true/false"


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _check(where: str, k: str, v, low: str = "", why: str = "", series: bool = False) -> list[Problem]:
    """``k``'s value ``v``: a number (``series``: or a list of numbers), then ``low`` '>= 0' or '> 0' (``why`` the
    allowed range's reason)."""
    values = v if series and isinstance(v, list) and v else [v]
    if not all(_is_number(x) for x in values):
        return [Problem(where, f"'{k}' is not a number", value=json.dumps(v)[:40], allowed=SERIES if series else NUMBER)]
    least = min(values)
    if low == ">= 0" and least < 0 or low == "> 0" and least <= 0:
        return [Problem(where, f"'{k}' is {'negative' if least < 0 else 'zero'}", value=json.dumps(v)[:40],
                        allowed=why or f"{low.replace('>=', '≥')}")]
    return []


def _items(config: dict, key: str) -> list[tuple[int, dict]]:
    """(index, entry) of each object of the list ``key`` (an entry that is no object: refused by ``problems``)."""
    items = config.get(key)
    return [(i, x) for i, x in enumerate(items if isinstance(items, list) else []) if isinstance(x, dict)]


def _value_problems(config: dict, source: str) -> list[Problem]:
    """Each value of a vessel's ``zero_d_element_values`` and of a boundary condition's ``bc_values`` a number (a
    time series: a list of numbers), as svZeroDSolver reads them: "100" or true is no number there."""
    from generator.formats.svzerod import PARAMETERS  # what the imports read of each boundary condition

    read = {"vessels": set(VESSEL_VALUES + RC_VALUES), "boundary_conditions": {"t"}.union(*PARAMETERS.values())}
    out = []  # other keys (svZeroDSolver's cases hold "_comment_" texts) are not read: not checked
    for key, (field, name) in VALUES.items():
        for i, item in _items(config, key):
            values = item.get(field, {})
            for k, v in (values.items() if isinstance(values, dict) else ()):
                if k in read[key]:
                    low = "> 0" if k in POSITIVE else ">= 0" if k in NOT_NEGATIVE else ""
                    out += _check(f"svZeroDSolver configuration {source}, {key}[{i}] ({item.get(name)}), {field}", k, v,
                                  low, POSITIVE.get(k, ELEMENT), series=True)
    return out


JUNCTION_VALUES = ("R_poiseuille", "L", "stenosis_coefficient")  # a BloodVesselJunction's, one an outlet
VALVE_RULES = {"Rmin": ("> 0", "> 0 (the deck divides by it)"), "Rmax": ("> 0", "> 0 (the deck divides by it)"),
               "Steepness": (">= 0", "≥ 0")}
# svZeroDSolver's chambers (src/model/<Chamber>.cpp): elastances, volumes, the exponential law's Kxp, Kxv and the
# outlet's inertance (Impedance): a negative one is no chamber's
CHAMBER_VALUES = ("Emax", "Emin", "Epass", "Vrd", "Vrs", "Vrest", "Kxp", "Kxv", "Vaso", "Impedance")
ACTIVATION_POSITIVE = ("t_twitch", "contract_duration", "relax_duration", "Tsa", "tpwave", "tau_1", "tau_2")
ACTIVATION_VALUES = ACTIVATION_POSITIVE + ("t_active", "contract_start", "relax_start", "t_shift", "m1", "m2")


def _block_value_problems(config: dict, source: str) -> list[Problem]:
    """A BloodVesselJunction's ``junction_values`` (lists of numbers, ≥ 0), a valve's ``params``, a chamber's
    ``values`` and ``activation_function`` parameters, ``initial_condition`` and ``cardiac_period``: numbers, in the
    ranges the deck needs (it divides by a valve's Rmin, Rmax and an activation's durations)."""
    at = f"svZeroDSolver configuration {source}"
    out = []
    for i, j in _items(config, "junctions"):
        values = j.get("junction_values", {})
        for k in JUNCTION_VALUES:  # a missing or short list: svzerod_blocks
            v = values.get(k) if isinstance(values, dict) else None
            if isinstance(v, list):
                out += _check(f"{at}, junctions[{i}] ({j.get('junction_name')}), junction_values", k, v, ">= 0", ELEMENT,
                              series=True)
    for i, v in _items(config, "valves"):
        params = v.get("params", {})
        out += [p for k, (low, why) in VALVE_RULES.items() if isinstance(params, dict) and k in params
                for p in _check(f"{at}, valves[{i}] ({v.get('name')}), params", k, params[k], low, why)]
    for i, c in _items(config, "chambers"):
        values, act = c.get("values", {}), c.get("activation_function", {})
        out += [p for k in CHAMBER_VALUES if isinstance(values, dict) and k in values
                for p in _check(f"{at}, chambers[{i}] ({c.get('name')}), values", k, values[k], ">= 0", "≥ 0")]
        out += [p for k in ACTIVATION_VALUES if isinstance(act, dict) and k in act
                for p in _check(f"{at}, chambers[{i}] ({c.get('name')}), activation_function", k, act[k],
                                "> 0" if k in ACTIVATION_POSITIVE else "", "> 0 (a duration: the deck divides by it)")]
    ic = config.get("initial_condition", {})
    if not isinstance(ic, dict):
        out.append(Problem(f"{at}, initial_condition", "not a JSON object", value=json.dumps(ic)[:40],
                           allowed="an object of variable names and numbers"))
    out += [p for k, v in (ic.items() if isinstance(ic, dict) else ()) for p in _check(f"{at}, initial_condition", k, v)]
    return out + _simulation_problems(config, at)


COUNTS = ("number_of_cardiac_cycles", "number_of_time_pts_per_cardiac_cycle")  # what svzerod.deck_run reads


def _simulation_problems(config: dict, at: str) -> list[Problem]:
    """``simulation_parameters`` an object; its ``cardiac_period`` (when given) a number > 0, its counts of cycles and
    of time points a cycle whole numbers ≥ 1 (svZeroDSolver reads them as integers; 2.5 was read as 2)."""
    params = config.get("simulation_parameters", {})
    if not isinstance(params, dict):
        return [Problem(f"{at}, simulation_parameters", "not a JSON object", value=json.dumps(params)[:40],
                        allowed="an object (number_of_cardiac_cycles, number_of_time_pts_per_cardiac_cycle, ...)")]
    out = _check(f"{at}, simulation_parameters", "cardiac_period", params["cardiac_period"], "> 0", "> 0 s") \
        if "cardiac_period" in params else []
    return out + [Problem(f"{at}, simulation_parameters", f"'{k}' is not a whole number ≥ 1", value=json.dumps(params[k])[:40],
                          allowed="a whole number ≥ 1, not text or true/false") for k in COUNTS
                  if k in params and not (_is_number(params[k]) and params[k] >= 1 and float(params[k]).is_integer())]


def _series_problems(config: dict, source: str) -> list[Problem]:
    """A boundary condition's time series: ``t`` strictly increasing and as long as each list of its values (Q, P,
    Pim ...); a list of values needs its ``t``."""
    out = []
    for i, b in _items(config, "boundary_conditions"):
        values = b.get("bc_values", {})
        if not isinstance(values, dict):
            continue
        where = f"svZeroDSolver configuration {source}, boundary_conditions[{i}] ({b.get('bc_name')}), bc_values"
        lists = {k: v for k, v in values.items() if isinstance(v, list) and k != "t" and all(_is_number(x) for x in v)}
        t = values.get("t")
        if t is None:
            out += [Problem(where, f"'{k}' is a time series of {len(v)} values and there is no 't'",
                            value=json.dumps(v)[:40], allowed="a 't' list of as many times") for k, v in lists.items()
                    if len(v) > 1]
            continue
        if not isinstance(t, list) and lists:  # a number: svZeroDSolver's t is a list of times
            out.append(Problem(where, "'t' is not a list of times", value=json.dumps(t)[:40],
                               allowed=f"a list of times, one a value of {', '.join(lists)}"))
            continue
        if not isinstance(t, list) or not all(_is_number(x) for x in t):
            continue  # refused by _value_problems
        times = t
        out += [Problem(where, f"'{k}' has {len(v)} values and 't' {len(times)} times", value=json.dumps(v)[:40],
                        allowed=f"one value a time: {len(times)}") for k, v in lists.items() if len(v) != len(times)]
        if any(b2 <= a for a, b2 in zip(times, times[1:])):
            out.append(Problem(where, "'t' is not strictly increasing", value=json.dumps(t)[:40],
                               allowed="times each later than the one before"))
    return out


def _duplicate_problems(config: dict, source: str) -> list[Problem]:
    """Two vessels of one name or one id: the file's junctions and outlets cannot say which is meant (svZeroDSolver
    itself fails on the name)."""
    vessels = [v for v in config.get("vessels", []) if isinstance(v, dict)] if isinstance(config, dict) else []
    out = []
    for key in ("vessel_name", "vessel_id"):
        seen: dict = {}
        for v in vessels:
            seen.setdefault(str(v.get(key)), []).append(str(v.get("vessel_id" if key == "vessel_name" else "vessel_name")))
        out += [Problem(f"svZeroDSolver configuration {source}, {key} {value!r}",
                        f"{len(others)} vessels share it ({'ids' if key == 'vessel_name' else 'names'} "
                        f"{', '.join(others)}): the junctions and outlets that name it cannot say which; give each its own",
                        value=value, allowed=f"one vessel a {key}")
                for value, others in seen.items() if len(others) > 1 and value != "None"]
    return out


NAMED = (("vessels", "vessel_name", "a vessel"), ("junctions", "junction_name", "a junction"),
         ("boundary_conditions", "bc_name", "a boundary condition"), ("valves", "name", "a valve"),
         ("chambers", "name", "a chamber"))


def _name_problems(config: dict, source: str) -> list[Problem]:
    """One name on blocks of two kinds (a valve and a vessel ...), or on two junctions, boundary conditions, valves
    or chambers: svZeroDSolver joins blocks by name, and the deck would run a vessel from a node to itself (two
    vessels of one name: ``_duplicate_problems``)."""
    seen: dict[str, list[str]] = {}
    for key, field, kind in NAMED:
        for _, item in _items(config, key):
            if item.get(field) is not None:
                seen.setdefault(str(item[field]), []).append(kind)
    return [Problem(f"svZeroDSolver configuration {source}, name {name!r}",
                    f"{len(kinds)} blocks share it ({', '.join(kinds)}): the blocks that name it cannot say which; "
                    "give each its own", value=name,
                    allowed="one block a name (vessels, junctions, boundary conditions, valves, chambers)")
            for name, kinds in seen.items() if len(kinds) > 1 and set(kinds) != {"a vessel"}]
