"""A small CSV schema engine: typed columns with units and ranges; every problem collected.

``read_table`` reads one file against a list of ``Column`` and appends a ``Problem``
(file, row, column, value, unit, allowed range) for everything wrong, never raising:
the loaders of ``generator.model.data`` collect the problems of all files and raise
them together. Why hand-written: the checks and their wording are the product (every
message names file, row, column, value, unit and range, tested in tests/); pandas'
readers would add a large dependency and still need this layer on top.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from generator.errors import Problem, suggest
from generator.io import numbers, reading
from generator.io.ranges import Range, count_range

MAX_FILE_BYTES = 5_000_000
# Data rows of any one CSV file (a loader may set a smaller limit, e.g. MAX_VESSELS): checked
# before any cell is parsed, so the cost of a file is bounded by its row count, not only its size.
MAX_ROWS = 100_000
# Names become SPICE identifiers: a documented, SPICE-safe alphabet (docs/input-checks.md).
NAME_PATTERN = re.compile(r"^[a-z][a-z0-9_]{0,39}$")
NAME_RULE = "lower-case letter, then up to 39 of a-z 0-9 _"


@dataclass(frozen=True)
class Column:
    """Schema of one CSV column: its type, unit and allowed range."""

    name: str
    kind: str = "float"  # "float", "int" or "str"
    unit: str | None = None
    required: bool = True  # the column must exist
    blank_ok: bool = False  # a cell may be empty
    minimum: float | None = None
    minimum_inclusive: bool = False
    maximum: float | None = None
    give: str = ""  # what a file without this column should give (the missing-column message says it)

    @property
    def range(self) -> Range:
        """The column's allowed values (its maximum always inclusive)."""
        return Range(self.minimum, self.maximum, self.minimum_inclusive, True, self.unit or "")

    def contains(self, value: float) -> bool:
        """Whether a number lies within this column's range."""
        return self.range.contains(value)

    def allowed(self) -> str:
        if self.kind == "str":
            return "text"
        kind = "an integer" if self.kind == "int" else "a finite number"
        bounds = self.range.text()
        return kind + (f" {bounds}" if bounds else "")


@dataclass
class Table:
    """Parsed rows of one file: ``rows[i]`` is data row i+1, values already typed."""

    path: str
    rows: list[dict[str, object]]
    header: tuple[str, ...] = ()  # the file's column names as written (stripped)


def parse_cell(col: Column, text: str, file: str, row: int, problems: list[Problem]) -> object:
    text = text.strip()
    if text == "":
        if col.blank_ok:
            return None
        problems.append(Problem(file, "empty cell" + (f": {col.give}" if col.give else ""), row, col.name, text,
                                col.unit, col.allowed()))
        return None
    if col.kind == "str":
        return text
    try:  # plain ASCII decimals only (io/numbers.py): not 1_0, ١٠, １０, inf or nan
        value: float = numbers.integer_number(text) if col.kind == "int" else numbers.decimal_number(text)
    except numbers.NotANumber as exc:
        problems.append(Problem(file, exc.reason, row, col.name, text, col.unit, col.allowed()))
        return None
    if not col.contains(value):
        problems.append(Problem(file, "out of range", row, col.name, text, col.unit, col.allowed()))
        return None
    return value


def _other_separator(header: list[str], known: list[str]) -> str | None:
    """The separator (';', a tab or '|') of a header read as one cell that, split by it, names a known column."""
    if len(header) != 1:
        return None
    return next((sep for sep in (";", "\t", "|") if sep in header[0] and set(h.strip() for h in header[0].split(sep)) & set(known)), None)


def read_table(path: Path, columns: Sequence[Column], problems: list[Problem], max_rows: int = MAX_ROWS,
               limit: str = "MAX_ROWS in generator/io/csvschema.py", rows_are: str = "data rows") -> Table:
    """Read a CSV file against a schema; problems are appended, never raised here. More than
    ``max_rows`` data rows (``rows_are``: what they are, ``limit``: where the limit is set) is
    one problem, found before any cell is parsed."""
    file = str(path)
    try:  # the size and kind first: /dev/zero, a FIFO or a huge file is never read whole (generator/io/reading.py)
        raw = reading.read_bytes(path, MAX_FILE_BYTES)
    except reading.NotReadable as exc:
        reason = exc.reason
        problems.append(Problem(file, reason if reason.startswith("file larger") else f"cannot read the file: {reason}"))
        return Table(file, [])
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        problems.append(Problem(file, f"not UTF-8 text (byte {exc.start}); save the file as UTF-8"))
        return Table(file, [])
    if "\x00" in text:
        problems.append(Problem(file, "contains NUL bytes: not a text CSV file"))
        return Table(file, [])
    try:
        records = list(csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:
        problems.append(Problem(file, f"not valid CSV: {exc}"))
        return Table(file, [])
    records = [r for r in records if any(cell.strip() for cell in r)]
    if not records:
        problems.append(Problem(file, "empty file: expected a header line and data rows"))
        return Table(file, [])
    header = [h.strip() for h in records[0]]
    known = [c.name for c in columns]
    if (other := _other_separator(header, known)) is not None:
        problems.append(Problem(file, f"the columns are separated by {other!r}, not by commas: hemospice reads "
                                "comma-separated files (save it as CSV with ',' between cells and '.' as the decimal "
                                "point)", row=0, value=records[0][0][:80]))
        return Table(file, [])
    missing = [c for c in columns if c.required and c.name not in header]
    for col in missing:
        extra = [h for h in header if h not in known]
        give = f": {col.give}" if col.give else ""
        problems.append(Problem(file, f"missing column '{col.name}'{suggest(col.name, extra)}{give}",
                                row=0, column=col.name))
    seen: set[str] = set()
    for h in header:
        if h in seen:
            problems.append(Problem(file, "duplicate column", row=0, column=h))
        seen.add(h)
    for h in header:  # a misspelt optional column would otherwise be ignored without a word
        if h not in known and not any(c.name not in header and c.required for c in columns):
            problems.append(Problem(file, f"unknown column '{h}'{suggest(h, known)}", row=0, column=h,
                                    allowed=", ".join(known)))
    if missing:
        return Table(file, [])
    if len(records) == 1:
        problems.append(Problem(file, "no data rows after the header"))
    if len(records) - 1 > max_rows:
        problems.append(Problem(file, f"too many {rows_are}", value=str(len(records) - 1),
                                allowed=f"{count_range(1, max_rows).text()} ({limit})"))
        return Table(file, [])
    index = {h: i for i, h in enumerate(header)}
    rows: list[dict[str, object]] = []
    for n, record in enumerate(records[1:], start=1):
        if len(record) != len(header):
            problems.append(Problem(file, f"has {len(record)} cells, the header has {len(header)}", row=n))
            continue
        row: dict[str, object] = {"_row": n, "_text": {h: record[i].strip() for h, i in index.items()}}
        for col in columns:
            if col.name in index:
                row[col.name] = parse_cell(col, record[index[col.name]], file, n, problems)
            else:
                row[col.name] = None
        rows.append(row)
    return Table(file, rows, tuple(header))


def cell_text(row: dict[str, object], column: str) -> str:
    """The cell of ``column`` in ``row`` as the file wrote it (``1e-320``, not the float's ``9.99989e-321``):
    what a message about it shows."""
    text = row.get("_text", {}).get(column)  # type: ignore[union-attr]
    return text if text is not None else numbers.shown(row.get(column))  # a row made by code, not read


def check_name(table: Table, column: str, problems: list[Problem], blank_ok: bool = False) -> None:
    for row in table.rows:
        name = row.get(column)
        if name is None:
            continue
        if not NAME_PATTERN.match(str(name)):
            problems.append(Problem(table.path, "not a valid name", int(row["_row"]), column,
                                    str(name), allowed=NAME_RULE))
            row[column] = None


def unique(table: Table, column: str, problems: list[Problem]) -> None:
    first: dict[object, int] = {}
    for row in table.rows:
        key = row.get(column)
        if key is None:
            continue
        if key in first:
            problems.append(Problem(table.path, f"duplicate {column} (first at row {first[key]})",
                                    int(row["_row"]), column, str(key)))
        else:
            first[key] = int(row["_row"])
