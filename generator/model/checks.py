"""The checks every value of the API and of the scenario and cohort files goes through: a number under
the one rule of ``io.numbers.real_number``, within its ``Range`` or data column, and a name that is text
and one of its choices. Each raises one InputError naming the change, the argument, the value as given
and what is allowed."""

from __future__ import annotations

import itertools
from typing import Iterable, Mapping, Sequence

from generator.errors import InputError, Problem, suggest
from generator.io.numbers import NotANumber, kind_of, real_number, shown
from generator.io.ranges import Range


def real_value(what: str, key: str, value: object, unit: str | None, allowed: str | None,
               file: str = "model change") -> float:
    """``value`` as a float (int, float, NumPy scalars and 0-d arrays, Fraction, Decimal; never bool,
    text, None, complex or a container), converted once."""
    try:
        return real_number(value)
    except NotANumber as exc:
        raise InputError([Problem(file, f"{what}: '{key}' {exc.reason}", value=shown(value), unit=unit or None,
                                  allowed=allowed)]) from None


def in_range(what: str, key: str, value: object, r: Range, file: str = "model change") -> float:
    """``value`` as a float within ``r``."""
    x = real_value(what, key, value, r.unit, r.text(), file)
    if not r.contains(x):
        raise InputError([Problem(file, f"{what}: '{key}' out of range", value=shown(value), unit=r.unit or None,
                                  allowed=r.text())])
    return x


def in_column(what: str, key: str, value: object, column) -> float:
    """``value`` as a float within the data table's range for ``column`` (``csvschema.Column``: the
    range a data file is held to)."""
    x = real_value(what, key, value, column.unit, column.allowed())
    if not column.contains(x):
        raise InputError([Problem("model change", f"{what}: '{key}' out of range", value=shown(value),
                                  unit=column.unit, allowed=column.allowed())])
    return x


def positive(what: str, key: str, value: object, unit: str) -> float:
    """``value`` as a float above 0."""
    x = real_value(what, key, value, unit, "> 0")
    if x <= 0:
        raise InputError([Problem("model change", f"{what}: '{key}' must be a positive finite number",
                                  value=shown(value), unit=unit, allowed="> 0")])
    return x


def name_in(what: str, value: object, choices: Iterable[str], file: str = "model change",
            allowed: str | None = None) -> str:
    """``value`` when it is text and one of ``choices``; else "unknown <what>" with the closest choice."""
    choices = list(choices)
    if isinstance(value, str) and value in choices:
        return value
    kind = "" if isinstance(value, str) else f" ({kind_of(value)}, not a name)"
    raise InputError([Problem(file, f"unknown {what}{kind}{suggest(shown(value), choices)}", value=shown(value),
                              allowed=allowed or ", ".join(choices))])


def names_in(what: str, value: object, choices: Iterable[str], file: str = "model change",
             allowed: str | None = None) -> list[str]:
    """A name or names (a list, a tuple, any iterable but a mapping; a set in sorted order, so that
    the change reads the same every run), each one of ``choices``; an InputError otherwise."""
    if isinstance(value, str):
        value = [value]
    elif isinstance(value, (set, frozenset)) and all(isinstance(v, str) for v in value):
        value = sorted(value)
    if isinstance(value, (bytes, bytearray, Mapping)) or not isinstance(value, Iterable):
        raise InputError([Problem(file, f"not a {what} or a list of them", value=shown(value),
                                  allowed=f"a name or a list of names of the {what}s")])
    choices = list(choices)
    return [name_in(what, v, choices, file, allowed or f"a {what} of the model") for v in list(value)]


def first_repeat(names: Sequence[object]) -> tuple[str, int, int] | None:
    """The first name given twice, as (name, its position, the position it was first at), counted
    from 1; None when every name is given once (only text is compared)."""
    first: dict[str, int] = {}
    for k, name in enumerate(names):
        if isinstance(name, str):
            if name in first:
                return name, k + 1, first[name] + 1
            first[name] = k
    return None


def distinct_names(what: str, value: object, choices: Iterable[str], file: str = "model change",
                   allowed: str | None = None) -> list[str]:
    """``names_in``, each name at most once: so never more names than ``choices`` (which bounds the
    work a list of names makes); of an iterator at most one name more than that is read."""
    choices = list(choices)
    if isinstance(value, Iterable) and not isinstance(value, (str, bytes, bytearray, Mapping, set, frozenset)):
        given = len(value) if isinstance(value, Sequence) else None
        value = list(itertools.islice(value, len(choices) + 1))
        if len(value) > len(choices):
            raise InputError([Problem(file, f"more {what}s than the model has, each at most once",
                                      value=str(given) if given is not None else f"more than {len(choices)}",
                                      allowed=f"≤ {len(choices)} {what}s, each at most once")])
    names = names_in(what, value, choices, file, allowed)
    repeat = first_repeat(names)
    if repeat is not None:
        raise InputError([Problem(file, f"{what} '{repeat[0]}' given twice (at position {repeat[1]}; "
                                        f"first at position {repeat[2]})", value=repeat[0],
                                  allowed=f"each {what} at most once")])
    return names
