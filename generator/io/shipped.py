"""The shipped scenarios, cohorts and sensitivity studies, found by name (``carotid_stenosis_70``) or path.

A name is the file's stem in ``resources.SCENARIO_DIR`` (scenarios) or ``resources.COHORT_DIR``
(cohorts and sensitivity studies): the repository's ``scenarios/`` and ``cohorts/`` in a checkout,
the package's own copies when installed. Anything that looks like a path (it names an existing
file, holds a folder separator or ends in ``.toml``) is a path, read as given. An unknown name is
refused with the shipped names of its kind and the closest one suggested.
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem, suggest

KINDS = ("scenario", "cohort", "sensitivity study")
_FOLDERS = {"scenario": "SCENARIO_DIR", "cohort": "COHORT_DIR", "sensitivity study": "COHORT_DIR"}
_PLURAL = {"scenario": "scenarios", "cohort": "cohorts", "sensitivity study": "sensitivity studies"}


@dataclass(frozen=True)
class Shipped:
    """One shipped file: its name (the stem), its kind (``category``), its path and its one-line description (its ``name``)."""

    name: str
    category: str  # one of KINDS
    path: Path
    description: str


def _kind_of(folder_kind: str, raw: dict) -> str:
    if folder_kind == "scenario":
        return "scenario"
    return "sensitivity study" if "method" in raw or "outputs" in raw else "cohort"


def catalog(kinds: tuple[str, ...] = KINDS) -> list[Shipped]:
    """Every shipped file of ``kinds``, in name order within each kind (scenarios first)."""
    out = []
    for folder_kind, folder in (("scenario", resources.SCENARIO_DIR), ("cohort", resources.COHORT_DIR)):
        for path in sorted(folder.glob("*.toml")):
            try:
                raw = tomllib.loads(path.read_text(encoding="utf-8"))
            except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):  # shipped: checked by the tests
                raw = {}
            kind = _kind_of(folder_kind, raw)
            if kind in kinds:
                description = " ".join(str(raw.get("name", "")).split())
                out.append(Shipped(path.stem, kind, path, description))
    return sorted(out, key=lambda s: (KINDS.index(s.category), s.name))


def looks_like_path(text: str | os.PathLike) -> bool:
    """A path, not a name: an existing file, a folder separator, or a ``.toml`` ending."""
    s = os.fspath(text)
    return Path(s).is_file() or "/" in s or os.sep in s or (os.altsep or "/") in s or s.endswith(".toml")


def find(text: str | os.PathLike, kind: str = "scenario") -> Path:
    """The file ``text`` names: a path as given, or the shipped file of ``kind`` by its name."""
    shipped = {s.name: s.path for s in catalog((kind,))}
    if looks_like_path(text):
        path = Path(text)
        if not path.exists() and path.suffix == ".toml" and path.stem in shipped:  # scenarios/x.toml, installed
            raise InputError([Problem(str(path), f"no such file; a {kind} of that name is shipped: give its name, "
                                      f"{path.stem!r} ('hemospice scenarios' lists them)", value=str(path))])
        return path
    name = os.fspath(text)
    if name in shipped:
        return shipped[name]
    raise InputError([Problem(f"{kind} {name!r}", f"no such shipped {kind}{suggest(name, shipped)} and no such file "
                              "('hemospice scenarios' lists the shipped ones)", value=name,
                              allowed=", ".join(sorted(shipped)) + f", or the path of a {kind} file (.toml)")])


def listing() -> str:
    """The text of ``hemospice scenarios``: each shipped file's name and description, by kind."""
    lines: list[str] = []
    entries = catalog()
    for kind in KINDS:
        mine = [s for s in entries if s.category == kind]
        if not mine:
            continue
        folder = getattr(resources, _FOLDERS[kind])
        lines += ["" if lines else None, f"{_PLURAL[kind]} ({folder}):"]
        width = max(len(s.name) for s in mine)
        lines += [f"  {s.name:<{width}}  {s.description}" for s in mine]
    return "\n".join(x for x in lines if x is not None) + "\n"
