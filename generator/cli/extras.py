"""What each command needs of the optional extras, checked before any work (``check``): a command that
would fail on a missing module half-way (``cohort`` without pyarrow simulated every subject, then
died with exit 3) stops at once with exit 2 and the ``pip install 'hemospice[...]'`` line.

``NEEDS`` maps a command to a function of its arguments that gives the modules it will import
(``generator.extras.MODULES`` says which extra brings each); a new command registers its own
(``register("serve", lambda args: ["panel"])``).
"""

from __future__ import annotations

import argparse
from typing import Callable

from generator import extras

Needs = Callable[[argparse.Namespace], list[str]]


def _engine(args: argparse.Namespace) -> list[str]:
    """The Dask engine (``--engine dask`` or ``--scheduler``) needs distributed."""
    dask = getattr(args, "engine", None) == "dask" or getattr(args, "scheduler", None) is not None
    return ["distributed"] if dask else []


NEEDS: dict[str, Needs] = {
    "cohort": lambda args: ["pyarrow"],  # its parts are Parquet whatever --format says
    "sensitivity": lambda args: ["SALib", "pyarrow"],  # the samples and indices; runs.parquet
    "serve": lambda args: ["panel"],  # the interactive page
}


def register(command: str, needs: Needs) -> None:
    NEEDS[command] = needs


def check(args: argparse.Namespace) -> None:
    """Raise ``extras.MissingExtra`` (exit 2) when a module the command will need does not import."""
    need = NEEDS.get(args.command, lambda a: [])
    extras.require([*need(args), *_engine(args)], f"hemospice {args.command}")
