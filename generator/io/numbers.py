"""Numbers as people write them: the one reading of a number in a file or an argument, and the one
rule for a number the Python API is given.

Text (a CSV cell, a command-line argument, a sweep path's index) is a number only when it is a plain
ASCII decimal: an optional sign, digits with an optional fraction, an optional exponent (``12``,
``-0.5``, ``.5``, ``1.5e-3``). Python's ``int()`` and ``float()`` accept more (``1_0`` as 10,
Arabic-Indic ``٣`` and full-width ``１`` digits, blanks around, ``inf``, ``nan``); none of that is a
number here (a CSV cell is stripped as a cell; an argument is not: ``--beats ' 5'`` is refused). ``inf``,
``nan`` and a decimal too large for a float are refused as "not a finite number". A message shows a
number as written (``WrittenInt``: ``-0``, not ``0``; a cell's text, not its float).

A value of the API (``Model.with_*``, a scenario's or cohort's TOML value) is a real number when it is
an int, a float, a NumPy integer or floating scalar or 0-d array, a ``Fraction`` or a ``Decimal``:
converted to float once, here. A bool, text, None, a complex number, a NumPy timedelta64 or any
container is refused, whatever it would convert to, and so is a value whose own ``float()`` raises
(whatever it raises, MemoryError and RecursionError too: "not a real number (its float() raised
KeyError)"). TOML numbers follow TOML's own grammar (``tomllib``: no other digits than
ASCII; ``1_000`` is TOML's digit separator), and a TOML string is never read as a number.
"""

from __future__ import annotations

import decimal
import fractions
import math
import numbers
import re
import reprlib

import numpy as np

DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
INTEGER = re.compile(r"[+-]?[0-9]+")
NON_FINITE = {"inf", "+inf", "-inf", "infinity", "+infinity", "-infinity", "nan", "+nan", "-nan"}
DECIMAL_RULE = "an ASCII decimal number (12, -0.5, 1.5e-3)"
MAX_DIGITS = 4300  # Python's own limit of int() on text (sys.get_int_max_str_digits)
EXACT_REAL = (int, float, fractions.Fraction, decimal.Decimal)  # whose float() failing means not finite
NOT_REAL = (np.timedelta64,)  # a NumPy integer subclass that is a duration, not a number


class NotANumber(ValueError):
    """Text or a value that is not a number of ours; ``reason`` is the start of the message
    ("not a number", "not a finite number", "not a real number (a str)")."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def decimal_number(text: str) -> float:
    """The float of a plain ASCII decimal ``text`` (blanks around it are not part of it and are refused
    with it: callers strip a cell first); NotANumber otherwise."""
    if not isinstance(text, str):
        raise NotANumber("not a number")
    if text.lower() in NON_FINITE:
        raise NotANumber("not a finite number")
    if DECIMAL.fullmatch(text) is None:
        raise NotANumber("not a number")
    x = float(text)  # a decimal too long for a float is inf: not finite
    if not math.isfinite(x):
        raise NotANumber("not a finite number")
    return x


def integer_number(text: str) -> int:
    """The int of a whole number in ASCII digits with an optional sign; NotANumber otherwise."""
    if not isinstance(text, str) or INTEGER.fullmatch(text) is None or len(text) > MAX_DIGITS:
        raise NotANumber("not a number")
    return int(text)


class WrittenInt(int):
    """An int that remembers the text it was read from (``written``: ``-0``, ``+100``, ``007``), so that a
    message about it shows it as given (``shown``). It converts (``int()``, ``whole_number``) to a plain int,
    and prints (``str``, ``format``) as one: nothing but a message sees the text."""

    def __new__(cls, written: str):
        self = super().__new__(cls, integer_number(written))
        self.written = written
        return self

    def __reduce__(self):
        return (WrittenInt, (self.written,))


def kind_of(value: object) -> str:
    """What a value is, as a message says it: ``a str``, ``a list``, ``None``."""
    if value is None:
        return "None"
    name = type(value).__name__
    return f"{'an' if name[:1].lower() in 'aeiou' else 'a'} {name}"


def real_number(value: object) -> float:
    """``value`` as a finite float under the API's one rule (the module's docstring); NotANumber,
    whose reason says why, otherwise."""
    if isinstance(value, (bool, np.bool_)):
        raise NotANumber(f"not a real number ({kind_of(value)})")
    if isinstance(value, np.ndarray):
        if value.ndim != 0 or value.dtype.kind not in "iuf":
            raise NotANumber(f"not a real number (an array of shape {value.shape}, dtype {value.dtype})")
        value = value[()]
    if not isinstance(value, (numbers.Real, decimal.Decimal)) or isinstance(value, NOT_REAL):
        raise NotANumber(f"not a real number ({kind_of(value)})")
    try:
        x = float(value)
    except Exception as exc:  # noqa: BLE001 (any exception of a value's own __float__ is the value's fault)
        if type(value) in EXACT_REAL or isinstance(value, np.number):  # a signalling NaN, 10**400, Fraction(10**400)
            raise NotANumber("not a finite number") from None
        raise NotANumber(f"not a real number (its float() raised {type(exc).__name__})") from None
    if type(x) is not float:  # __float__ of a subclass may return a float subclass: kept out of the model
        x = float.__float__(x)
    if not math.isfinite(x):
        raise NotANumber("not a finite number")
    return x


def whole_number(value: object) -> int:
    """``value`` as an int when it is a whole number of Python or NumPy (not a bool, not a float
    however whole: a count is written as one); NotANumber otherwise."""
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu":
        value = value[()]
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral) or isinstance(value, NOT_REAL):
        raise NotANumber(f"not a whole number ({kind_of(value)})")
    try:
        n = int(value)
    except Exception as exc:  # noqa: BLE001 (any exception of a value's own __int__ is the value's fault)
        raise NotANumber(f"not a whole number (its int() raised {type(exc).__name__})") from None
    return int.__index__(n) if type(n) is not int else n


def shown(value: object, limit: int = 60) -> str:
    """``value`` as a message shows it: as given (a float by ``repr``, a container by ``reprlib``, so that
    neither a deep nor a long one costs more than its first items), cut to ``limit`` characters."""
    try:
        if isinstance(value, WrittenInt):
            text = value.written
        elif isinstance(value, float):
            text = repr(float(value))
        elif isinstance(value, (str, numbers.Number, decimal.Decimal, np.generic, np.ndarray)):
            text = str(value)
        else:
            text = reprlib.repr(value)
    except ValueError:  # an int beyond Python's 4300 digits of text
        text = f"a whole number of {value.bit_length()} bits" if isinstance(value, int) else kind_of(value)
    except Exception:  # noqa: BLE001 (a value whose own str() fails is still named)
        text = kind_of(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."
