"""``Solution.metrics``: every number of summary.json by one flat name (docs/summary-schema.md).

    sol.metrics.pwv_cf_m_s                              # attribute
    sol.metrics["aorta_systolic_mmhg"]                  # item
    sol.metrics.valves_aortic_regurgitant_fraction      # a nested number: its key path joined by "_"
    sol.metrics["valves.aortic.regurgitant_fraction"]   # ... or by its key path itself
    len(sol.metrics), list(sol.metrics), sol.metrics.to_dict()

The flat name of a number is its key path in summary.json with the dots replaced by "_"
(``aorta_systolic_mmhg``, ``vessels_r_femoral_mean_mmhg``, ``plausibility_checks_min_pressure_mmhg_value``);
the numbers are every int, float, true/false and null of the summary (``numeric_paths``: what
comparisons, sweeps, cohorts and scenario expectations may name), not its text or its lists (the
impedance's harmonics, the steady-state history: ``sol.summary``). A group of the summary (``valves``,
``vessels``, ``terminal_bed_flow_ml_s``, ...) is an attribute too: its nested, read-only mapping.
An unknown name raises ``AttributeError`` (attribute) or ``KeyError`` (item) naming the closest names; a metric
a tree of other vessels cannot give (summary.json's ``not_in_this_tree``) names the sites it lacks.
"""

from __future__ import annotations

import difflib
from collections.abc import Mapping

from generator.errors import HemospiceError
from generator.simulation.summary import numeric_paths


def flat_name(path: str) -> str:
    """The flat name of a key path of summary.json: its dots replaced by "_"."""
    return path.replace(".", "_")


def _value_at(summary: Mapping, path: str):
    node = summary
    for part in path.split("."):
        node = node[part]
    return node


def closest(name: str, names, n: int = 3) -> list[str]:
    """The names closest to ``name`` (difflib), else those that contain it."""
    names = list(names)
    close = difflib.get_close_matches(str(name), names, n=n, cutoff=0.6)
    return close or [c for c in names if str(name).lower() in c.lower()][:n]


class Metrics(Mapping):
    """The numbers of one summary.json by flat name (the module docstring): a read-only mapping
    whose names are also attributes (listed by ``dir``, so a notebook completes them)."""

    __slots__ = ("_values", "_paths", "_groups")

    def __init__(self, summary: Mapping) -> None:
        values, paths = {}, {}
        for path in numeric_paths(summary):
            name = flat_name(path)
            if name in values:  # two key paths that flatten alike: no name may mean two numbers
                raise HemospiceError(f"summary.json's {paths_of(paths, name)} and {path} have one flat name {name}")
            values[name], paths[path] = _value_at(summary, path), name
        groups = {k: v for k, v in summary.items() if isinstance(v, Mapping)}
        for attr, value in (("_values", values), ("_paths", paths), ("_groups", groups)):
            object.__setattr__(self, attr, value)

    @classmethod
    def from_summary(cls, summary: Mapping) -> "Metrics":
        return cls(summary)

    def __reduce__(self):  # pickle and copy: rebuilt from its parts (its __setattr__ refuses)
        return (_rebuilt, (self._values, self._paths, self._groups))

    def _unknown(self, name: object) -> str:
        absent = self._groups.get("not_in_this_tree", {})  # a tree of other vessels (docs/trees.md)
        for path, why in absent.items():
            if str(name) in (path, flat_name(path)):
                return (f"no number {str(name)!r} in summary.json: {why} (summary.json 'not_in_this_tree'; "
                        "docs/trees.md, 'Named sites')")
        close = closest(str(name), self._values)
        hint = f"; closest: {', '.join(close)}" if close else ""
        return f"no number {str(name)!r} in summary.json ({len(self._values)} numbers, list(sol.metrics) names them{hint})"

    def __getitem__(self, name: str):
        if name in self._values:
            return self._values[name]
        if name in self._paths:
            return self._values[self._paths[name]]
        raise KeyError(self._unknown(name))

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        if name in self._values:
            return self._values[name]
        if name in self._groups:
            return self._groups[name]
        raise AttributeError(self._unknown(name))

    def __setattr__(self, name: str, value) -> None:
        raise AttributeError("Metrics are read-only (a changed model: Model.with_*, then simulate)")

    def __iter__(self):
        return iter(self._values)

    def __len__(self) -> int:
        return len(self._values)

    def __dir__(self):
        return sorted(set(super().__dir__()) | set(self._values) | set(self._groups))

    def __repr__(self) -> str:
        return f"Metrics({len(self)} numbers of summary.json; list(metrics) names them, metrics.to_dict() holds them)"

    def to_dict(self) -> dict:
        """Every number by flat name, in summary.json's key order (a new, plain dict)."""
        return dict(self._values)

    def path_of(self, name: str) -> str:
        """The key path in summary.json of a flat name (``valves_aortic_net_volume_ml`` -> ``valves.aortic.net_volume_ml``)."""
        for path, flat in self._paths.items():
            if name in (flat, path):
                return path
        raise KeyError(self._unknown(name))


def _rebuilt(values: dict, paths: dict, groups: dict) -> Metrics:
    m = Metrics.__new__(Metrics)
    for attr, value in (("_values", values), ("_paths", paths), ("_groups", groups)):
        object.__setattr__(m, attr, value)
    return m


def paths_of(paths: Mapping[str, str], name: str) -> str:
    return next(p for p, flat in paths.items() if flat == name)
