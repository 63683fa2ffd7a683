"""``paper_targets.csv``: the paper's numbers with their tolerances (the calibration's and the
validation's targets); a variant's own target bands (``data/physiological/targets.csv``: ``load_bands``,
read here so that a figure can draw them; ``studies.physiological_targets`` holds what they mean)."""

from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io.csvschema import Column, read_table, unique
from generator.model.tables.overlay import RESERVED_NAMES


@dataclass(frozen=True)
class Target:
    """One of the paper's published numbers, with the tolerance we hold it to."""

    name: str  # a key of results/summary.json (or of its capacitance block)
    value: float
    tolerance: float
    relative: bool
    unit: str
    source: str

    def allowed(self) -> float:
        return self.tolerance * abs(self.value) if self.relative else self.tolerance

    def band(self) -> tuple[float, float]:
        """The values the validation accepts: the paper's number within its tolerance."""
        return self.value - self.allowed(), self.value + self.allowed()

    def error(self, simulated: float) -> float:
        return simulated - self.value


TARGET_COLUMNS = (Column("target", "str"), Column("value"), Column("tolerance", minimum=0, minimum_inclusive=True),
                  Column("tolerance_kind", "str"), Column("unit", "str"), Column("source", "str"))


def load_targets(path: Path | str = resources.TARGETS_FILE) -> list[Target]:
    problems: list[Problem] = []
    table = read_table(Path(path), TARGET_COLUMNS, problems)
    unique(table, "target", problems)
    out = []
    for row in table.rows:
        tolerance_kind = row["tolerance_kind"]
        if tolerance_kind not in ("absolute", "relative"):
            problems.append(Problem(table.path, "unknown tolerance kind", int(row["_row"]), "tolerance_kind",
                                    str(tolerance_kind), allowed="absolute, relative"))
            continue
        if any(row[c] is None for c in ("target", "value", "tolerance", "unit", "source")):
            continue
        out.append(Target(str(row["target"]), float(row["value"]), float(row["tolerance"]), tolerance_kind == "relative",
                          str(row["unit"]), str(row["source"])))
    if problems:
        raise InputError(problems)
    return out


@dataclass(frozen=True)
class Band:
    """A target band [low, high] with its citation, and the value a fit aims at (inside the band)."""

    name: str
    low: float
    high: float
    fit_value: float
    unit: str
    source: str

    def met(self, value: float | None) -> bool:
        return value is not None and self.low <= value <= self.high


BAND_COLUMNS = (Column("target", "str"), Column("low"), Column("high"), Column("fit_value"), Column("unit", "str"),
                Column("source", "str"))


def load_bands(path: Path | str, known=None) -> list[Band]:
    """The bands of a targets file (every problem collected); ``known``: the target names allowed
    (``studies.physiological_targets.VALUES``; any name when None)."""
    problems: list[Problem] = []
    table = read_table(Path(path), BAND_COLUMNS, problems)
    unique(table, "target", problems)
    out = []
    for row in table.rows:
        if any(row[c] is None for c in ("target", "low", "high", "fit_value", "unit", "source")):
            continue
        if not row["low"] <= row["fit_value"] <= row["high"]:
            problems.append(Problem(table.path, "fit_value outside its band", int(row["_row"]), "fit_value",
                                    str(row["fit_value"]), allowed=f"{row['low']:g} to {row['high']:g}"))
            continue
        if known is not None and str(row["target"]) not in known:
            problems.append(Problem(table.path, "unknown target", int(row["_row"]), "target", str(row["target"]),
                                    allowed=", ".join(known)))
            continue
        out.append(Band(str(row["target"]), float(row["low"]), float(row["high"]), float(row["fit_value"]),
                        str(row["unit"]), str(row["source"])))
    if problems:
        raise InputError(problems)
    return out


TABLE1_TREE = (resources.DATA_DIR / "topology.csv", resources.PHYSIOLOGICAL_DIR / "beds.csv")  # (its vessels, its beds)


@lru_cache(maxsize=1)
def _table1_names() -> tuple[frozenset[str], frozenset[str]]:
    """The vessels of Table 1's tree and the physiological model's beds on it (their files' first columns)."""
    def first_column(path: Path) -> frozenset[str]:
        with open(path, newline="", encoding="utf-8") as f:
            return frozenset(row[0].strip() for row in list(csv.reader(f))[1:] if row and row[0].strip())

    return first_column(TABLE1_TREE[0]), first_column(TABLE1_TREE[1])


def on_table1_tree(summary: dict) -> bool:
    """Whether ``summary`` (summary.json) is of Table 1's tree, the one the paper's numbers and a variant's
    target bands (data/physiological/targets.csv) were set and fitted on: its ``vessels``, less the loop's
    blocks and Table 1's beds, are Table 1's vessels. A tree of other vessels (docs/trees.md) is not."""
    vessels, beds = _table1_names()
    named = set(summary.get("vessels", {})) - RESERVED_NAMES - beds
    return named == vessels
