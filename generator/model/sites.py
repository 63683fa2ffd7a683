"""Abbreviations of site names (data/site_aliases.csv: ``LV``, ``RV``, ``LA``, ``RA``, ``PA``, ``Ao``, ...),
wherever the API names a site or chamber (``Solution.pressure_mmhg``, ``flow_ml_s``, ``volume_ml``,
``plot``, the sites of ``compare`` and ``sweep``). An abbreviation matches in any case (``lv``, ``Lv``);
a site's own name always wins; an abbreviation whose site a call does not take is named in its error.
"""

from __future__ import annotations

import re
from functools import lru_cache
from pathlib import Path
from typing import Iterable

from generator import resources
from generator.errors import InputError, Problem
from generator.io.csvschema import Column, check_name, read_table

COLUMNS = (Column("alias", "str"), Column("site", "str"), Column("meaning", "str"), Column("source", "str"))
ALIAS_PATTERN = re.compile(r"^[A-Za-z][A-Za-z0-9_]{0,15}$")


@lru_cache(maxsize=4)
def aliases(path: Path = resources.SITE_ALIASES) -> dict[str, tuple[str, str]]:
    """Lower-case abbreviation -> (site, meaning), from ``path``; a bad file raises InputError."""
    problems: list[Problem] = []
    table = read_table(Path(path), COLUMNS, problems)
    check_name(table, "site", problems)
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


def resolve(name: object, known: Iterable[str]) -> object:
    """``name`` itself when it is a known site (or no text); else the site its abbreviation stands
    for, when that site is known; else ``name`` unchanged (the caller refuses it, with ``note``)."""
    if not isinstance(name, str):
        return name
    known = set(known)
    if name in known:
        return name
    site = aliases().get(name.lower(), (None, ""))[0]
    return site if site in known else name


def note(name: object) -> str:
    """For an error: what an abbreviation stands for ('; LV is left_ventricle, the left ventricle'),
    or '' for a name that is none."""
    hit = aliases().get(str(name).lower()) if isinstance(name, str) else None
    return f"; {name} is {hit[0]}, the {hit[1]}" if hit else ""
