"""The argument parser of every command."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from generator import resources
from generator._version import __version__
from generator.cli.arguments import (
    add_engine_arguments, add_experiment_arguments, add_model_arguments, add_overwrite_argument, add_steps_argument,
    DOCS_DIR, number_list, RESULTS_DIR, timeout_seconds,
)
from generator.cli.commands import (
    cmd_calibrate, cmd_cohort, cmd_compare, cmd_elements, cmd_gallery, cmd_generate, cmd_netlists, cmd_physiology,
    cmd_plot, cmd_sensitivity, cmd_simulate, cmd_summarise, cmd_sweep, cmd_validate, cmd_verify,
)
from generator.model.model import MODELS
from generator.run import engines


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hemospice",
        description="A table of human blood vessels turned into a SPICE circuit of the cardiovascular system "
                    "(after Ghasemalizadeh et al.), simulated in ngspice. Run as `python -m generator` or `hemospice`.")
    parser.add_argument("--version", action="version", version=f"hemospice {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    _model_commands(sub)
    _study_and_report_commands(sub)
    _comparison_and_results_commands(sub)
    return parser


def _model_commands(sub) -> None:
    """elements, generate, cohort, sensitivity, netlists, simulate."""
    p = sub.add_parser("elements", help="write the element table (R, L, C of every compartment)")
    add_model_arguments(p)
    p.add_argument("-o", "--output", type=Path, help="output CSV (default: results/elements.csv)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_elements)

    p = sub.add_parser("generate", help="write the SPICE netlist of the model")
    add_model_arguments(p)
    add_experiment_arguments(p)
    p.add_argument("-o", "--output", type=Path,
                   help="netlist path (default: netlists/hemospice_<convention>.cir, or "
                        "netlists/hemospice_physiological.cir)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("cohort", help="a virtual cohort: subjects drawn from a cohort file, simulated, one table")
    p.add_argument("cohort", type=Path, help="cohort file (TOML; cohorts/)")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/cohort/<file>)")
    add_engine_arguments(p)
    p.add_argument("--format", default="parquet", choices=("parquet", "csv"), help="the table's format")
    p.add_argument("--no-figures", action="store_true", help="skip cohort.png")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_cohort)

    p = sub.add_parser("sensitivity", help="global sensitivity (SALib: Sobol or Morris) of outputs to parameters")
    p.add_argument("study", type=Path, help="study file (TOML; cohorts/)")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/sensitivity/<file>)")
    add_engine_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="skip sensitivity.png")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_sensitivity)

    p = sub.add_parser("netlists", help="store each named model's periodic steady state (data/periodic_state/) "
                                        "and write the committed netlists, which start from it")
    p.add_argument("--output-dir", type=Path, default=None, help="folder of the netlists (default: netlists/)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_netlists)

    p = sub.add_parser("simulate", help="simulate the model to periodic steady state; write results/")
    add_model_arguments(p)
    add_steps_argument(p)
    p.add_argument("--backend", default="ngspice", choices=engines.BACKENDS,
                   help="ngspice command line (default) or PySpice in-process")
    p.add_argument("--results", type=Path, default=RESULTS_DIR, help="results folder (default: results/)")
    p.add_argument("--timeout", type=timeout_seconds, default=engines.DEFAULT_TIMEOUT_S,
                   help=f"seconds allowed per simulator run, {engines.TIMEOUT_RANGE.text()} (default: %(default)s)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.add_argument("--waveforms", default="sites", choices=("sites", "all"),
                   help="waveforms.csv: the named sites, in columns with units (default), or every node")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_simulate)


def _study_and_report_commands(sub) -> None:
    """calibrate, validate, gallery, physiology, verify."""
    p = sub.add_parser("calibrate", help="fit the values the paper leaves open to its targets")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("--model", default="paper", choices=MODELS,
                   help="paper (its targets, data/paper_targets.csv) or physiological (data/physiological/targets.csv)")
    p.add_argument("--write", action="store_true", help="write the fitted values into the data files")
    add_engine_arguments(p, "worker processes for the Jacobian's columns (local engine, or the local Dask cluster; "
                            "default: the cores; 1 with the local engine: all in this process)")
    p.set_defaults(func=cmd_calibrate)

    p = sub.add_parser("validate", help="write docs/validation.md: the paper's targets against fresh runs")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "validation.md")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("gallery", help="write docs/gallery.md: every scenario on both models, beside published figures")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "gallery.md")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_gallery)

    p = sub.add_parser("physiology", help="write docs/physiology.md: the physiological model against physiology")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "physiology.md")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_physiology)

    p = sub.add_parser("verify", help="write docs/verification.md: analytic, conservation, impedance, gnucap")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "verification.md")
    p.add_argument("--quick", action="store_true", help="skip the default-model compartment study")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_verify)


def _comparison_and_results_commands(sub) -> None:
    """compare, sweep, summarise, plot."""
    p = sub.add_parser("compare", help="simulate a scenario against its base model; write a comparison")
    p.add_argument("scenario", type=Path, help="scenario file (TOML; gallery in scenarios/)")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("--results", type=Path, help="output folder (default: results/compare/<scenario>)")
    p.add_argument("--no-figures", action="store_true", help="skip the figure")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    p.add_argument("--model", default="paper", choices=MODELS, help="the base model (default: %(default)s)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("sweep", help="run a scenario over a grid of one or two parameters, in parallel")
    p.add_argument("scenario", type=Path, help="scenario file (TOML)")
    p.add_argument("--parameter", required=True, help="key path in the scenario, e.g. stenosis.0.area_reduction_percent")
    p.add_argument("--values", required=True, type=number_list, help="comma-separated values")
    p.add_argument("--parameter2", help="a second key path (two-parameter grid)")
    p.add_argument("--values2", type=number_list, help="its comma-separated values")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("--results", type=Path, help="output folder (default: results/sweep/<scenario>)")
    add_engine_arguments(p)
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("summarise", help="print the key numbers of a results folder")
    add_results_folder_arguments(p)
    p.add_argument("--json", action="store_true", help="print the whole summary.json")
    p.set_defaults(func=cmd_summarise)

    p = sub.add_parser("plot", help="redraw the figures of a results folder")
    add_results_folder_arguments(p)
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files")
    p.set_defaults(func=cmd_plot)


def add_results_folder_arguments(p: argparse.ArgumentParser) -> None:
    """The results folder a command reads: positional (``summarise results/x``) or ``--results``, not both."""
    p.add_argument("results_folder", nargs="?", type=Path, metavar="RESULTS",
                   help="results folder (default: results/; or --results)")
    p.add_argument("--results", type=Path, default=None, help="results folder, as RESULTS")
    p.set_defaults(resolve_results=functools.partial(_results_folder, p))


def _results_folder(p: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    if args.results_folder is not None and args.results is not None and args.results_folder != args.results:
        p.error(f"the results folder is given twice: {args.results_folder} and --results {args.results}")
    args.results = args.results_folder or args.results or RESULTS_DIR
