"""The shape of an svZeroDSolver configuration, before any block is read: a JSON object whose ``vessels``,
``boundary_conditions`` (and ``junctions``, if any) are lists of objects. Shared by the deck import
(``svzerod.load``) and the tree import (``svzerod_model``, which also takes a dict)."""

from __future__ import annotations

import json

from generator.errors import Problem, suggest


def problems(config, source: str) -> list[Problem]:
    """What ``svzerod.load`` checks of a file, for a dict given too, and every entry of its lists an object."""
    if not isinstance(config, dict):
        return [Problem(f"svZeroDSolver configuration {source}", "not a JSON object (a dict)",
                        value=type(config).__name__, allowed="a JSON object with 'vessels' and 'boundary_conditions' lists")]
    out = [Problem(f"svZeroDSolver configuration {source}", f"no list of {key}", value=type(config.get(key)).__name__,
                   allowed="a JSON object with 'vessels' and 'boundary_conditions' lists (and 'junctions', if any)")
           for key in ("vessels", "boundary_conditions", "junctions")
           if not isinstance(config.get(key, []), list) or key not in config and key != "junctions"]
    for key in ("vessels", "boundary_conditions", "junctions"):
        items = config.get(key, [])
        out += [Problem(f"svZeroDSolver configuration {source}, {key}[{i}]", "not a JSON object",
                        value=json.dumps(item)[:40], allowed="an object of svZeroDSolver's format")
                for i, item in enumerate(items if isinstance(items, list) else []) if not isinstance(item, dict)]
    return out + _value_problems(config, source) + _reference_problems(config, source) + _duplicate_problems(config, source)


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
# resistances, compliances and inertances, never negative (the deck would short a negative R or L: a 0 V source)
NOT_NEGATIVE = frozenset(VESSEL_VALUES + ("Rp", "C", "Rd", "R", "Ra1", "Ra2", "Rv1", "Ca", "Cc"))


def _is_number(x) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool)


def _value_problems(config: dict, source: str) -> list[Problem]:
    """Each value of a vessel's ``zero_d_element_values`` and of a boundary condition's ``bc_values`` a number (a
    time series: a list of numbers), as svZeroDSolver reads them: "100" or true is no number there."""
    from generator.formats.svzerod import PARAMETERS  # what the imports read of each boundary condition

    read = {"vessels": set(VESSEL_VALUES), "boundary_conditions": {"t"}.union(*PARAMETERS.values())}
    out = []  # other keys (svZeroDSolver's cases hold "_comment_" texts) are not read: not checked
    for key, (field, name) in VALUES.items():
        items = config.get(key)
        for i, item in enumerate(items if isinstance(items, list) else []):
            values = item.get(field, {}) if isinstance(item, dict) else {}
            for k, v in (values.items() if isinstance(values, dict) else ()):
                if k in read[key] and not (_is_number(v) or isinstance(v, list) and v and all(_is_number(x) for x in v)):
                    out.append(Problem(f"svZeroDSolver configuration {source}, {key}[{i}] ({item.get(name)}), {field}",
                                       f"'{k}' is not a number", value=json.dumps(v)[:40],
                                       allowed="a number (a time series: a list of numbers), not text or true/false"))
                elif k in read[key] and k in NOT_NEGATIVE and min(v if isinstance(v, list) else [v]) < 0:
                    out.append(Problem(f"svZeroDSolver configuration {source}, {key}[{i}] ({item.get(name)}), {field}",
                                       f"'{k}' is negative", value=json.dumps(v)[:40],
                                       allowed="≥ 0 (a resistance, compliance or inertance)"))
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
