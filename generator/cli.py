"""Command line: ``python -m generator <command>`` (also installed as ``hemospice``).

Every command exits 0 on success, 2 on bad input (a HemospiceError), with the
message on stderr and nothing half-written.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import __version__, compartments, data, units
from .errors import HemospiceError, InputError, Problem
from .fileio import atomic_write_text

RESULTS_DIR = data.PROJECT_ROOT / "results"


def _compartments_for(text: str) -> tuple[str, int]:
    vessel, sep, n = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected VESSEL=N, got {text!r}")
    try:
        return vessel.strip(), int(n)
    except ValueError:
        raise argparse.ArgumentTypeError(f"N must be an integer in {text!r}") from None


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("model")
    g.add_argument("--data", type=Path, default=data.DATA_DIR, help="folder of the data files (default: data/)")
    g.add_argument("--vessels", type=Path, help="vessel table (default: DATA/vessels.csv)")
    g.add_argument("--topology", type=Path, help="vessel tree (default: DATA/topology.csv)")
    g.add_argument("--convention", default=units.DEFAULT_CONVENTION, choices=units.CONVENTIONS,
                   help="unit convention (default: %(default)s; see docs/units.md)")
    g.add_argument("--compartments", type=int, default=1, metavar="N",
                   help="compartments per vessel (default: %(default)s)")
    g.add_argument("--compartments-for", type=_compartments_for, action="append", default=[],
                   metavar="VESSEL=N", help="compartments for one vessel (repeatable)")
    g.add_argument("--valve-set", default="default", help="valve set of data/valve_sets.csv (default: %(default)s)")


def model_from_args(args: argparse.Namespace) -> tuple[data.DataSet, compartments.Options]:
    ds = data.load(args.data, vessels=args.vessels, topology=args.topology)
    options = compartments.Options(args.convention, args.compartments, tuple(args.compartments_for),
                                   args.valve_set)
    compartments.check_options(options, ds)
    return ds, options


def cmd_elements(args: argparse.Namespace) -> int:
    ds, options = model_from_args(args)
    out = args.output or RESULTS_DIR / "elements.csv"
    atomic_write_text(out, compartments.element_table_csv(ds, options))
    print(f"wrote {out} ({options.convention} convention, {len(compartments.element_rows(ds, options))} compartments)")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hemospice", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"hemospice {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    p = sub.add_parser("elements", help="write the element table (R, L, C of every compartment)")
    add_model_arguments(p)
    p.add_argument("-o", "--output", type=Path, help="output CSV (default: results/elements.csv)")
    p.set_defaults(func=cmd_elements)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except HemospiceError as exc:
        print(f"hemospice: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hemospice: interrupted; earlier results are unchanged", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
