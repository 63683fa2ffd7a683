"""The optional extras (pyproject.toml ``[project.optional-dependencies]``): which module comes with
which ``pip install 'hemospice[...]'``, and one check, made before any work, that names the line.

    extras.require(["pyarrow"], "hemospice cohort")   # MissingExtra (exit 2 on the command line)

A module counts as installed when it imports (a broken install is as missing as an absent one).
``MODULES`` is the one table: a new extra adds its modules there (``register``).
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Iterable

from generator.errors import HemospiceError


@dataclass(frozen=True)
class Extra:
    """A module of an optional extra: the extra's name (``pip install 'hemospice[<extra>]'``) and what for."""

    extra: str
    purpose: str


MODULES: dict[str, Extra] = {
    "pandas": Extra("pandas", "DataFrames"),
    "pyarrow": Extra("studies", "Parquet tables"),
    "SALib": Extra("studies", "sensitivity analysis"),
    "distributed": Extra("studies", "the Dask engine"),
    "panel": Extra("serve", "the interactive page"),
}


class MissingExtra(HemospiceError):
    """A module of an optional extra is not installed; the message names the pip line."""


def register(module: str, extra: str, purpose: str) -> None:
    """Add a module of an extra (e.g. ``register("panel", "serve", "the interactive page")``)."""
    MODULES[module] = Extra(extra, purpose)


def installed(module: str) -> bool:
    try:
        importlib.import_module(module)
    except ImportError:
        return False
    return True


def missing(modules: Iterable[str]) -> list[str]:
    """The modules of ``modules`` that do not import, in their order, each once."""
    return [m for m in dict.fromkeys(modules) if not installed(m)]


def require(modules: Iterable[str], who: str) -> None:
    """Raise MissingExtra naming every missing module, what it is for and the pip line of its extra."""
    absent = missing(modules)
    if not absent:
        return
    extras = sorted({MODULES[m].extra for m in absent})
    what = ", ".join(f"{m} ({MODULES[m].purpose})" for m in absent)
    lines = " or ".join(f"pip install 'hemospice[{e}]'" for e in extras)
    raise MissingExtra(f"{who} needs {what}, which {'is' if len(absent) == 1 else 'are'} not installed: {lines}")
