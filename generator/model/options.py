"""Choices that are not data: how the circuit is built (``Options``) and how long and how
finely it is simulated (``Experiment``). Both are immutable and check themselves when
made; ``Model`` checks the options against its data (vessel and valve-set names)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

from generator.errors import InputError, Problem
from generator.io.numbers import NotANumber, shown, whole_number
from generator.io.frozen import FrozenDict
from generator.io.ranges import count_range
from generator.model import units

MAX_COMPARTMENTS = 1000  # per vessel; larger splits are refused (docs/input-checks.md)
# in the whole tree, the physiological model's wavelength criterion included: 36 vessels x MAX_COMPARTMENTS
# fit; checked before the circuit is built (netlist/compartments.check_total; docs/benchmark.md)
MAX_TOTAL_COMPARTMENTS = 40_000
LIMITS = FrozenDict({"beats": count_range(1, 10_000), "steps_per_beat": count_range(20, 1_000_000)})
# Output step and largest time step = period / steps_per_beat; the default is the variant's
# (``Variant.steps_per_beat``, generator/model/variants.py).
DEFAULT_VALVE_SET = "default"


@dataclass(frozen=True)
class Options:
    """Circuit choices: unit convention, compartment counts, valve set."""

    convention: str = units.DEFAULT_CONVENTION
    compartments: int = 1  # per vessel, unless overridden
    compartments_for: tuple[tuple[str, int], ...] = ()  # (vessel, N) overrides
    valve_set: str = DEFAULT_VALVE_SET

    def __post_init__(self) -> None:
        pairs = self.compartments_for  # a mapping or lists given: the same pairs, as tuples (immutable)
        pairs = tuple(pairs.items()) if isinstance(pairs, Mapping) else pairs
        if isinstance(pairs, (tuple, list)):  # anything else is refused below, by name
            object.__setattr__(self, "compartments_for", tuple(tuple(p) if isinstance(p, list) else p for p in pairs))
        units.convention(self.convention)  # raises with the valid names
        problems: list[Problem] = []
        counts = count_range(1, MAX_COMPARTMENTS)
        allowed = f"{counts.text()} (MAX_COMPARTMENTS in generator/model/options.py)"
        pairs = self.compartments_for
        if not isinstance(pairs, (tuple, list)) or not all(
                isinstance(p, (tuple, list)) and len(p) == 2 and isinstance(p[0], str) for p in pairs):
            problems.append(Problem("option --compartments-for", "not a list of (vessel, count) pairs",
                                    value=shown(pairs), allowed=f"pairs of a vessel name and a count {allowed}"))
            pairs = ()
        for label, n in [("--compartments", self.compartments)] + [(f"--compartments-for {v}", n) for v, n in pairs]:
            try:
                whole_number(n)
            except NotANumber as exc:
                problems.append(Problem(f"option {label}", f"compartment count {exc.reason}", value=shown(n),
                                        allowed=allowed))
                continue
            if not counts.contains(n):
                problems.append(Problem(f"option {label}", "compartment count out of range", value=shown(n),
                                        allowed=allowed))
        if not isinstance(self.valve_set, str):
            problems.append(Problem("option --valve-set", "unknown valve set", value=shown(self.valve_set),
                                    allowed="the name of a valve set of valve_sets.csv"))
        if problems:
            raise InputError(problems)
        object.__setattr__(self, "compartments", int(self.compartments))  # a NumPy count made an int once
        object.__setattr__(self, "compartments_for", tuple((v, int(n)) for v, n in pairs))

    def count(self, vessel: str) -> int:
        return dict(self.compartments_for).get(vessel, self.compartments)


@dataclass(frozen=True)
class Experiment:
    """How long and how finely to simulate: not part of the model."""

    beats: int = 10
    steps_per_beat: int | None = None  # None: the model's default (``Model.default_steps_per_beat``)

    def __post_init__(self) -> None:
        problems = []
        for name, limit in LIMITS.items():
            value = getattr(self, name)
            if value is None:
                continue
            allowed = f"{limit.text()} (LIMITS in generator/model/options.py)"
            try:
                n = whole_number(value)
            except NotANumber as exc:
                problems.append(Problem(f"option --{name.replace('_', '-')}", f"{name} {exc.reason}",
                                        value=shown(value), allowed=allowed))
                continue
            if not limit.contains(n):
                problems.append(Problem(f"option --{name.replace('_', '-')}", f"{name} out of range",
                                        value=shown(value), allowed=allowed))
            object.__setattr__(self, name, n)
        if problems:
            raise InputError(problems)

    def steps(self, default: int) -> int:
        """Steps per beat: the explicit value, or ``default`` (``Model.default_steps_per_beat``)."""
        return self.steps_per_beat or default
