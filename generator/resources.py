"""Where the files that ship with hemospice are: data, scenarios, cohorts, the diode library, the summary's schema.

In a source checkout they are the repository's own top-level folders (``data/``,
``scenarios/``, ``cohorts/``, ``models/diodes.lib``, ``netlists/``); in an installed package
(``pip install .``) ``setup.py`` copies them into ``generator/_resources/``.
Nothing here reads a file: this module only names paths.

Output folders are never here: the command line writes into the current folder
(``results/``) unless told otherwise, and library functions take their output path
as an argument.
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
#: the JSON Schema (draft 2020-12) of summary.json, package data in a checkout and an installed package alike
SUMMARY_SCHEMA = PACKAGE_DIR / "schemas" / "summary.schema.json"
_CHECKOUT = PACKAGE_DIR.parent
_INSTALLED = PACKAGE_DIR / "_resources"


def _is_checkout(root: Path) -> bool:
    return (root / "pyproject.toml").is_file() and (root / "data" / "vessels.csv").is_file()


#: the source checkout, or None when running from an installed package
CHECKOUT: Path | None = _CHECKOUT if _is_checkout(_CHECKOUT) else None
_ROOT = CHECKOUT if CHECKOUT is not None else _INSTALLED

DATA_DIR = _ROOT / "data"
PHYSIOLOGICAL_DIR = DATA_DIR / "physiological"  # the physiological model's own files (an overlay)
TREES_DIR = DATA_DIR / "trees"  # other trees in data/'s format, by name for --data (adan56; docs/trees.md)
SCENARIO_DIR = _ROOT / "scenarios"
COHORT_DIR = _ROOT / "cohorts"  # cohort and sensitivity-study files (hemospice cohort / sensitivity NAME)
DIODE_LIBRARY = _ROOT / "models" / "diodes.lib"
TARGETS_FILE = DATA_DIR / "paper_targets.csv"
SITE_ALIASES = DATA_DIR / "site_aliases.csv"  # LV, RV, LA, RA, PA, Ao: the site names they stand for
REFERENCE_BANDS = DATA_DIR / "cohorts" / "reference_bands.csv"  # published values by age, for cohorts
