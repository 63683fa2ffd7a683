"""A scenario's own numbers by their parameter paths (``model.parameter_paths``, the one grammar), for
sweeps over a scenario (``hemospice sweep SCENARIO --parameter PATH``).

Each number of a scenario's changes has the path of the same change made on a model:
``[[stenosis]] vessel = "r_int_carotid"``'s ``area_reduction_percent`` is
``stenosis.r_int_carotid.area_reduction_percent``; ``[heart_rate] hz`` is ``heart_rate_hz``;
``[stiffening] factor`` is ``stiffening_factor``. A sweep path that names one sets it in the file's
table (``set_path``); any other path of the grammar is applied to the model on top of the scenario's
changes (``split``). ``stenosis.0.area_reduction_percent`` (an entry by its position, the command
line's form before) is refused with the named path it meant.
"""

from __future__ import annotations

import copy
import difflib

from generator.errors import InputError, Problem, suggest
from generator.io.numbers import shown
from generator.model import parameter_paths
from generator.model.model import Model
from generator.model.scenario import RANGES, TABLE_KEYS

LIST_TABLES = {"stenosis": "vessel", "aneurysm": "vessel", "valve_stenosis": "valve", "valve_regurgitation": "valve"}
ONE_TABLES = {"stiffening": ("factor", "stiffening_factor"), "peripheral_resistance": ("factor",
              "peripheral_resistance_factor"), "heart_rate": ("hz", "heart_rate_hz")}


def _entries(raw: dict, table: str) -> list:
    value = raw.get(table)
    return [] if value is None else value if isinstance(value, list) else [value]


def own(raw: dict) -> dict[str, tuple[str, int, str]]:
    """Every number of the scenario's changes a sweep may set: its path -> (table, entry's position, key).
    Not [model], [[expect]] (no change of the model), names or lists."""
    out = {}
    for table, name_key in LIST_TABLES.items():
        for i, e in enumerate(_entries(raw, table)):
            if isinstance(e, dict) and isinstance(e.get(name_key), str):
                out.update({f"{table}.{e[name_key]}.{k}": (table, i, k) for k in sorted(TABLE_KEYS[table])
                            if k in RANGES})
    for table, (key, path) in ONE_TABLES.items():
        if isinstance(raw.get(table), dict):
            out[path] = (table, 0, key)
    return out


def sweep_paths(raw: dict) -> list[str]:
    """The paths of the scenario's own numbers (``own``), in file-table order."""
    return list(own(raw))


def meant(raw: dict, path: str) -> str | None:
    """The named path an old one meant: ``stenosis.0.area_reduction_percent`` -> the entry's name;
    ``heart_rate.hz`` -> ``heart_rate_hz``."""
    if path in parameter_paths.RENAMED:
        return parameter_paths.RENAMED[path]
    parts = path.split(".") if isinstance(path, str) else []
    if len(parts) != 3 or parts[0] not in LIST_TABLES:
        return None
    table, position, key = parts
    entries = _entries(raw, table)
    if position.isascii() and position.isdigit() and int(position) < len(entries):
        e = entries[int(position)]
        name = e.get(LIST_TABLES[table]) if isinstance(e, dict) else None
        named = [p for p in own(raw) if isinstance(name, str) and p.startswith(f"{table}.{name}.")]
        if f"{table}.{name}.{key}" in named:
            return f"{table}.{name}.{key}"
        started = [p for p in named if key and p.rsplit(".", 1)[1].startswith(key)]  # stenosis.0.area
        close = started or difflib.get_close_matches(f"{table}.{name}.{key}", named, n=1, cutoff=0.6)
        return close[0] if close else None
    return None


def set_path(raw: dict, path: str, value: float) -> dict:
    """A copy of the scenario dict with its own number at ``path`` set; any other path refused, with the closest."""
    paths = own(raw)
    if path not in paths:
        close = meant(raw, path)
        hint = f" (did you mean '{close}'?)" if close else suggest(shown(path), paths)
        raise InputError([Problem("option --parameter", f"not a number of the scenario's changes{hint}",
                                  value=shown(path), allowed=", ".join(paths) or "none (the scenario changes no number)")])
    table, i, key = paths[path]
    out = copy.deepcopy(raw)
    entry = out[table][i] if isinstance(out[table], list) else out[table]
    entry[key] = value
    return out


def split(raw: dict, model: Model, paths: list[str]) -> tuple[list[str], list[str]]:
    """(the paths that set the scenario's own numbers, the paths applied on top of its changes); an old form
    (an entry by its position) or a path of no form refused, with the named path it meant."""
    mine, on_top = [], []
    for path in paths:
        if path in own(raw):
            mine.append(path)
            continue
        close = meant(raw, path)
        if close is not None:
            why = ("a parameter is named by its flat name" if path in parameter_paths.RENAMED else  # heart_rate.hz
                   "a change is named by what it changes, not by its position in the scenario file")
            raise InputError([Problem("option --parameter", f"{why} (did you mean '{close}'?)", value=shown(path),
                                      allowed=", ".join(own(raw)) + ", or any parameter path on top "
                                      "(generator/model/parameter_paths.py)")])
        parameter_paths.check(model, path)
        on_top.append(path)
    return mine, on_top
