"""generate -> simulate to steady state -> summarise -> plot, with safe output.

Everything is first written to a private staging folder (``results/.run-*``);
only a complete, successful run is published into the results folder, each file
replaced atomically, under an exclusive lock (two runs never interleave their
files). A failed, timed-out or interrupted run leaves the previous results as
they were and removes its staging folder.

Files published (``results/`` by default):
    summary.json        metrics of the last steady beat (docs/summary-schema.md)
    waveforms.csv       the last ``KEEP_BEATS`` beats, every pressure, flow and volume
    deck.cir            the model started from the periodic state found (IC= values): every
                        beat it simulates is the steady beat
    ngspice.log         ngspice's log of the final run (CLI backend)
    *.png               figures (plots.FIGURES)
"""

from __future__ import annotations

import fcntl
import os
import shutil
import tempfile
from contextlib import contextmanager
from pathlib import Path

from . import assemble, compartments, metrics, netlist, plots, results, steady, units
from .compartments import Options
from .data import DataSet
from .errors import HemospiceError
from .fileio import atomic_write_text
from .initial_state import stored_volume_ml

KEEP_BEATS = 2


@contextmanager
def locked(results_dir: Path):
    results_dir.mkdir(parents=True, exist_ok=True)
    with open(results_dir / ".lock", "w") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def summarise(ss: steady.SteadyState, ds: DataSet, options: Options, backend: str,
              steps_per_beat: int) -> tuple[dict, results.Waveforms]:
    layout, circuit = ss.layout, ss.circuit
    T = layout.period_s
    end = ss.beats_in_last_run * T
    # the simulator's own time points: integrals of the valve flows stay exact (results.py)
    keep = results.waveforms(ss.raw, circuit, layout, end - KEEP_BEATS * T, end)
    beat = results.waveforms(ss.raw, circuit, layout, end - T, end)
    m = metrics.beat_metrics(beat, layout, ds.parameters["heart_rate"].value)
    per = ss.periodicity
    conv = units.convention(options.convention)
    summary = {
        **m,
        "beats_simulated": ss.beats_simulated, "simulator_runs": ss.runs,
        "steady_state": per.steady, "max_beat_change_mmhg": per.max_beat_change_mmhg,
        "max_beat_change_node": per.worst_node, "max_stroke_volume_change": per.max_stroke_change,
        "valve_flow_imbalance": per.flow_imbalance,
        "steady_state_criterion": {"pressure_mmhg": steady.PRESSURE_TOL_MMHG,
                                   "stroke_volume_relative": steady.STROKE_TOL,
                                   "flow_imbalance_relative": steady.STROKE_TOL},
        "convention": options.convention, "valve_set": options.valve_set,
        "compartments": options.compartments, "compartments_for": dict(options.compartments_for),
        "backend": backend, "steps_per_beat": steps_per_beat, "period_s": T,
        "stressed_volume_ml": stored_volume_ml(circuit, conv),
        "capacitance": metrics.capacitance_totals(circuit, layout),
        "steady_state_history": ss.history,
    }
    return summary, keep


def steady_summary(ds: DataSet, options: Options, backend: str = "ngspice",
                   steps_per_beat: int | None = None) -> tuple[dict, results.Waveforms, steady.SteadyState]:
    """Summary and last beats of the periodic steady state, computed in a temporary folder
    (nothing published): for calibration, validation and regression tests."""
    steps = assemble.Experiment(steps_per_beat=steps_per_beat).steps(options.convention)
    with tempfile.TemporaryDirectory(prefix="hemospice-") as tmp:
        ss = steady.solve(ds, options, Path(tmp), steps, backend, progress=False)
    summary, keep = summarise(ss, ds, options, backend, steps)
    return summary, keep, ss


def simulate(ds: DataSet, options: Options, results_dir: Path, backend: str = "ngspice",
             steps_per_beat: int | None = None, committed: Path | None = None, figures: bool = True,
             timeout_s: float = 300.0, progress: bool = True) -> dict:
    """Run to steady state and publish results; returns the summary."""
    compartments.check_options(options, ds)
    assemble.Experiment(steady.FIRST_RUN_BEATS, steps_per_beat).check()
    steps_per_beat = assemble.Experiment(steps_per_beat=steps_per_beat).steps(options.convention)
    results_dir = Path(results_dir)
    try:
        results_dir.mkdir(parents=True, exist_ok=True)
        stage = Path(tempfile.mkdtemp(prefix=".run-", dir=results_dir))
    except OSError as exc:
        raise HemospiceError(f"cannot write to the results folder {results_dir}: {exc.strerror or exc}") from None
    try:
        ss = steady.solve(ds, options, stage / "work", steps_per_beat, backend, committed=committed,
                          timeout_s=timeout_s, progress=progress)
        summary, keep = summarise(ss, ds, options, backend, steps_per_beat)
        files = {"summary.json": metrics.summary_json(summary), "waveforms.csv": keep.to_csv()}
        include = os.path.relpath(assemble.DIODE_LIBRARY_PATH, results_dir.resolve())
        periodic, _ = assemble.build(ds, options, assemble.Experiment(steady.FIRST_RUN_BEATS, steps_per_beat),
                                     state=ss.final_state, diode_library=include)
        files["deck.cir"] = netlist.write(periodic)
        log = stage / "work" / f"steady_{ss.runs}.log"
        if log.exists():
            files["ngspice.log"] = log.read_text(errors="replace")
        for name, text in files.items():
            atomic_write_text(stage / name, text)
        if figures:
            plots.write_figures(keep, ss.layout, summary, ds, stage)
        with locked(results_dir):
            for f in sorted(stage.iterdir()):
                if f.is_file():
                    os.replace(f, results_dir / f.name)
        return summary
    finally:
        shutil.rmtree(stage, ignore_errors=True)


KEY_ROWS = (
    ("aortic pressure (mmHg)", "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "120 / 68"),
    ("left ventricle (mmHg)", "lv_max_mmhg", "lv_min_mmhg", "120 / 11"),
    ("right ventricle (mmHg)", "rv_max_mmhg", "rv_min_mmhg", "29 / 7"),
)


def key_table(summary: dict) -> str:
    """The short table ``make simulate`` prints."""
    lines = [f"{'quantity':<30}{'hemospice':>18}{'paper':>12}"]
    for label, a, b, paper in KEY_ROWS:
        lines.append(f"{label:<30}{summary[a]:>8.1f} / {summary[b]:<7.1f}{paper:>12}")
    lines.append(f"{'cardiac output (ml/s)':<30}{summary['cardiac_output_ml_s']:>12.1f}{'100':>18}")
    lines.append(f"{'stroke volume (ml)':<30}{summary['stroke_volume_ml']:>12.1f}")
    lines.append(f"{'aortic pressure two peaks':<30}{str(summary['aorta_two_peaks']):>12}{'yes':>18}")
    rf = ", ".join(f"{v} {summary['valves'][v]['regurgitant_fraction'] * 100:.2f} %" for v in metrics.VALVES)
    lines.append(f"regurgitant fractions: {rf}")
    lines.append(f"steady state: {summary['steady_state']} after {summary['beats_simulated']} beats in "
                 f"{summary['simulator_runs']} runs (largest beat-to-beat change "
                 f"{summary['max_beat_change_mmhg']:.3f} mmHg)")
    return "\n".join(lines)
