"""``Range``: the one representation of an allowed interval of a number, with its unit.

Every range of the project is one: a data file's column (``csvschema.Column``), a parameter of
``model.csv``, ``blood.csv`` or ``elastance.csv`` (``Variant.parameters``), a model change of the API
and the scenarios (``model.CHANGE_RANGES``), the experiment's limits (``options.LIMITS``). One
``contains`` decides, and one ``text`` says what is allowed, in every message alike
(``≥ 0.5 and ≤ 3.5 Hz``)."""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Range:
    """low < x (or ≤ with ``low_inclusive``) and x ≤ high (or < without ``high_inclusive``); None: unbounded."""

    low: float | None = None
    high: float | None = None
    low_inclusive: bool = False
    high_inclusive: bool = True
    unit: str = ""
    integer: bool = False  # a count: its bounds written out in full (1000000, not 1e+06)

    def _number(self, x: float) -> str:
        return str(int(x)) if self.integer and float(x).is_integer() else f"{x:g}"

    def contains(self, value: float) -> bool:
        low_ok = self.low is None or value > self.low or (value == self.low and self.low_inclusive)
        high_ok = self.high is None or value < self.high or (value == self.high and self.high_inclusive)
        return low_ok and high_ok

    def text(self) -> str:
        """What is allowed, as every message says it: ``> 0.01 and ≤ 200 cm``; empty when unbounded."""
        lo = "" if self.low is None else ("≥ " if self.low_inclusive else "> ") + self._number(self.low)
        hi = "" if self.high is None else ("≤ " if self.high_inclusive else "< ") + self._number(self.high)
        bounds = " and ".join(x for x in (lo, hi) if x)
        return bounds + (f" {self.unit}" if self.unit and bounds else "")

    def closed(self) -> tuple[float, float]:
        """The interval as closed bounds a sampler may reach: an open end moved inward by one part in 10^9."""
        lo = -math.inf if self.low is None else self.low if self.low_inclusive else \
            self.low + max(abs(self.low), 1.0) * 1e-9
        hi = math.inf if self.high is None else self.high if self.high_inclusive else \
            self.high - max(abs(self.high), 1.0) * 1e-9
        return lo, hi


def closed_range(low: float, high: float, unit: str = "") -> Range:
    """low ≤ x ≤ high."""
    return Range(low, high, True, True, unit)


def count_range(low: int, high: int, unit: str = "") -> Range:
    """A whole number low ≤ n ≤ high (a count: compartments, beats, workers, points)."""
    return Range(low, high, True, True, unit, integer=True)
