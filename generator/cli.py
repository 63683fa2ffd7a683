"""Command line: ``python -m generator <command>`` (also installed as ``hemospice``).

Every command exits with one of ``Exit`` (the one list of exit codes; the README's "Exit codes"
says the same, and a test checks that they agree): 0 done, 2 on bad input (a HemospiceError) with
the message on stderr and nothing half-written.
"""

from __future__ import annotations

import argparse
import enum
import json
import os
import sys
from pathlib import Path

from generator import resources
from generator._version import __version__
from generator.errors import HemospiceError, InputError, Problem
from generator.io.files import atomic_write_text
from generator.model import units, variants
from generator.model.model import MODELS, Model
from generator.model.options import Experiment
from generator.run import engines

class Exit(enum.IntEnum):
    """The exit codes of every command (README, "Exit codes")."""

    DONE = 0
    CHECK_FAILED = 1  # compare/gallery --check with an unmet direction, failed sweep points or cohort subjects
    BAD_INPUT = 2  # bad input or a simulator failure: one message naming file, row, column, value, range
    BUG = 3  # an internal error: one line, and the path of the kept traceback
    NOT_STEADY = 4  # simulate (or some cohort subjects) did not reach the periodic steady state
    SIGNAL_BASE = 128  # 128 + N: stopped by signal N (SIGTERM, SIGHUP)
    INTERRUPTED = 130  # Ctrl-C


RESULTS_DIR = Path("results")  # in the current folder
_BASE = resources.CHECKOUT or Path(".")  # a checkout's own folders; else the current folder
NETLIST_DIR = _BASE / "netlists"
DOCS_DIR = _BASE / "docs"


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
    g.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    g.add_argument("--vessels", type=Path, help="vessel table (default: DATA/vessels.csv)")
    g.add_argument("--topology", type=Path, help="vessel tree (default: DATA/topology.csv)")
    g.add_argument("--model", default="paper", choices=MODELS,
                   help="paper (the default: the paper's circuit) or physiological (per-bed Windkessels, "
                        "elastance ventricles; docs/physiology.md)")
    g.add_argument("--convention", default=None, choices=units.CONVENTIONS,
                   help="unit convention (default: paper for the paper model, consistent for the physiological "
                        "one; see docs/units.md)")
    g.add_argument("--compartments", type=int, default=1, metavar="N",
                   help="compartments per vessel (default: %(default)s)")
    g.add_argument("--compartments-for", type=_compartments_for, action="append", default=[],
                   metavar="VESSEL=N", help="compartments for one vessel (repeatable)")
    g.add_argument("--valve-set", default="default", help="valve set of data/valve_sets.csv (default: %(default)s)")


def model_from_args(args: argparse.Namespace, **options) -> Model:
    """The one way the command line turns its arguments into a model: ``--model`` (the variant), ``--data``
    and the options of ``add_model_arguments`` where the command has them, ``options`` over them."""
    named = [v for v, _ in getattr(args, "compartments_for", [])]
    twice = sorted({v for v in named if named.count(v) > 1})
    if twice:
        raise InputError([Problem("option --compartments-for", "a vessel given twice", value=", ".join(twice))])
    variant = variants.named(getattr(args, "model", variants.DEFAULT.name))
    given = {"vessels": getattr(args, "vessels", None), "topology": getattr(args, "topology", None),
             "convention": getattr(args, "convention", None) or variant.default_convention,
             "valve_set": getattr(args, "valve_set", None), "compartments": getattr(args, "compartments", None),
             "compartments_for": tuple(getattr(args, "compartments_for", ()))}
    given.update(options)
    return Model.of_variant(variant, args.data, **{k: v for k, v in given.items() if v is not None})


def add_experiment_arguments(p: argparse.ArgumentParser, beats: int = 10) -> None:
    g = p.add_argument_group("experiment")
    g.add_argument("--beats", type=int, default=beats, help="beats in the PWL sources and .tran (default: %(default)s)")
    g.add_argument("--steps-per-beat", type=int, default=None,
                   help="output step and largest time step = period / N (default: 500 for the paper "
                        "convention, 4000 for consistent)")


def default_netlist_path(convention: str) -> Path:
    return NETLIST_DIR / f"hemospice_{convention}.cir"


def netlist_text(model: Model, experiment: Experiment, out: Path) -> str:
    """The checked netlist for ``out``: its .include is relative to the netlist's own folder."""
    from generator.netlist import assemble

    return assemble.deck(model, experiment, Path(out).resolve().parent)


def cmd_generate(args: argparse.Namespace) -> int:
    model = model_from_args(args)
    experiment = Experiment(args.beats, args.steps_per_beat)
    out = args.output or default_netlist_path(netlist_name(model))
    atomic_write_text(out, netlist_text(model, experiment, out))
    print(f"wrote {out}")
    return Exit.DONE


def netlist_name(model: Model) -> str:
    """The name of a model's committed deck (``Variant.identity``)."""
    return model.identity


def cmd_simulate(args: argparse.Namespace) -> int:
    from generator.simulation.solution import key_table, simulate

    model = model_from_args(args)
    sol = simulate(model, backend=args.backend, steps_per_beat=args.steps_per_beat, timeout_s=args.timeout,
                   progress=True)
    sol.save(args.results, figures=not args.no_figures)
    print(key_table(sol.summary, _target_bands(sol.summary)))
    print(f"results in {args.results}: summary.json, waveforms.csv, deck.cir"
          + (", figures (*.png)" if not args.no_figures else ""))
    if not sol.summary["steady_state"]:
        print(f"hemospice: warning: the periodic steady state was not reached (largest beat-to-beat change "
              f"{sol.summary['max_beat_change_mmhg']:.3f} mmHg); the results are of the last beat simulated",
              file=sys.stderr)
        return Exit.NOT_STEADY
    return Exit.DONE


def _target_bands(summary: dict) -> dict[str, tuple[float, float]]:
    """The target bands of the model's variant for the key table (none for a variant without targets)."""
    variant = variants.VARIANTS.get(summary.get("model"))
    if variant is None or not variant.targets:
        return {}
    from generator.studies import physiological_targets

    path = variant.overlay_dir(resources.DATA_DIR) / variant.targets
    return {b.name: (b.low, b.high) for b in physiological_targets.load_targets(path)}


def _load_summary(results_dir: Path) -> dict:
    from generator.simulation.solution import check_manifest

    path = results_dir / "summary.json"
    if not path.exists():
        raise HemospiceError(f"no {path}: run 'hemospice simulate' first")
    check_manifest(results_dir)
    try:
        summary = json.loads(path.read_text())
    except FileNotFoundError:
        raise HemospiceError(f"no {path}: run 'hemospice simulate' first") from None
    except (OSError, ValueError) as exc:
        raise HemospiceError(f"cannot read {path}: {exc}") from None
    if not isinstance(summary, dict):
        raise HemospiceError(f"{path} is not a hemospice summary (not a JSON object)")
    return summary


def cmd_summarise(args: argparse.Namespace) -> int:
    from generator.simulation.solution import key_table

    summary = _load_summary(args.results)
    try:
        table = key_table(summary, _target_bands(summary))  # also for --json: a summary that lacks its key numbers is refused
        print(json.dumps(summary, indent=2, sort_keys=True) if args.json else table)
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise HemospiceError(f"{args.results / 'summary.json'} is not a complete hemospice summary "
                             f"({type(exc).__name__}: {exc}); run 'hemospice simulate' again") from None
    return Exit.DONE


def cmd_plot(args: argparse.Namespace) -> int:
    from generator.netlist import assemble
    from generator.results import plots
    from generator.results.waveforms import Waveforms

    summary = _load_summary(args.results)
    path = args.results / "waveforms.csv"
    try:
        w = Waveforms.from_csv(path.read_text())
    except FileNotFoundError:
        raise HemospiceError(f"no {path}: run 'hemospice simulate' first") from None
    except (ValueError, IndexError, UnicodeDecodeError) as exc:
        raise HemospiceError(f"{path} is not a complete hemospice waveform file ({exc}); "
                             "run 'hemospice simulate' again") from None
    try:
        args.model = summary.get("model", variants.DEFAULT.name)
        model = model_from_args(args, convention=summary["convention"], compartments=summary["compartments"],
                                compartments_for=summary["compartments_for"],
                                valve_set=summary["valve_set"])
    except (KeyError, TypeError, AttributeError) as exc:
        raise HemospiceError(f"{args.results / 'summary.json'} lacks the model it was made with ({exc}); "
                             "run 'hemospice simulate' again") from None
    _, layout = assemble.build(model, state={})
    try:
        plots.write_figures(w, layout, summary, model.data, args.results)
        from generator.simulation.solution import rewrite_manifest

        rewrite_manifest(args.results)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise HemospiceError(f"the results in {args.results} do not fit together (summary.json and waveforms.csv "
                             f"from different runs, or edited): {type(exc).__name__}: {exc}") from None
    print(f"wrote figures in {args.results}: " + ", ".join(plots.FIGURES))
    return Exit.DONE


def cmd_calibrate(args: argparse.Namespace) -> int:
    from generator.studies import calibrate
    from generator.run import executor

    # the Jacobian's columns on the executor; one worker: all in this process, as before
    ex = executor.executor(args.engine, args.jobs, args.scheduler) if (args.engine or args.scheduler or args.jobs > 1) \
        else None
    return calibrate.CALIBRATIONS[args.model](args.data, args.write, ex=ex)


def cmd_validate(args: argparse.Namespace) -> int:
    from generator.model.data import load
    from generator.reports import validate

    validate.main(load(args.data), args.output, with_figures=not args.no_figures)
    print(f"wrote {args.output}" + ("" if args.no_figures else f" and figures in {args.output.parent / validate.FIGURE_FOLDER}"))
    return Exit.DONE


def cmd_netlists(args: argparse.Namespace) -> int:
    from generator.reports import committed

    for path in committed.refresh(netlist_dir=args.output_dir):
        print(f"wrote {path}")
    return Exit.DONE


def cmd_cohort(args: argparse.Namespace) -> int:
    from generator.studies import cohort
    from generator.run import executor

    ex = executor.executor(args.engine, args.jobs, args.scheduler)
    c = cohort.load(args.cohort)
    out = args.results or Path("results") / "cohort" / Path(args.cohort).stem
    result = cohort.run(c, out, ex, fmt=args.format, figures=not args.no_figures, progress=True)
    unsteady = sum(1 for r in result.failures if r["error"] == cohort.UNSTEADY)
    print(f"{len(result.rows)} subjects in {result.elapsed_s:.1f} s on the {result.engine} engine; "
          f"{len(result.failures) - unsteady} failed, {unsteady} without a periodic steady state (their last beat kept)")
    print(f"results in {out}: cohort.{args.format}" + ("" if args.no_figures else ", cohort.png") + ", parts/")
    # 1: a subject failed; 4 (as simulate): every subject ran, some without a periodic steady state
    if any(r["error"] != cohort.UNSTEADY for r in result.failures):
        return Exit.CHECK_FAILED
    return Exit.NOT_STEADY if result.failures else Exit.DONE


def cmd_sensitivity(args: argparse.Namespace) -> int:
    from generator.studies import sensitivity
    from generator.run import executor

    ex = executor.executor(args.engine, args.jobs, args.scheduler)
    study = sensitivity.load(args.study)
    out = args.results or Path("results") / "sensitivity" / Path(args.study).stem
    result = sensitivity.run(study, out, ex, figures=not args.no_figures, progress=True)
    print(result.table(), end="")
    for o, c in result.convergence.items():
        print(f"{o}: halving the sample moves a total-order index by at most {c['max_change']:.3f} "
              f"({c['parameter']}; its interval {c['conf']:.3f}): {'converged' if c['converged'] else 'NOT converged'}")
    print(f"{len(result.rows)} runs in {result.elapsed_s:.1f} s on the {ex.name} engine; results in {out}: "
          "indices.csv, runs.parquet" + ("" if args.no_figures else ", sensitivity.png"))
    return Exit.DONE if result.converged or study.method != "sobol" else Exit.CHECK_FAILED


def cmd_gallery(args: argparse.Namespace) -> int:
    from generator.reports import gallery

    _, failed = gallery.main(args.output)
    print(f"wrote {args.output}")
    for f in failed:
        print(f"  expected direction NOT MET: {f}")
    return Exit.CHECK_FAILED if failed and args.check else Exit.DONE


def cmd_physiology(args: argparse.Namespace) -> int:
    from generator.reports import physiology

    physiology.main(args.output, with_figures=not args.no_figures)
    print(f"wrote {args.output}" + ("" if args.no_figures else f" and figures in {args.output.parent / physiology.FIGURE_FOLDER}"))
    return Exit.DONE


def cmd_verify(args: argparse.Namespace) -> int:
    from generator.model.data import load
    from generator.reports import verification

    figures = args.output.parent / verification.FIGURE_FOLDER
    text = verification.report(load(args.data), with_model_study=not args.quick, figure_dir=figures)
    atomic_write_text(args.output, text + "\n")
    print(f"wrote {args.output} and figures in {figures}")
    return Exit.DONE


def cmd_compare(args: argparse.Namespace) -> int:
    from generator.model import scenario
    from generator.studies import compare

    model = model_from_args(args)
    sc = scenario.load(args.scenario, model.data)
    out = args.results or RESULTS_DIR / "compare" / (Path(args.scenario).stem
                                                     + "".join("_" + w for w in model.variant.command_words()[1:]))
    result, checks = compare.compare_scenario(model, sc, out, figures=not args.no_figures)
    print(sc.name)
    print(result.table())
    print(compare.expectations_text(sc, checks).split("\n", 2)[2].rstrip())
    print(f"results in {out}: comparison.csv" + ("" if args.no_figures else ", comparison.png")
          + ", summary_base.json, summary_scenario.json, expectations.txt")
    return Exit.DONE if all(ok for *_, ok in checks) or not args.check else Exit.CHECK_FAILED


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {n}")
    return n


def _positive_float(text: str) -> float:
    import math

    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x) or x <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return x


def _values(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def cmd_sweep(args: argparse.Namespace) -> int:
    from generator.studies import compare

    if bool(args.parameter2) != bool(args.values2):
        raise InputError([Problem("option --parameter2", "--parameter2 and --values2 go together",
                                  value=str(args.parameter2 or args.values2))])
    params = [(args.parameter, args.values)]
    if args.parameter2:
        params.append((args.parameter2, args.values2))
    from generator.run import executor

    ex = executor.executor(args.engine, args.jobs, args.scheduler) if (args.engine or args.scheduler) else None
    model = model_from_args(args)
    result, sc = compare.sweep_scenario(model, args.scenario, params, args.jobs, ex=ex)
    out = args.results or RESULTS_DIR / "sweep" / Path(args.scenario).stem
    result.save(out, sc.name)
    print(f"{len(result.rows)} points in {result.elapsed_s:.1f} s on {args.jobs} worker(s); {len(result.failed)} failed")
    for r in result.failed:
        print(f"  failed: {', '.join(f'{p}={r[p]:g}' for p, _ in params)}: {r['error'][:300]}")
    print(f"results in {out}: sweep.csv, sweep.png")
    return Exit.CHECK_FAILED if result.failed else Exit.DONE


def cmd_elements(args: argparse.Namespace) -> int:
    from generator.netlist import compartments

    model = model_from_args(args)
    out = args.output or RESULTS_DIR / "elements.csv"
    atomic_write_text(out, compartments.element_table_csv(model))
    print(f"wrote {out} ({model.convention} convention, {len(compartments.element_rows(model))} compartments)")
    return Exit.DONE


def add_engine_arguments(p: argparse.ArgumentParser, jobs_help: str = "worker processes (local engine, or the "
                         "local Dask cluster; default: the cores)") -> None:
    from generator.run.executor import MAX_JOBS

    p.add_argument("--jobs", type=_positive_int, default=min(os.cpu_count() or 1, MAX_JOBS), help=jobs_help)
    p.add_argument("--engine", default=None, choices=("local", "dask"),
                   help="local process pool (default) or Dask distributed (a local cluster unless --scheduler)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (tcp://HOST:8786)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hemospice",
        description="A table of human blood vessels turned into a SPICE circuit of the cardiovascular system "
                    "(after Ghasemalizadeh et al.), simulated in ngspice. Run as `python -m generator` or `hemospice`.")
    parser.add_argument("--version", action="version", version=f"hemospice {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="command")
    p = sub.add_parser("elements", help="write the element table (R, L, C of every compartment)")
    add_model_arguments(p)
    p.add_argument("-o", "--output", type=Path, help="output CSV (default: results/elements.csv)")
    p.set_defaults(func=cmd_elements)

    p = sub.add_parser("generate", help="write the SPICE netlist of the model")
    add_model_arguments(p)
    add_experiment_arguments(p)
    p.add_argument("-o", "--output", type=Path,
                   help="netlist path (default: netlists/hemospice_<convention>.cir, or "
                        "netlists/hemospice_physiological.cir)")
    p.set_defaults(func=cmd_generate)

    p = sub.add_parser("cohort", help="a virtual cohort: subjects drawn from a cohort file, simulated, one table")
    p.add_argument("cohort", type=Path, help="cohort file (TOML; cohorts/)")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/cohort/<file>)")
    add_engine_arguments(p)
    p.add_argument("--format", default="parquet", choices=("parquet", "csv"), help="the table's format")
    p.add_argument("--no-figures", action="store_true", help="skip cohort.png")
    p.set_defaults(func=cmd_cohort)

    p = sub.add_parser("sensitivity", help="global sensitivity (SALib: Sobol or Morris) of outputs to parameters")
    p.add_argument("study", type=Path, help="study file (TOML; cohorts/)")
    p.add_argument("--results", type=Path, default=None, help="output folder (default: results/sensitivity/<file>)")
    add_engine_arguments(p)
    p.add_argument("--no-figures", action="store_true", help="skip sensitivity.png")
    p.set_defaults(func=cmd_sensitivity)

    p = sub.add_parser("netlists", help="store each named model's periodic steady state (data/periodic_state/) "
                                        "and write the committed netlists, which start from it")
    p.add_argument("--output-dir", type=Path, default=None, help="folder of the netlists (default: netlists/)")
    p.set_defaults(func=cmd_netlists)

    p = sub.add_parser("simulate", help="simulate the model to periodic steady state; write results/")
    add_model_arguments(p)
    p.add_argument("--steps-per-beat", type=int, default=None,
                   help="output step and largest time step = period / N (default: 500 for the paper "
                        "convention, 4000 for consistent)")
    p.add_argument("--backend", default="ngspice", choices=engines.BACKENDS,
                   help="ngspice command line (default) or PySpice in-process")
    p.add_argument("--results", type=Path, default=RESULTS_DIR, help="results folder (default: results/)")
    p.add_argument("--timeout", type=_positive_float, default=engines.DEFAULT_TIMEOUT_S,
                   help="seconds allowed per simulator run (default: %(default)s)")
    p.add_argument("--no-figures", action="store_true", help="skip the PNG figures")
    p.set_defaults(func=cmd_simulate)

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
    p.set_defaults(func=cmd_validate)

    p = sub.add_parser("gallery", help="write docs/gallery.md: every scenario on both models, beside published figures")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "gallery.md")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    p.set_defaults(func=cmd_gallery)

    p = sub.add_parser("physiology", help="write docs/physiology.md: the physiological model against physiology")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "physiology.md")
    p.add_argument("--no-figures", action="store_true", help="skip the figures")
    p.set_defaults(func=cmd_physiology)

    p = sub.add_parser("verify", help="write docs/verification.md: analytic, conservation, impedance, gnucap")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("-o", "--output", type=Path, default=DOCS_DIR / "verification.md")
    p.add_argument("--quick", action="store_true", help="skip the default-model compartment study")
    p.set_defaults(func=cmd_verify)

    p = sub.add_parser("compare", help="simulate a scenario against its base model; write a comparison")
    p.add_argument("scenario", type=Path, help="scenario file (TOML; gallery in scenarios/)")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("--results", type=Path, help="output folder (default: results/compare/<scenario>)")
    p.add_argument("--no-figures", action="store_true", help="skip the figure")
    p.add_argument("--check", action="store_true", help="exit 1 when an expected direction is not met")
    p.add_argument("--model", default="paper", choices=MODELS, help="the base model (default: %(default)s)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("sweep", help="run a scenario over a grid of one or two parameters, in parallel")
    p.add_argument("scenario", type=Path, help="scenario file (TOML)")
    p.add_argument("--parameter", required=True, help="key path in the scenario, e.g. stenosis.0.area_reduction_percent")
    p.add_argument("--values", required=True, type=_values, help="comma-separated values")
    p.add_argument("--parameter2", help="a second key path (two-parameter grid)")
    p.add_argument("--values2", type=_values, help="its comma-separated values")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files (default: data/)")
    p.add_argument("--results", type=Path, help="output folder (default: results/sweep/<scenario>)")
    add_engine_arguments(p)
    p.set_defaults(func=cmd_sweep)

    p = sub.add_parser("summarise", help="print the key numbers of a results folder")
    p.add_argument("--results", type=Path, default=RESULTS_DIR, help="results folder (default: results/)")
    p.add_argument("--json", action="store_true", help="print the whole summary.json")
    p.set_defaults(func=cmd_summarise)

    p = sub.add_parser("plot", help="redraw the figures of a results folder")
    p.add_argument("--results", type=Path, default=RESULTS_DIR, help="results folder (default: results/)")
    p.add_argument("--data", type=Path, default=resources.DATA_DIR, help="folder of the data files")
    p.set_defaults(func=cmd_plot)
    return parser


class Terminated(BaseException):
    """SIGTERM or SIGHUP: unwinds like Ctrl-C, so every clean-up runs (ngspice killed, staging removed)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    import signal

    for s in (signal.SIGTERM, signal.SIGHUP):  # the first signal decides; later ones do not interrupt the clean-up
        signal.signal(s, signal.SIG_IGN)
    raise Terminated(signum)


def main(argv: list[str] | None = None) -> int:
    """Run one command; its exit code is one of ``Exit``."""
    import signal

    args = build_parser().parse_args(argv)
    old = {s: signal.signal(s, _terminate) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        return args.func(args)
    except HemospiceError as exc:
        print(f"hemospice: error: {exc}", file=sys.stderr)
        return Exit.BAD_INPUT
    except KeyboardInterrupt:
        print("hemospice: interrupted; earlier results are unchanged", file=sys.stderr)
        return Exit.INTERRUPTED
    except Terminated as exc:
        print(f"hemospice: stopped by signal {exc.signum}; earlier results are unchanged", file=sys.stderr)
        return Exit.SIGNAL_BASE + exc.signum
    except Exception as exc:  # anything else is a bug: one line, and the traceback kept
        import tempfile
        import traceback

        fd, log = tempfile.mkstemp(prefix="hemospice-crash-", suffix=".log")
        with os.fdopen(fd, "w") as fh:
            fh.write(" ".join(sys.argv) + "\n" + traceback.format_exc())
        print(f"hemospice: internal error (a bug, please report it): {type(exc).__name__}: {exc}; "
              f"traceback kept in {log}", file=sys.stderr)
        return Exit.BUG
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
