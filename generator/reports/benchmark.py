"""Speed and scale, measured: ``make benchmark`` writes docs/benchmark.md from one run.

Every time is the median of ``repeat`` runs on this (shared, noisy) machine and is compared
as a ratio where a comparison is made; no test asserts a time. What it measures:

* whole-process ``hemospice simulate --no-figures`` (fresh Python, imports included) for
  each named model, against a naive run: the same model's netlist from the mean-flow start
  (what a deck without a stored periodic state holds) simulated for ``NAIVE_BEATS`` beats in
  one ``ngspice -b``, and whether its last beat is steady;
* beats to the steady criterion: each named model from its stored periodic state, and every
  gallery scenario from its base's periodic state;
* accuracy: the steady beat at the default step against a run at a tenfold finer step, both
  read on a dense common grid (the union of both runs' own time points, linear between them),
  so errors between the coarse run's points count;
* throughput: a ``SWEEP_POINTS``-point sweep from the command line, as steady states per second;
* calibration: a few steps of the paper fit with its Jacobians on 1 and 2 local workers;
* scale: generation (with the initial-state solve), and ngspice time and memory per beat,
  against the total compartment count, with the fitted exponent of time against count;
* scale against the vessel count, wide and deep trees to ``MAX_VESSELS`` (``scaling``: its own
  section, regenerable alone with ``--only scaling``).
"""

from __future__ import annotations

import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from generator import resources
from generator.model import units, variants
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.circuit import check
from generator.netlist.text import write
from generator.reports import scaling
from generator.results import waveforms as results
from generator.run import engines
from generator.simulation import steady
from generator.simulation.solution import simulate
from generator.io.scratch import private_folder

NAIVE_BEATS = 60
SWEEP_POINTS = 200
SWEEP_SCENARIO = "carotid_stenosis_70.toml"
SWEEP_PARAMETER = "stenosis.r_int_carotid.area_reduction_percent"
SCALE_PER_VESSEL = (1, 14, 139, 278)  # x 36 vessels: about 50, 500, 5 000 and 10 000 compartments
# the targets (issue 14, this machine): (what, bound, unit, "max" or "min")
TARGETS = {
    "paper_simulate_s": ("paper model: `simulate --no-figures` wall", 0.4, "s", "max"),
    "paper_naive_ratio": ("paper model: naive 60-beat run / `simulate`", 4.0, "x", "min"),
    "paper_beats": ("paper model: beats to steady state", 5, "beats", "max"),
    "paper_accuracy_mmhg": ("paper model: difference to a 10x finer step on the dense grid", 0.05, "mmHg", "max"),
    "physiological_simulate_s": ("physiological model: `simulate --no-figures` wall", 1.5, "s", "max"),
    "physiological_beats": ("physiological model: beats to steady state", 8, "beats", "max"),
    "gallery_beats_paper": ("gallery scenarios, paper model: most beats to steady state", 5, "beats", "max"),
    "sweep_per_s": (f"{SWEEP_POINTS}-point sweep of the paper model, 2 workers", 10, "steady states/s", "min"),
    "scale_exponent": ("cost per beat against total compartments: fitted exponent", 1.2, "", "max"),
    "scale_memory_gib": ("memory at about 10 000 compartments (largest process)", 2.0, "GiB", "max"),
}


def _cli(*args: str) -> list[str]:
    return [sys.executable, "-m", "generator", *args]


# a small launcher measures the child: the rusage of a child forked straight from this process
# would count the pages it shares with this (large) process before exec
_LAUNCHER = ("import os, subprocess, sys, time; t = time.perf_counter(); "
             "p = subprocess.Popen(sys.argv[1:], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL); "
             "_, st, ru = os.wait4(p.pid, 0); "
             "print(time.perf_counter() - t, ru.ru_maxrss, os.waitstatus_to_exitcode(st))")


def run_measured(argv: list[str], cwd: Path | None = None) -> tuple[float, float, int]:
    """(wall s, peak resident MiB, exit code) of one child process, run by a small launcher."""
    out = subprocess.run([sys.executable, "-S", "-c", _LAUNCHER, *argv], cwd=cwd, capture_output=True,
                         text=True, check=True).stdout.split()
    return float(out[0]), float(out[1]) / 1024.0, int(out[2])


def median_wall(argv: list[str], repeat: int, cwd: Path | None = None) -> float:
    walls = []
    for _ in range(repeat):
        wall, _, code = run_measured(argv, cwd)
        if code not in (0, 4):
            raise RuntimeError(f"{' '.join(argv)} exited {code}")
        walls.append(wall)
    return statistics.median(walls)


def named_models() -> dict[str, Model]:
    from generator.reports.committed import NAMED, named_model

    return {name: named_model(name) for name in NAMED}


def _model_args(name: str) -> list[str]:
    variant, convention = variants.NAMED[name]
    return variant.command_words() or ["--convention", convention]


def whole_process(repeat: int) -> dict[str, float]:
    out = {}
    with private_folder(prefix="hemospice-bench-") as tmp:
        for name in named_models():
            out[name] = median_wall(_cli("simulate", "--no-figures", "--results", f"{tmp}/r", *_model_args(name)),
                                    repeat, Path(tmp))
    return out


def naive(repeat: int) -> dict[str, dict]:
    """The naive run per named model: mean-flow start, NAIVE_BEATS beats, one ngspice process."""
    out = {}
    ngspice = engines.ngspice_path()
    for name, model in named_models().items():
        with private_folder(prefix="hemospice-bench-") as tmp:
            steps = Experiment().steps(model.default_steps_per_beat)
            circuit, layout = assemble.build(model, Experiment(NAIVE_BEATS, steps), start={},
                                             diode_library=assemble.include_path(tmp))
            check(circuit)
            deck = Path(tmp) / "naive.cir"
            deck.write_text(write(circuit), encoding="utf-8")
            wall = median_wall([ngspice, "-b", "-r", str(Path(tmp) / "naive.raw"), str(deck)], repeat, Path(tmp))
            from generator.io import rawfile

            per = steady.periodicity(rawfile.read(Path(tmp) / "naive.raw"), circuit, layout, NAIVE_BEATS,
                                     layout.period_s / steps)
            out[name] = {"wall_s": wall, "steady": per.steady, "change_mmhg": per.max_beat_change_mmhg}
    return out


def beats_to_steady() -> dict:
    """Beats and runs of each named model (from its stored state) and each gallery scenario
    (from its base's state; the gallery's own code)."""
    from generator.reports import gallery

    named = {}
    for name, model in named_models().items():
        s = simulate(model).summary
        named[name] = {"beats": s["beats_simulated"], "runs": s["simulator_runs"],
                       "change_mmhg": s["max_beat_change_mmhg"], "steady": s["steady_state"]}
    scenarios = {}
    for (stem, model_name), (_, comp, _) in sorted(gallery.run().items()):
        s = comp.changed.summary
        scenarios[(stem, model_name)] = {"beats": s["beats_simulated"], "runs": s["simulator_runs"],
                                         "change_mmhg": s["max_beat_change_mmhg"], "steady": s["steady_state"]}
    return {"named": named, "scenarios": scenarios}


def accuracy(factor: int = 10) -> dict[str, dict]:
    """Largest pressure difference over the steady beat between the default step and one
    ``factor`` times finer, on the union of both runs' time points."""
    out = {}
    for name, model in named_models().items():
        steps = Experiment().steps(model.default_steps_per_beat)
        coarse = simulate(model)
        fine = simulate(model, steps_per_beat=factor * steps, start=coarse.final_state)
        a, b = coarse.beat, fine.beat
        grid = np.union1d(a.time_s, b.time_s)
        worst, node = 0.0, ""
        for key, va in a.series.items():
            if key.startswith("pressure:") and key in b.series:
                d = float(np.max(np.abs(np.interp(grid, a.time_s, va) - np.interp(grid, b.time_s, b.series[key]))))
                if d > worst:
                    worst, node = d, key.split(":", 1)[1]
        at_points = max(float(np.max(np.abs(np.interp(b.time_s, a.time_s, va) - b.series[k])))
                        for k, va in a.series.items() if k.startswith("pressure:") and k in b.series)
        out[name] = {"steps": steps, "fine_steps": factor * steps, "max_mmhg": worst, "node": node,
                     "grid_points": len(grid), "at_fine_points_mmhg": at_points}
    return out


def sweep_throughput(repeat: int, jobs: tuple[int, ...] = (1, 2)) -> dict[int, dict]:
    values = ",".join(f"{90 * i / (SWEEP_POINTS - 1):.4g}" for i in range(SWEEP_POINTS))
    scenario = str(resources.SCENARIO_DIR / SWEEP_SCENARIO)
    out = {}
    with private_folder(prefix="hemospice-bench-") as tmp:
        for n in jobs:
            wall = median_wall(_cli("sweep", scenario, "--parameter", SWEEP_PARAMETER, "--values", values,
                                    "--jobs", str(n), "--results", f"{tmp}/s"), repeat, Path(tmp))
            out[n] = {"wall_s": wall, "per_s": SWEEP_POINTS / wall}
    return out


def calibration(repeat: int, jobs: tuple[int, ...] = (1, 2), evaluations: int = 3) -> dict[int, float]:
    """Seconds of ``evaluations`` steps of the paper fit from a stressed volume 20 % above the data's
    (its Jacobians' columns on ``n`` local workers), median of ``repeat``."""
    from generator.model.data import load
    from generator.studies import calibrate
    from generator.run import executor

    data = load()
    theta = calibrate.current(data)
    ds = calibrate.apply(data, {**theta, "stressed_volume": 1.2 * theta["stressed_volume"]})
    out = {}
    for n in jobs:
        walls = []
        for _ in range(repeat):
            start = time.perf_counter()
            calibrate.fit(ds, max_evaluations=evaluations, log=lambda *a: None,
                          ex=executor.LocalExecutor(n) if n > 1 else None)
            walls.append(time.perf_counter() - start)
        out[n] = statistics.median(walls)
    return out


def scale(per_vessel: tuple[int, ...] = SCALE_PER_VESSEL) -> list[dict]:
    """Per compartment count: generation (a fresh process: build, mean-flow initial state,
    netlist text) and one simulated beat in ngspice, each with its peak memory."""
    rows = []
    ngspice = engines.ngspice_path()
    for n in per_vessel:
        with private_folder(prefix="hemospice-bench-") as tmp:
            deck = Path(tmp) / "deck.cir"
            gen_s, gen_mib, code = run_measured(_cli("generate", "--compartments", str(n), "--beats", "1",
                                                     "-o", str(deck)), Path(tmp))
            if code != 0:
                raise RuntimeError(f"generate --compartments {n} exited {code}")
            sim_s, sim_mib, code = run_measured([ngspice, "-b", "-r", str(Path(tmp) / "out.raw"), str(deck)], Path(tmp))
            if code != 0:
                raise RuntimeError(f"ngspice on --compartments {n} exited {code}")
            total = 36 * n
            rows.append({"per_vessel": n, "total": total, "generate_s": gen_s, "generate_mib": gen_mib,
                         "beat_s": sim_s, "ngspice_mib": sim_mib,
                         "raw_mib": (Path(tmp) / "out.raw").stat().st_size / 2 ** 20})
    return rows


def ladder_deck(sections: int) -> str:
    """A plain R-L-C ladder of ``sections`` sections (3 elements each, as a compartment), driven by
    one PWL pulse, 600 points: what ngspice itself costs at a given size, without hemospice."""
    lines = ["* RLC ladder (benchmark reference)", "V1 n0 0 PWL(0 0 0.1 100 0.2 0)"]
    for i in range(sections):
        lines += [f"R{i} n{i} m{i} 1", f"L{i} m{i} n{i + 1} 1e-6 IC=0", f"C{i} n{i + 1} 0 1e-6 IC=0"]
    lines += [f"Rl n{sections} 0 1000", ".options method=gear abstol=7.5e-11", ".tran 0.001 0.6 0 0.001 uic", ".end"]
    return "\n".join(lines) + "\n"


def ladder(totals: list[int]) -> list[dict]:
    rows = []
    ngspice = engines.ngspice_path()
    for total in totals:
        with private_folder(prefix="hemospice-bench-") as tmp:
            deck = Path(tmp) / "ladder.cir"
            deck.write_text(ladder_deck(total))
            wall, mib, code = run_measured([ngspice, "-b", "-r", str(Path(tmp) / "l.raw"), str(deck)], Path(tmp))
            rows.append({"total": total, "beat_s": wall, "ngspice_mib": mib})
    return rows


def bulk_backends(points: int = 8) -> dict[str, float]:
    """Seconds per steady state in one long-lived Python process (a sweep worker): stenoses of
    the internal carotid from the base's state, with a new ngspice process per run (command
    line) or ngspice loaded once as a shared library (PySpice)."""
    model = Model.default()
    base = simulate(model)
    out = {}
    for backend in ("ngspice", "pyspice"):
        start = time.perf_counter()
        for k in range(points):
            simulate(model.with_stenosis("r_int_carotid", 10.0 * (k + 1)), backend=backend, start=base.final_state)
        out[backend] = (time.perf_counter() - start) / points
    return out


def exponent(rows: list[dict], key: str) -> float:
    """Least-squares slope of log(key) against log(total compartments)."""
    x = np.log([r["total"] for r in rows])
    y = np.log([r[key] for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def measure(repeat: int = 5, sweep_repeat: int = 3) -> dict:
    rows = scale()
    return {"whole": whole_process(repeat), "naive": naive(repeat), "beats": beats_to_steady(),
            "accuracy": accuracy(), "sweep": sweep_throughput(sweep_repeat), "bulk": bulk_backends(),
            "calibration": calibration(sweep_repeat),
            "scale": rows, "ladder": ladder([r["total"] for r in rows]), "repeat": repeat,
            "sweep_repeat": sweep_repeat, "vessels": scaling.measure(sweep_repeat)}


def targets(m: dict) -> dict[str, float]:
    """The measured value of every target."""
    rows = m["scale"]
    return {
        "paper_simulate_s": m["whole"]["paper"],
        "paper_naive_ratio": m["naive"]["paper"]["wall_s"] / m["whole"]["paper"],
        "paper_beats": m["beats"]["named"]["paper"]["beats"],
        "paper_accuracy_mmhg": m["accuracy"]["paper"]["max_mmhg"],
        "physiological_simulate_s": m["whole"]["physiological"],
        "physiological_beats": m["beats"]["named"]["physiological"]["beats"],
        "gallery_beats_paper": max(v["beats"] for (s, mod), v in m["beats"]["scenarios"].items() if mod == variants.PAPER.name),
        "sweep_per_s": m["sweep"][2]["per_s"],
        "scale_exponent": exponent(rows, "beat_s"),
        "scale_memory_gib": max(max(r["generate_mib"], r["ngspice_mib"]) for r in rows if r["total"] >= 10000) / 1024,
    }


def _met(key: str, value: float) -> tuple[bool, str]:
    _, bound, unit, bound_kind = TARGETS[key]
    ok = value <= bound if bound_kind == "max" else value >= bound
    if ok:
        return True, "met"
    by = (value / bound - 1) * 100 if bound_kind == "max" else (1 - value / bound) * 100
    return False, f"missed by {by:.1f} %"


def report(m: dict) -> str:
    t = targets(m)
    lines = ["# Benchmark: speed and scale", "",
             "Generated by `make benchmark` (`python scripts/benchmark.py`, library: "
             "`generator/reports/benchmark.py`); every number below comes from the run that wrote this file.",
             f"Times are medians of {m['repeat']} runs (sweeps: {m['sweep_repeat']}) on a shared machine; "
             "no test asserts a time.", "",
             f"Machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}, "
             f"{engines.ngspice_version()}.", "",
             "## Targets (issue 14)", "", "| target | bound | measured | |", "|---|---|---|---|"]
    for key, (what, bound, unit, bound_kind) in TARGETS.items():
        ok, word = _met(key, t[key])
        lines.append(f"| {what} | {'≤' if bound_kind == 'max' else '≥'} {bound:g} {unit} | {t[key]:.3g} {unit} | {word} |")
    lines += ["", "## Whole process against a naive run", "",
              f"`hemospice simulate --no-figures` in a fresh process (imports included), against one `ngspice -b` "
              f"of the same model's netlist from the mean-flow start for {NAIVE_BEATS} beats (what a deck without "
              "a stored periodic state needs).", "",
              "| model | `simulate` (s) | naive (s) | naive / `simulate` | naive last beat steady? (change) |",
              "|---|---|---|---|---|"]
    for name, wall in m["whole"].items():
        nv = m["naive"][name]
        lines.append(f"| {name} | {wall:.3f} | {nv['wall_s']:.3f} | {nv['wall_s'] / wall:.1f} | "
                     f"{'yes' if nv['steady'] else 'no'} ({nv['change_mmhg']:.3g} mmHg) |")
    lines += _steady_and_accuracy_lines(m)
    lines += _sweep_and_calibration_lines(m)
    lines += _scale_lines(m)
    lines += ["", scaling.section(m["vessels"], m["sweep_repeat"])]
    return "\n".join(lines) + "\n"


def _steady_and_accuracy_lines(m) -> list[str]:
    lines: list[str] = []
    lines += ["", "## Beats to the steady criterion", "",
              "Named models from their stored periodic states (`data/periodic_state/`); gallery scenarios from "
              "their base's periodic state (`simulate(changed, start=base.final_state)`).", "",
              "| case | beats | runs | last change (mmHg) | steady |", "|---|---|---|---|---|"]
    for name, b in m["beats"]["named"].items():
        lines.append(f"| {name} model | {b['beats']} | {b['runs']} | {b['change_mmhg']:.3g} | {b['steady']} |")
    for (stem, mod), b in m["beats"]["scenarios"].items():
        lines.append(f"| {stem} ({mod}) | {b['beats']} | {b['runs']} | {b['change_mmhg']:.3g} | {b['steady']} |")
    lines += ["", "## Accuracy against a tenfold finer step", "",
              "Largest difference of any node pressure over the steady beat, both runs read on the union of their "
              "own time points (linear between points), so errors between the coarse run's points count.", "",
              "| model | steps per beat | finer | dense grid points | max difference (mmHg) | at node | "
              "at the fine run's points only (mmHg) |", "|---|---|---|---|---|---|---|"]
    for name, a in m["accuracy"].items():
        lines.append(f"| {name} | {a['steps']} | {a['fine_steps']} | {a['grid_points']} | {a['max_mmhg']:.4f} | "
                     f"{a['node']} | {a['at_fine_points_mmhg']:.4f} |")
    return lines


def _sweep_and_calibration_lines(m) -> list[str]:
    lines: list[str] = []
    lines += ["", f"## Throughput of a {SWEEP_POINTS}-point sweep", "",
              f"`hemospice sweep scenarios/{SWEEP_SCENARIO} --parameter {SWEEP_PARAMETER} --values 0,...,90 "
              f"` ({SWEEP_POINTS} values), whole command (its figure included).", "",
              "| workers | wall (s) | steady states per second |", "|---|---|---|"]
    for n, s in m["sweep"].items():
        lines.append(f"| {n} | {s['wall_s']:.2f} | {s['per_s']:.1f} |")
    if 1 in m["sweep"] and 2 in m["sweep"]:
        lines += ["", f"Speed-up on 2 workers: {m['sweep'][1]['wall_s'] / m['sweep'][2]['wall_s']:.2f}."]
    b = m["bulk"]
    lines += ["", "Sweep workers are long-lived processes (imports paid once per worker). Whether to keep ngspice "
              "loaded too: seconds per steady state in one process, stenoses of the internal carotid from the "
              f"base's state: a new ngspice process per run {b['ngspice'] * units.MS_PER_S:.0f} ms, ngspice loaded once "
              f"through PySpice's shared library {b['pyspice'] * units.MS_PER_S:.0f} ms (ratio {b['pyspice'] / b['ngspice']:.2f}; "
              "PySpice's own handling of the vectors costs about what a process start saves). The sweep keeps "
              "the command-line engine unless the ratio falls well below 1: a separate ngspice process can be "
              "killed on a timeout or a signal without taking the worker down, an in-process one cannot."]
    from generator.studies.calibrate import PARAMETERS

    cal = m["calibration"]
    lines += ["", "## Calibration on the executor", "",
              f"`calibrate.fit` of the paper model, {len(PARAMETERS)} parameters, 3 evaluations from a stressed "
              "volume 20 % above the data's (each evaluation a steady state; each Jacobian one steady state per "
              "parameter, its columns on the local workers through `least_squares(workers=...)`), median of "
              f"{m['sweep_repeat']}:", "", "| workers | wall (s) |", "|---|---|"]
    lines += [f"| {n} | {w:.2f} |" for n, w in cal.items()]
    if 1 in cal and 2 in cal:
        lines += ["", f"Speed-up on 2 workers: {cal[1] / cal[2]:.2f} (the optimiser's own steps stay serial)."]
    return lines


def _scale_lines(m) -> list[str]:
    lines: list[str] = []
    rows = m["scale"]
    lines += ["", "## Scale: cost against total compartments", "",
              "The paper model with N compartments per vessel (36 N in all), generated in a fresh process "
              "(data, circuit, sparse mean-flow initial state, text) and one beat simulated by ngspice "
              "(500 steps per beat, every vector saved). Memory: each process's peak resident set.", "",
              "| per vessel | total | generate (s) | generate (MiB) | ngspice, one beat (s) | ngspice (MiB) | "
              "raw file (MiB) |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['per_vessel']} | {r['total']} | {r['generate_s']:.2f} | {r['generate_mib']:.0f} | "
                     f"{r['beat_s']:.2f} | {r['ngspice_mib']:.0f} | {r['raw_mib']:.0f} |")
    lad = m["ladder"]
    lines += ["", "The same sizes as a plain R-L-C ladder in ngspice alone (one section = R, L, C; a PWL pulse, "
              "600 points; no hemospice code):", "", "| sections | ngspice (s) | ngspice (MiB) |", "|---|---|---|"]
    lines += [f"| {r['total']} | {r['beat_s']:.2f} | {r['ngspice_mib']:.0f} |" for r in lad]
    big = [r for r in rows if r["total"] >= 500]
    lines += ["", f"Fitted exponents (time against total, all rows): generation {exponent(rows, 'generate_s'):.2f}, "
              f"ngspice per beat {exponent(rows, 'beat_s'):.2f}"
              + (f"; from 500 compartments up: ngspice per beat {exponent(big, 'beat_s'):.2f}, "
                 f"the plain ladder {exponent([r for r in lad if r['total'] >= 500], 'beat_s'):.2f}."
                 if len(big) > 1 else "."),
              "", "ngspice 39 here has no KLU (`.options klu` is accepted and ignored: same time); its "
              "cost per Newton iteration grows faster than the unknown count on the plain ladder too, so the "
              "exponent above 1 is ngspice's own. What hemospice changed: `.options abstol` set as a flow "
              "(docs/reconstruction.md), without which Newton iterated on round-off (its "
              "iteration counts, measured with ngspice's acct option, are there). Tried and not kept: `method=trap` (not L-stable for the "
              "paper convention's 20 ns L/R modes), `itl4`, `vntol` (no change)."]
    return lines


def main(output: Path, repeat: int = 5, only: str | None = None) -> str:
    """Write the whole document, or with ``only="scaling"`` its section "Scale: vessels" alone
    (between its markers, the rest of ``output`` kept)."""
    from generator.io.files import atomic_write_text

    if only == "scaling":
        text = scaling.rewrite(output.read_text() if output.exists() else "", scaling.section(
            scaling.measure(repeat), repeat))
    else:
        text = report(measure(repeat))
    atomic_write_text(output, text)
    return text
