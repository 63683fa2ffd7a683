"""``paper_targets.csv``: the paper's numbers with their tolerances (the calibration's and the
validation's targets)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io.csvschema import Column, read_table, unique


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
