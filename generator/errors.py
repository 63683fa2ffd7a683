"""The one exception family of hemospice.

Every error a user can cause is a HemospiceError. Input problems are collected
first and raised together as one InputError, so a user fixes a file in one pass.
"""

from __future__ import annotations

import difflib
import unicodedata
from dataclasses import dataclass
from typing import Iterable, Sequence


class HemospiceError(Exception):
    """Base class: every error hemospice raises on purpose."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input, located as precisely as we can."""

    file: str
    message: str
    row: int | None = None  # 1-based data row (the header is row 0)
    column: str | None = None
    value: str | None = None
    unit: str | None = None
    allowed: str | None = None
    line: int | None = None  # 1-based line of a text file (TOML scenarios)

    def __str__(self) -> str:
        where = self.file
        if self.line is not None:
            where += f", line {self.line}"
        if self.row is not None:
            where += f", row {self.row}"
        if self.column is not None:
            where += f", column '{self.column}'"
        text = f"{where}: {self.message}"
        if self.value is not None:
            text += f" (value {self.value!r}" + (f" {self.unit}" if self.unit else "") + ")"
        if self.allowed is not None:
            text += f"; allowed: {self.allowed}"
        return printable(text)


def printable(text: str) -> str:
    """``text`` with every character a terminal would act on or not show (control characters, escape
    sequences, invisible format characters, line separators) written as Python writes it in a string
    (``\\x1b``), so that a message shows an input's key, column or file name and never runs it."""
    return "".join(ch if unicodedata.category(ch) not in _UNSHOWN else repr(ch)[1:-1] for ch in text)


_UNSHOWN = ("Cc", "Cf", "Zl", "Zp", "Cs")


class InputError(HemospiceError):
    """One or more problems with user input (data files, options, scenarios)."""

    def __init__(self, problems: Sequence[Problem]):
        self.problems = list(problems)
        n = len(self.problems)
        head = f"{n} problem{'s' if n != 1 else ''} in the input:"
        super().__init__("\n".join([head] + [f"  - {p}" for p in self.problems]))

    def __reduce__(self):  # back from a worker process with its problems, not rebuilt from the text
        return (InputError, (self.problems,), self.__dict__)


class CircuitError(HemospiceError):
    """The circuit fails an electrical check (floating node, bad value...)."""


class SimulationError(HemospiceError):
    """The simulator is missing, failed, did not converge or timed out."""


def suggest(name: str, choices: Iterable[str]) -> str:
    """' (did you mean 'x'?)' for the closest choice, or '' when none is close."""
    close = difflib.get_close_matches(str(name), [str(c) for c in choices], n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


MAX_SUGGESTIONS = 20  # closest names suggested per check of a file (``Suggestions``)


class Suggestions:
    """``suggest`` against one list of choices for the first ``limit`` names asked, '' after: each
    call compares the name with every choice, so a file of 10 000 misspelt names against 10 000
    choices cost 10^8 comparisons (3 000 of them took a minute); the problems are all still listed."""

    def __init__(self, choices: Iterable[str], limit: int = MAX_SUGGESTIONS) -> None:
        self.choices, self.left = list(choices), limit

    def __call__(self, name: str) -> str:
        if self.left <= 0:
            return ""
        self.left -= 1
        return suggest(name, self.choices)
