"""Read-only containers: what makes a model's data, a circuit's layout and a solution's summary
immutable all the way down (docs/architecture.md, "Immutable data").

``FrozenDict`` and ``FrozenList`` are a ``dict`` and a ``list`` whose every changing method raises
``TypeError`` (so ``json.dumps``, ``isinstance(x, dict)``, equality with plain dicts and lists and
pickling to worker processes work as before); ``frozen(value)`` turns a value into its read-only
form all the way down: dicts, lists, sets and numpy arrays (``writeable=False``) inside it too.
A changed copy is made from a plain copy (``dict(x)``, ``list(x)``, ``np.array(x)``) or, for a
model, by ``Model.with_*``. Like a frozen dataclass, these refuse the ordinary ways of changing
them; they cannot stop ``dict.__setitem__(x, ...)`` called on purpose."""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

ADVICE = ("hemospice's models, layouts and results are immutable: change a model with its with_* "
          "methods (a new Model), or change a copy (dict(x), list(x))")


def _refuse(self, *args, **kwargs):
    raise TypeError(f"read-only {type(self).__name__}: {ADVICE}")


class FrozenDict(dict):
    """A read-only dict; its values are made read-only too (``frozen``)."""

    __slots__ = ()

    def __new__(cls, *args, **kwargs):
        self = dict.__new__(cls)
        for key, value in dict(*args, **kwargs).items():
            dict.__setitem__(self, key, frozen(value))
        return self

    def __init__(self, *args, **kwargs):  # filled by __new__: calling it again changes nothing
        pass

    __setitem__ = __delitem__ = clear = pop = popitem = setdefault = update = __ior__ = _refuse

    def __reduce__(self):
        return (FrozenDict, (dict(self),))

    def __repr__(self) -> str:
        return f"FrozenDict({dict.__repr__(self)})"


class FrozenList(list):
    """A read-only list; its items are made read-only too (``frozen``)."""

    __slots__ = ()

    def __new__(cls, iterable=()):
        self = list.__new__(cls)
        list.extend(self, (frozen(x) for x in iterable))
        return self

    def __init__(self, iterable=()):  # filled by __new__: calling it again changes nothing
        pass

    __setitem__ = __delitem__ = __iadd__ = __imul__ = append = extend = insert = pop = remove = clear = \
        sort = reverse = _refuse

    def __reduce__(self):
        return (FrozenList, (list(self),))

    def __repr__(self) -> str:
        return f"FrozenList({list.__repr__(self)})"


def frozen_array(a: np.ndarray) -> np.ndarray:
    """``a`` read-only: itself when it owns its memory (now ``writeable=False``), else a read-only
    copy (a view of memory someone else may still write)."""
    if a.base is None:
        if a.flags.writeable:
            a.setflags(write=False)
        return a
    out = np.array(a)
    out.setflags(write=False)
    return out


_LEAVES: dict[type, bool] = {t: True for t in (str, int, float, bool, complex, bytes, type(None), frozenset)}


def _leaf(kind: type) -> bool:
    """Whether values of ``kind`` are read-only as they are: numbers, strings, the frozen containers
    (read-only all the way down when made), frozen dataclasses (the records: their own fields frozen)."""
    known = _LEAVES.get(kind)
    if known is None:
        params = getattr(kind, "__dataclass_params__", None)
        known = _LEAVES[kind] = kind in (FrozenDict, FrozenList) or (params is not None and params.frozen)
    return known


def frozen(value: Any) -> Any:
    """``value`` in its read-only form all the way down: dict -> FrozenDict, list -> FrozenList,
    set -> frozenset, tuple -> a tuple of frozen items, numpy array -> ``frozen_array``; anything
    else (numbers, strings, frozen dataclasses) as it is."""
    kind = type(value)
    if _leaf(kind):
        return value
    if isinstance(value, dict):
        return FrozenDict(value)
    if isinstance(value, list):
        return FrozenList(value)
    if isinstance(value, tuple):
        if all(_leaf(type(x)) for x in value):
            return value
        items = tuple(frozen(x) for x in value)
        return value if all(a is b for a, b in zip(items, value)) else kind(*items) if hasattr(value, "_fields") \
            else items
    if isinstance(value, set):
        return frozenset(value)
    if isinstance(value, np.ndarray):
        return frozen_array(value)
    return value


def thawed(value: Any) -> Any:
    """A plain, changeable copy of a ``frozen`` value (dicts and lists all the way down)."""
    if isinstance(value, dict):
        return {k: thawed(v) for k, v in value.items()}
    if isinstance(value, list):
        return [thawed(x) for x in value]
    return value


def digest(value: Any) -> str:
    """The SHA-256 of a value's content (mappings by sorted key, sequences in order, numpy arrays by
    dtype, shape and bytes, anything else by type and ``repr``): what a read-only value was when made."""
    h = hashlib.sha256()
    _feed(h, value)
    return h.hexdigest()


def _feed(h, value: Any) -> None:
    if isinstance(value, dict):
        h.update(b"{")
        for key in sorted(value, key=repr):
            _feed(h, key)
            _feed(h, value[key])
        h.update(b"}")
    elif isinstance(value, (list, tuple)):
        h.update(b"[")
        for x in value:
            _feed(h, x)
        h.update(b"]")
    elif isinstance(value, np.ndarray):
        h.update(f"array {value.dtype.str} {value.shape}:".encode())
        h.update(np.ascontiguousarray(value).tobytes())
    else:
        h.update(f"{type(value).__name__} {value!r};".encode())
