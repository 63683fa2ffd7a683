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
from generator.io import shipped
from generator.io.files import atomic_write_text
from generator.model import variants
from generator.model.model import Model
from generator.model.options import Experiment


# every name a hemospice command writes into a results folder (io/outputs.check_folder): a folder
# holding only these (or its .lock) is a results folder that a command may write into again
RESULT_NAMES = frozenset({
    "summary.json", "waveforms.csv", "deck.cir", "ngspice.log", "MANIFEST.txt", "elements.csv",  # simulate, elements
    "comparison.csv", "comparison.png", "summary_base.json", "summary_scenario.json", "expectations.txt",  # compare
    "sweep.csv", "sweep.png", "cohort.parquet", "cohort.csv", "cohort.png", "parts",  # sweep, cohort
    "indices.csv", "runs.parquet", "sensitivity.png",  # sensitivity
    "compare", "sweep", "cohort", "sensitivity"})  # the default folders of the studies inside results/


def model_inputs(model: Model, *given: Path | None) -> list[Path]:
    """What a run reads: every data file of the model (its periodic-state folder too), and the files given."""
    return [Path(f) for f in model.data.files.values()] + [Path(g) for g in given if g is not None]


def read_by_pattern(args: argparse.Namespace) -> dict:
    """The folders read by pattern (``data.read_by_pattern``) of the command's data folder and of data/."""
    from generator.model import data

    given = getattr(args, "data", None)
    return {**data.read_by_pattern(), **(data.read_by_pattern(given) if given is not None else {})}


def guard_file(args: argparse.Namespace, out: Path, mark: str, kind: str, reads: list[Path]) -> None:
    from generator.io import outputs

    outputs.check_file(out, mark, kind, reads, overwrite=getattr(args, "overwrite", False))
    outputs.check_not_read_by_pattern(out, read_by_pattern(args))
    outputs.check_writable(Path(out).parent, "folder")


def guard_results(args: argparse.Namespace, out: Path, reads: list[Path]) -> None:
    """Before any work: ``out`` is no input, no repository folder and no foreign folder, and can be written."""
    from generator.io import outputs
    from generator.simulation.solution import RESULT_FILES

    outputs.check_folder(out, RESULT_NAMES | RESULT_FILES, reads, overwrite=getattr(args, "overwrite", False))
    outputs.check_not_read_by_pattern(out, read_by_pattern(args), results_folder=True)
    outputs.check_writable(out)


def default_netlist_path(convention: str) -> Path:
    return NETLIST_DIR / f"hemospice_{convention}.cir"


def netlist_text(model: Model, experiment: Experiment, out: Path) -> str:
    """The checked netlist for ``out``: its .include is relative to the netlist's own folder (the committed
    decks' way, netlists/; ``hemospice generate`` elsewhere writes ``assemble.deck_files``)."""
    from generator.netlist import assemble

    return assemble.deck(model, experiment, Path(out).resolve().parent)


def cmd_generate(args: argparse.Namespace) -> int:
    from generator.io.outputs import NETLIST_MARK
    from generator.netlist import assemble

    model = model_from_args(args)
    experiment = Experiment(args.beats, args.steps_per_beat)
    out = args.output or default_netlist_path(netlist_name(model))
    reads = model_inputs(model, args.vessels, args.topology)
    guard_file(args, out, NETLIST_MARK, "a netlist", reads)
    files = assemble.deck_files(model, experiment, out)  # the deck, and diodes.lib beside it (not in netlists/)
    for path in files:
        if path != out:
            guard_file(args, path, NETLIST_MARK, "a diode library", reads)
    for path, text in files.items():
        atomic_write_text(path, text)
    print(f"wrote {out}" + (f" (with {assemble.LIBRARY_NAME} beside it)" if len(files) > 1 else ""))
    return Exit.DONE


def netlist_name(model: Model) -> str:
    """The name of a model's committed deck (``Variant.identity``)."""
    return model.identity


def cmd_simulate(args: argparse.Namespace) -> int:
    from generator.simulation.solution import key_table, simulate

    model = model_from_args(args)
    guard_results(args, args.results, model_inputs(model))
    sol = simulate(model, backend=args.backend, steps_per_beat=args.steps_per_beat, timeout_s=args.timeout,
                   progress=True)
    sol.save(args.results, figures=not args.no_figures, waveforms=args.waveforms)
    print(key_table(sol.summary, _target_bands(sol.summary)))
    print(f"results in {args.results}: summary.json, waveforms.csv, deck.cir (with diodes.lib), provenance.json"
          + (", figures (*.png)" if not args.no_figures else ""))
    return _warn_of(sol.summary)


def _warn_of(summary: dict) -> int:
    """Warn (stderr) of a result that is no circulation or not steady; its exit code (README,
    "Exit codes": IMPLAUSIBLE before NOT_STEADY)."""
    from generator.simulation import plausibility

    failed = plausibility.failures(summary)
    if failed:
        print("hemospice: warning: the result is no circulation (results written, do not use them): "
              + "; ".join(failed), file=sys.stderr)
    if not summary["steady_state"]:
        print(f"hemospice: warning: the periodic steady state was not reached (largest beat-to-beat change "
              f"{summary['max_beat_change_mmhg']:.3f} mmHg); the results are of the last beat simulated",
              file=sys.stderr)
    return _warn_code(summary)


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
    summary, options = rs.summary(), rs.model_options()  # each of its type, or refused by its key
    args.model = options.pop("model", variants.DEFAULT.name)
    model = model_from_args(args, **options)
    _, layout = assemble.build(model, state={})
    w = rs.waveforms(layout)  # the named sites mapped back to the nodes the figures read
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

    # --write writes into the data files: that is asked for in so many words (no guard), but never into an
    # installed package's own
    if args.write and Path(args.data).resolve().is_relative_to(resources.PACKAGE_DIR):
        need_checkout(argparse.Namespace(command="calibrate --write"))
    if args.model not in calibrate.CALIBRATIONS:
        raise InputError([Problem("option --model", "no calibration for this model", value=args.model,
                                  allowed=", ".join(calibrate.CALIBRATIONS))])
    # the Jacobian's columns on the executor; one worker: all in this process, as before
    ex = executor.executor(args.engine, args.jobs, args.scheduler) if (args.engine or args.scheduler or args.jobs > 1) \
        else None
    return calibrate.CALIBRATIONS[args.model](args.data, args.write, ex=ex)


def need_checkout(args: argparse.Namespace) -> None:
    """A repository-maintenance command (parser.MAINTENANCE) needs the source checkout it rewrites: from an
    installed package (``resources.CHECKOUT`` None) it is refused, never written into site-packages."""
    if resources.CHECKOUT is None:
        raise HemospiceError(f"hemospice {args.command} is repository maintenance: it rewrites a source checkout's "
                             "docs/, data/ and netlists/, and this hemospice is an installed package without one "
                             "(run it in a clone of the repository, e.g. python -m generator " + args.command + ")")


def cmd_scenarios(args: argparse.Namespace) -> int:
    from generator.io import shipped

    print(shipped.listing(), end="")
    print("run one by its name: hemospice compare carotid_stenosis_70, hemospice cohort healthy_adults "
          "(or give a file's path)")
    return Exit.DONE


def cmd_validate(args: argparse.Namespace) -> int:
    need_checkout(args)
    from generator.model.data import load
    from generator.reports import validate

    data = load(args.data)
    guard_file(args, args.output, validate.TITLE, "a validation report", [Path(f) for f in data.files.values()])
    validate.main(data, args.output, with_figures=not args.no_figures)
    print(f"wrote {args.output}" + ("" if args.no_figures else f" and figures in {args.output.parent / validate.FIGURE_FOLDER}"))
    return Exit.DONE


def cmd_netlists(args: argparse.Namespace) -> int:
    need_checkout(args)
    from generator.io.outputs import NETLIST_MARK
    from generator.reports import committed

    for name in committed.NAMED:
        guard_file(args, committed.netlist_path(name, args.output_dir), NETLIST_MARK, "a netlist", [])
    for path in committed.refresh(netlist_dir=args.output_dir):
        print(f"wrote {path}")
    return Exit.DONE


def cmd_cohort(args: argparse.Namespace) -> int:
    from generator.studies import cohort
    from generator.run import executor

    path = shipped.find(args.cohort, "cohort")
    ex = executor.executor(args.engine, args.jobs, args.scheduler)
    c = cohort.load(path)
    out = args.results or Path("results") / "cohort" / path.stem
    guard_results(args, out, [path])
    result = cohort.run(c, out, ex, fmt=args.format, figures=not args.no_figures, progress=True)
    for line in result.recomputed:  # parts found in the folder that were not this study's
        print(f"hemospice: {line}", file=sys.stderr)
    n = cohort.tally(result.rows)
    unsteady, implausible = n["unsteady"], n["implausible"]
    print(f"{len(result.rows)} subjects in {result.elapsed_s:.1f} s on the {result.engine} engine; "
          f"{n['failed']} failed, {unsteady} without a periodic steady state "
          f"(their last beat kept), {implausible} no circulation (summary.json 'plausibility'; error column)")
    print(f"results in {out}: cohort.{args.format}" + ("" if args.no_figures else ", cohort.png") + ", provenance.json, parts/")
    # 1: a subject failed; 5 and 4 (as simulate): every subject ran, some no circulation or not steady
    if n["failed"]:
        return Exit.CHECK_FAILED
    return Exit.IMPLAUSIBLE if implausible else Exit.NOT_STEADY if unsteady else Exit.DONE


def cmd_sensitivity(args: argparse.Namespace) -> int:
    from generator.studies import sensitivity
    from generator.run import executor

    path = shipped.find(args.study, "sensitivity study")
    ex = executor.executor(args.engine, args.jobs, args.scheduler)
    study = sensitivity.load(path)
    out = args.results or Path("results") / "sensitivity" / path.stem
    guard_results(args, out, [path])
    result = sensitivity.run(study, out, ex, figures=not args.no_figures, progress=True)
    print(result.table(), end="")
    for o, c in result.convergence.items():
        print(f"{o}: halving the sample moves a total-order index by at most {c['max_change']:.3f} "
              f"({c['parameter']}; its interval {c['conf']:.3f}): {'converged' if c['converged'] else 'NOT converged'}")
    print(f"{len(result.rows)} runs in {result.elapsed_s:.1f} s on the {ex.name} engine; results in {out}: "
          "indices.csv, runs.parquet, provenance.json" + ("" if args.no_figures else ", sensitivity.png"))
    return Exit.DONE if result.converged or study.method != "sobol" else Exit.CHECK_FAILED


def cmd_gallery(args: argparse.Namespace) -> int:
    need_checkout(args)
    from generator.reports import gallery

    guard_file(args, args.output, gallery.TITLE, "a gallery report", [])
    _, failed = gallery.main(args.output)
    print(f"wrote {args.output}")
    for f in failed:
        print(f"  expected direction NOT MET: {f}")
    return Exit.CHECK_FAILED if failed and args.check else Exit.DONE


def cmd_physiology(args: argparse.Namespace) -> int:
    need_checkout(args)
    from generator.reports import physiology

    guard_file(args, args.output, physiology.TITLE, "a physiology report", [])
    physiology.main(args.output, with_figures=not args.no_figures)
    print(f"wrote {args.output}" + ("" if args.no_figures else f" and figures in {args.output.parent / physiology.FIGURE_FOLDER}"))
    return Exit.DONE


def cmd_verify(args: argparse.Namespace) -> int:
    need_checkout(args)
    from generator.model.data import load
    from generator.reports import verification

    data = load(args.data)
    guard_file(args, args.output, verification.TITLE, "a verification report", [Path(f) for f in data.files.values()])
    figures = args.output.parent / verification.FIGURE_FOLDER
    text = verification.report(data, with_model_study=not args.quick, figure_dir=figures)
    atomic_write_text(args.output, text + "\n")
    print(f"wrote {args.output} and figures in {figures}")
    return Exit.DONE


def cmd_compare(args: argparse.Namespace) -> int:
    from generator.model import scenario
    from generator.studies import compare

    model = model_from_args(args)
    path = shipped.find(args.scenario, "scenario")
    sc = scenario.load(path, model.data)
    out = args.results or RESULTS_DIR / "compare" / (path.stem + "".join("_" + w for w in model.variant.command_words()[1:]))
    guard_results(args, out, model_inputs(model, path))
    result, checks = compare.compare_scenario(model, sc, out, figures=not args.no_figures)
    print(sc.name)
    print(result.table())
    print(compare.expectations_text(sc, checks).split("\n", 2)[2].rstrip())
    print(f"results in {out}: comparison.csv" + ("" if args.no_figures else ", comparison.png")
          + ", summary_base.json, summary_scenario.json, expectations.txt")
    for line in result.warnings:  # on stdout, beside the numbers it qualifies (and in comparison.csv)
        print(f"WARNING: {line}")
    runs = (result.base.summary, result.changed.summary)
    if any(_warn_code(s) == Exit.IMPLAUSIBLE for s in runs):
        return Exit.IMPLAUSIBLE
    if any(_warn_code(s) == Exit.NOT_STEADY for s in runs):
        return Exit.NOT_STEADY
    return Exit.DONE if all(ok for *_, ok in checks) or not args.check else Exit.CHECK_FAILED


def _warn_code(summary: dict) -> int:
    """A run's own code: IMPLAUSIBLE, NOT_STEADY or DONE (README, "Exit codes")."""
    from generator.simulation import plausibility

    if not plausibility.plausible(summary):
        return Exit.IMPLAUSIBLE
    return Exit.DONE if summary["steady_state"] else Exit.NOT_STEADY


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
    path = shipped.find(args.scenario, "scenario")
    out = args.results or RESULTS_DIR / "sweep" / path.stem
    guard_results(args, out, model_inputs(model, path))
    result, sc = compare.sweep_scenario(model, path, params, args.jobs, ex=ex)
    result.save(out, sc.name)
    ran = [r for r in result.rows if not r["error"]]
    unsteady, implausible = [r for r in ran if not r["steady_state"]], [r for r in ran if not r["plausible"]]
    print(f"{len(result.rows)} points in {result.elapsed_s:.1f} s on {args.jobs} worker(s); {len(result.failed)} failed, "
          f"{len(unsteady)} without a periodic steady state, {len(implausible)} no circulation")
    for r in result.failed:
        print(f"  failed: {', '.join(f'{p}={r[p]:g}' for p, _ in params)}: {r['error'][:300]}")
    for r in implausible:
        print(f"  no circulation (sweep.csv: plausible false): {', '.join(f'{p}={r[p]:g}' for p, _ in params)}")
    print(f"results in {out}: sweep.csv, sweep.png")
    # 1: a point failed; else 5 (a point is no circulation), 4 (a point is not steady), as simulate
    if result.failed:
        return Exit.CHECK_FAILED
    return Exit.IMPLAUSIBLE if implausible else Exit.NOT_STEADY if unsteady else Exit.DONE


def cmd_elements(args: argparse.Namespace) -> int:
    from generator.netlist import compartments

    model = model_from_args(args)
    out = args.output or RESULTS_DIR / "elements.csv"
    guard_file(args, out, ",".join(compartments.ELEMENT_COLUMNS), "an element table", model_inputs(model, args.vessels, args.topology))
    atomic_write_text(out, compartments.element_table_csv(model))
    print(f"wrote {out} ({model.convention} convention, {len(compartments.element_rows(model))} compartments)")
    return Exit.DONE


def cmd_export(args: argparse.Namespace) -> int:
    """The model in another tool's format (``generator.formats``): svZeroDSolver's JSON configuration,
    its inflow from a simulation of the model; to ``-o FILE`` or standard output."""
    from generator.formats import svzerod

    model = model_from_args(args)
    if args.output is not None:
        guard_file(args, args.output, svzerod.MARK, "an svZeroDSolver file", model_inputs(model, args.vessels, args.topology))
    text = svzerod.dumps(svzerod.export(model))
    if args.output is None:
        sys.stdout.write(text)
        return Exit.DONE
    atomic_write_text(args.output, text)
    print(f"wrote {args.output} (svZeroDSolver configuration, cgs units; approximations under 'hemospice')")
    return Exit.DONE


def cmd_import(args: argparse.Namespace) -> int:
    """An svZeroDSolver configuration as a SPICE deck of its open-loop network (``formats.svzerod``:
    ``load``, ``to_tree``; ``netlist.open_tree.circuit``), run as the file's simulation_parameters say;
    with ``--tree DIR`` a hemospice tree folder instead (``formats.svzerod_model``, ``svzerod_tree``), the deck
    only with ``-o``."""
    from generator.formats import svzerod
    from generator.io.outputs import NETLIST_MARK
    from generator.netlist import open_tree, text
    from generator.netlist.circuit import check

    if args.convention is not None and args.tree is None:
        raise InputError([Problem("option --convention", "only with --tree (the deck takes the file's inductances as "
                                  "they are)", value=args.convention, allowed="--tree DIR --convention ...")])
    if args.inertance_law is not None and args.tree is None:
        raise InputError([Problem("option --inertance-law", "only with --tree (the deck takes the file's inductances "
                                  "as they are)", value=args.inertance_law, allowed="--tree DIR --inertance-law ...")])
    out = args.output or (None if args.tree is not None else Path(Path(args.file).stem + ".cir"))
    if out is not None:  # the deck checked and built before anything is written (the tree folder too)
        guard_file(args, out, NETLIST_MARK, "a netlist", [Path(args.file)])
        config = svzerod.load(args.file)
        tree = svzerod.to_tree(config)
        circuit = open_tree.circuit(tree, *svzerod.deck_run(config))
        check(circuit)
    if args.tree is not None:
        from generator.formats import svzerod_model, svzerod_tree

        imported, source = svzerod_model.read_source(args.file, args.convention, args.inertance_law)
        svzerod_tree.write(imported, args.tree, source, overwrite=args.overwrite)
        print("\n".join(svzerod_tree.describe(imported, args.tree)))
    if out is None:
        return Exit.DONE
    print("\n".join(svzerod.describe(config, tree)))
    atomic_write_text(out, text.write(circuit))
    print(f"wrote {out} (no diode library: the network has no diode valves; svZeroDSolver's valves are B sources)")
    return Exit.DONE
