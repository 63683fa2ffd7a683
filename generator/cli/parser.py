"""The argument parser of every command."""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

from generator import resources
from generator._version import __version__
from generator.cli.arguments import (
    add_engine_arguments, add_experiment_arguments, add_model_arguments, add_overwrite_argument, add_steps_argument,
    data_folder, DATA_HELP, DOCS_DIR, number_list, NumberLists, RESULTS_DIR, timeout_seconds,
)
from generator.cli.commands import (
    cmd_calibrate, cmd_cohort, cmd_compare, cmd_elements, cmd_export, cmd_gallery, cmd_generate, cmd_import,
    cmd_netlists, cmd_physiology, cmd_plot, cmd_scenarios, cmd_sensitivity, cmd_simulate, cmd_summarise, cmd_sweep,
    cmd_validate, cmd_verify,
)
from generator.cli.serve import add_serve_command
from generator.model import parameter_paths, units
from generator.model.model import MODELS
from generator.run import engines


# the commands that rewrite this repository's own docs/, data/ and netlists/: apart in --help (listed in
# its epilog, not among a user's commands) and refused from an installed package (cmd_* via
# commands.need_checkout); calibrate --write too
MAINTENANCE = {
    "validate": "write docs/validation.md: the paper's targets against fresh runs",
    "verify": "write docs/verification.md: analytic, conservation, impedance, gnucap",
    "physiology": "write docs/physiology.md: the physiological model against physiology",
    "gallery": "write docs/gallery.md: every scenario on both models, beside published figures",
    "netlists": "store each named model's periodic steady state (data/periodic_state/) and write the committed "
                "netlists, which start from it",
}


def build_parser() -> argparse.ArgumentParser:
    width = max(map(len, MAINTENANCE)) + 2
    parser = argparse.ArgumentParser(
        prog="hemospice", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="A table of human blood vessels turned into a SPICE circuit of the cardiovascular system\n"
                    "(after Ghasemalizadeh et al.), simulated in ngspice. Run as `python -m generator` or `hemospice`.\n"
                    "A scenario, cohort or sensitivity study is a file or a shipped one's name (hemospice scenarios).",
        epilog="repository maintenance (in a source checkout only: they rewrite its docs/, data/ and netlists/;\n"
               "also calibrate --write):\n" + "\n".join(f"  {n:<{width}}{h}" for n, h in MAINTENANCE.items()))
    parser.add_argument("--version", action="version", version=f"hemospice {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    _model_commands(sub)
    _study_and_report_commands(sub)
    _comparison_and_results_commands(sub)
    add_serve_command(sub)
    return parser


def _maintenance_parser(sub, name: str) -> argparse.ArgumentParser:
    """A maintenance command: no ``help`` (so not listed among a user's commands), its text as description."""
    return sub.add_parser(name, description=MAINTENANCE[name] + " (repository maintenance: a source checkout only)")


def _import_tree_arguments(p) -> None:
    """``hemospice import``'s --tree and the options that go only with it."""
    p.add_argument("--tree", type=Path, metavar="DIR", help="write a hemospice tree folder (vessels inverted from R, L, "
                   "C; RCR outlets as beds) that --data DIR takes (docs/svzerod.md, 'Import into a model')")
    p.add_argument("--convention", choices=units.CONVENTIONS, default=None,
                   help="with --tree: the convention of the file's inductances (default: the file's "
                        "hemospice.convention, else consistent: physical, as svZeroDSolver's files hold them)")
    p.add_argument("--inertance-law", default=None, metavar="LAW",
                   help="with --tree: the law the file's L were made by, paper (9 rho l / 4 A), poiseuille (rho l / A) "
                        "or womersley (the physiological model's, at the inflow's heart rate) (default: by the file's "
                        "hemospice.model, paper or womersley, else poiseuille, as SimVascular writes them)")


def _model_commands(sub) -> None:
    """elements, generate, cohort, sensitivity, netlists, simulate."""
    p = sub.add_parser("elements", help="write the element table (R, L, C of every compartment)")
    add_model_arguments(p)
    p.add_argument("-o", "--output", type=Path, help="output CSV (default: results/elements.csv)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_elements)

    p = sub.add_parser("export", help="write the model for another tool: svZeroDSolver (docs/svzerod.md)")
    add_model_arguments(p)
    p.add_argument("--format", required=True, choices=("svzerod",), help="svzerod: svZeroDSolver's JSON configuration")
    p.add_argument("-o", "--output", type=Path, help="output file (default: standard output)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_export)

    p = sub.add_parser("import", help="read another tool's file into a SPICE deck or a tree folder (--tree): "
                                      "svZeroDSolver (docs/svzerod.md)")
    p.add_argument("file", type=Path, help="the file to read (an svZeroDSolver JSON configuration)")
    p.add_argument("--format", required=True, choices=("svzerod",), help="svzerod: svZeroDSolver's JSON configuration")
    p.add_argument("-o", "--output", type=Path, help="the deck to write (default: the file's name with .cir, here; "
                   "with --tree: no deck unless -o is given)")
    _import_tree_arguments(p)
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_import)

    p = sub.add_parser("generate", help="write the SPICE netlist of the model")
    add_model_arguments(p)
    add_experiment_arguments(p)
    p.add_argument("-o", "--output", type=Path,
                   help="netlist path (default: netlists/hemospice_<convention>.cir, or "
                        "netlists/hemospice_physiological.cir)")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("cohort", help="a virtual cohort: subjects drawn from a cohort file, simulated, one table",
                       description="A virtual cohort: subjects drawn from a cohort file, simulated, one table. "
                                   "The model is the cohort file's own (its model = \"...\"): no --model.")
    p.add_argument("cohort", help="cohort file (TOML) or a shipped cohort's name (healthy_adults; hemospice scenarios)")
    add_fixed_model_argument(p, "the cohort file's")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/cohort/<file>)")
    add_engine_arguments(p)
    p.add_argument("--format", default="parquet", choices=("parquet", "csv"), help="the table's format")
    p.add_argument("--no-figures", action="store_true", help="skip cohort.png")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_cohort)

    p = sub.add_parser("sensitivity", help="global sensitivity (SALib: Sobol or Morris) of outputs to parameters",
                       description="Global sensitivity (SALib: Sobol or Morris) of outputs to parameters. "
                                   "The model is the study file's own (its model = \"...\"): no --model.")
    p.add_argument("study", help="study file (TOML) or a shipped study's name (sensitivity_physiological)")
    add_fixed_model_argument(p, "the study file's")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/sensitivity/<file>)")
    add_engine_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="skip sensitivity.png")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_sensitivity)

    p = _maintenance_parser(sub, "netlists")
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
    p.add_argument("--data", type=data_folder, default=resources.DATA_DIR, help=DATA_HELP)
    p.add_argument("--model", default="paper", choices=MODELS,
                   help="paper (its targets, data/paper_targets.csv) or physiological (data/physiological/targets.csv)")
    p.add_argument("--write", action="store_true",
                   help="write the fitted values into the data files (repository maintenance: refused for the "
                        "data inside an installed package)")
    add_engine_arguments(p, "worker processes for the Jacobian's columns (local engine, or the local Dask cluster; "
                            "default: the cores; 1 with the local engine: all in this process)")
    p.set_defaults(func=cmd_calibrate)

    p = _maintenance_parser(sub, "validate")
    p.add_argument("--data", type=data_folder, default=resources.DATA_DIR, help=DATA_HELP)
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "validation.md")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_validate)

    p = _maintenance_parser(sub, "gallery")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "gallery.md")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_gallery)

    p = _maintenance_parser(sub, "physiology")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "physiology.md")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_physiology)

    p = _maintenance_parser(sub, "verify")
    p.add_argument("--data", type=data_folder, default=resources.DATA_DIR, help=DATA_HELP)
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "verification.md")
    p.add_argument("--quick", action="store_true", help="skip the default-model compartment study")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_verify)


def _comparison_and_results_commands(sub) -> None:
    """compare, sweep, summarise, plot."""
    p = sub.add_parser("compare", help="simulate a scenario against its base model; write a comparison")
    p.add_argument("scenario", help=SCENARIO_HELP)
    add_model_arguments(p)
    p.add_argument("--results", type=Path, help="output folder (default: results/compare/<scenario>)")
    p.add_argument("--no-figures", action="store_true", help="skip the figure")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("sweep", help="run a scenario over a grid of one or two parameters, in parallel",
                       epilog="parameter paths (one grammar with hs.sweep and cohort files; "
                              "generator/model/parameter_paths.py): " + ", ".join(parameter_paths.FORMS))
    p.add_argument("scenario", help=SCENARIO_HELP)
    p.add_argument("--parameter", required=True,
                   help="a parameter path (generator/model/parameter_paths.py), e.g. "
                        "stenosis.r_int_carotid.area_reduction_percent: a number of the scenario's changes, or any "
                        "model parameter on top of them (heart_rate_hz, vessel.thoracic_aorta.youngs_modulus_mpa)")
    p.add_argument("--values", required=True, nargs="+", type=number_list, action=NumberLists,
                   help="its values, comma- or space-separated (0,50,70 or 0 50 70)")
    p.add_argument("--parameter2", help="a second parameter path (two-parameter grid)")
    p.add_argument("--values2", nargs="+", type=number_list, action=NumberLists, help="its values, as --values")
    add_model_arguments(p)
    p.add_argument("--results", type=Path, help="output folder (default: results/sweep/<scenario>)")
    add_engine_arguments(p)
    add_overwrite_argument(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("scenarios", help="list the shipped scenarios, cohorts and sensitivity studies, by name")
    p.set_defaults(func=cmd_scenarios)

    p = sub.add_parser("summarise", help="print the key numbers of a results folder")
    add_results_folder_arguments(p)
    p.add_argument("--json", action="store_true", help="print the whole summary.json")
    p.set_defaults(func=cmd_summarise)

    p = sub.add_parser("plot", help="redraw the figures of a results folder")
    add_results_folder_arguments(p)
    p.add_argument("--data", type=data_folder, default=resources.DATA_DIR, help=DATA_HELP)
    add_fixed_model_argument(p, "the results folder's")
    p.set_defaults(func=cmd_plot)


SCENARIO_HELP = ("scenario file (TOML) or a shipped scenario's name (carotid_stenosis_70; hemospice scenarios); "
                 "its [model] table's choices apply over the model options")


def add_fixed_model_argument(p: argparse.ArgumentParser, whose: str) -> None:
    """``--model`` where the model is fixed by a file: refused with a message, not 'unrecognized arguments'."""
    p.add_argument("--model", default=None, metavar="MODEL", help=f"not taken: the model is {whose} own")
    p.set_defaults(fixed_model=whose)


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
