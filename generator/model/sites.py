"""Abbreviations of site names (data/site_aliases.csv: ``LV``, ``RV``, ``LA``, ``RA``, ``PA``, ``Ao``, ...),
wherever the API names a site or chamber (``Solution.pressure_mmhg``, ``flow_ml_s``, ``volume_ml``,
``plot``, the sites of ``compare`` and ``sweep``). An abbreviation matches in any case (``lv``, ``Lv``);
a site's own name always wins; an abbreviation whose site a call does not take is named in its error.

The file's ``site`` is a site's name, or ``<root>`` (``ROOT``): the tree's root, its one vessel without a
parent, whatever its name (Table 1's ``asc_aorta``, a user tree's own: docs/trees.md). ``Ao`` and ``aorta``
are the root's, so they name the aorta on any tree; ``AoR`` is the node ``aortic_root``, the aortic valve's
outlet (the root's inlet), on every tree.
"""

from __future__ import annotations

import re
from dataclasses import replace
from functools import lru_cache
from pathlib import Path
from typing import Iterable

from generator import resources
from generator.errors import InputError, Problem
from generator.io.csvschema import Column, check_name, read_table
from generator.model.tables.tree import ROOT_VESSEL as TABLE1_ROOT

ROOT = "<root>"  # a site of data/site_aliases.csv: the tree's root vessel, whatever its name
COLUMNS = (Column("alias", "str"), Column("site", "str"), Column("meaning", "str"), Column("source", "str"))
ALIAS_PATTERN = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,15}$")


@lru_cache(maxsize=4)
def aliases(path: Path = resources.SITE_ALIASES) -> dict[str, tuple[str, str]]:
    """Lower-case abbreviation -> (site, meaning), from ``path`` (a site may be ``ROOT``, the tree's root);
    a bad file raises InputError."""
    problems: list[Problem] = []
    table = read_table(Path(path), COLUMNS, problems)
    named = [row for row in table.rows if row.get("site") != ROOT]
    check_name(replace(table, rows=named), "site", problems)
    out: dict[str, tuple[str, str]] = {}
    for row in table.rows:
        alias = row["alias"]
        if alias is not None and not ALIAS_PATTERN.match(str(alias)):
            problems.append(Problem(table.path, "not a valid abbreviation", int(row["_row"]), "alias", str(alias),
                                    allowed="a letter, then up to 15 letters, digits or _"))
        elif alias is not None and str(alias).lower() in out:
            problems.append(Problem(table.path, "duplicate alias (in any case)", int(row["_row"]), "alias", str(alias)))
        elif None not in (alias, row["site"], row["meaning"], row["source"]):
            out[str(alias).lower()] = (str(row["site"]), str(row["meaning"]))
    if problems:
        raise InputError(problems)
    return out


def resolve(name: object, known: Iterable[str], root: str | None = None) -> object:
    """``name`` itself when it is a known site (or no text); else the site its abbreviation stands
    for (``ROOT``: ``root``, the tree's root vessel), when that site is known; else ``name`` unchanged
    (the caller refuses it, with ``note``)."""
    if not isinstance(name, str):
        return name
    known = set(known)
    if name in known:
        return name
    site = aliases().get(name.lower(), (None, ""))[0]
    site = root if site == ROOT else site
    return site if site in known else name


def note(name: object, root: str | None = None) -> str:
    """For an error: what an abbreviation stands for ('; LV is left_ventricle, the left ventricle';
    '; Ao is the tree's root (root), the aorta ...'), or '' for a name that is none."""
    if name == TABLE1_ROOT and root is not None and root != TABLE1_ROOT:  # a notebook or scenario of Table 1's tree
        return f"; {name} is Table 1's root vessel, not this tree's: its root is {root} (Ao names the root on any tree)"
    hit = aliases().get(str(name).lower()) if isinstance(name, str) else None
    if hit and hit[0] == ROOT:
        return f"; {name} is the tree's root{f' ({root})' if root else ''}, the {hit[1]}"
    return f"; {name} is {hit[0]}, the {hit[1]}" if hit else ""
