"""Choices that are not data: how the circuit is built (``Options``) and how long and how
finely it is simulated (``Experiment``). Both are immutable and check themselves when
made; ``Model`` checks the options against its data (vessel and valve-set names)."""

from __future__ import annotations

from dataclasses import dataclass

from generator.errors import InputError, Problem
from generator.io.ranges import count_range
from generator.model import units

MAX_COMPARTMENTS = 1000  # per vessel; larger splits are refused (docs/input-checks.md)
# in the whole tree, the physiological model's wavelength criterion included: 36 vessels x MAX_COMPARTMENTS
# fit; checked before the circuit is built (netlist/compartments.check_total; docs/benchmark.md)
MAX_TOTAL_COMPARTMENTS = 40_000
LIMITS = {"beats": count_range(1, 10_000), "steps_per_beat": count_range(20, 1_000_000)}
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
        units.convention(self.convention)  # raises with the valid names
        problems: list[Problem] = []
        pairs = [("--compartments", self.compartments)] + [
            (f"--compartments-for {v}", n) for v, n in self.compartments_for]
        for label, n in pairs:
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_COMPARTMENTS:
                problems.append(Problem(f"option {label}", "compartment count out of range", value=str(n),
                                        allowed=f"{count_range(1, MAX_COMPARTMENTS).text()} (MAX_COMPARTMENTS in generator/model/options.py)"))
        if problems:
            raise InputError(problems)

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
            if isinstance(value, bool) or not isinstance(value, int) or not limit.contains(value):
                problems.append(Problem(f"option --{name.replace('_', '-')}", f"{name} out of range",
                                        value=str(value),
                                        allowed=f"{limit.text()} (LIMITS in generator/model/options.py)"))
        if problems:
            raise InputError(problems)

    def steps(self, default: int) -> int:
        """Steps per beat: the explicit value, or ``default`` (``Model.default_steps_per_beat``)."""
        return self.steps_per_beat or default
