"""One function a command (``cmd_<name>``): a few calls of the library, and what it prints."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from generator import resources
from generator.cli.arguments import model_from_args, NETLIST_DIR, RESULTS_DIR
from generator.cli.exits import Exit
from generator.errors import HemospiceError, InputError, Problem
from generator.io.files import atomic_write_text
from generator.model import variants
from generator.model.model import Model
from generator.model.options import Experiment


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


def cmd_summarise(args: argparse.Namespace) -> int:
    from generator.simulation import results_set
    from generator.simulation.solution import key_table

    summary = results_set.load(args.results).summary()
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
    from generator.simulation import results_set

    # every file verified against MANIFEST.txt before use, but the figures plot draws again
    rs = results_set.load(args.results, redrawn=frozenset(plots.FIGURES + plots.PHYSIOLOGY_FIGURES))
    summary, w = rs.summary(), rs.waveforms()
    options = rs.model_options()  # each of its type, or refused by its key
    args.model = options.pop("model", variants.DEFAULT.name)
    model = model_from_args(args, **options)
    _, layout = assemble.build(model, state={})
    try:
        # the figures listed beside the verified files; the manifest never vouches for a file plot did not write
        results_set.add_figures(rs, lambda stage: plots.write_figures(w, layout, summary, model.data, stage))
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
    if args.model not in calibrate.CALIBRATIONS:
        raise InputError([Problem("option --model", "no calibration for this model", value=args.model,
                                  allowed=", ".join(calibrate.CALIBRATIONS))])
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
