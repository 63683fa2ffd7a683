"""The side-by-side check: the exported open-loop tree run by svZeroDSolver against hemospice's own
ngspice run of the same network (``generator.netlist.open_tree``: same inflow, a PWL current source
at the root; same RCR outlets; elastic walls), both from rest for the same number of beats.

Where: the root (the ascending aorta's inlet), a carotid, a radial, the femoral and a tibial artery
(``SITES``): the pressure and the inflow at the inlet of each vessel's first compartment, on the last
beat, sampled on ``GRID`` equal steps.

The tolerance comes from each solver's own convergence, not from the result: a solver's time step is
halved until its waveforms change by less than ``CONVERGED`` (of the site's pulse: its pressure's or
flow's range over the beat) from one run to the next; that last change ``d`` bounds its own error
(first order: the error of the finer run is about ``d``; second order, as both are here: d / 3). Two
solvers of one network then differ by at most d_ngspice + d_svzerod; the tolerance is ``MARGIN``
times that, plus ``FLOOR`` of the pulse (the prescribed root inflow agrees to rounding).
ngspice runs with a tight reltol (1e-6) and its truncation-error control loosened (trtol 1e7), so
that its step is the largest step asked (period / steps) and halving it halves the step.
CPU time a beat is each solver's at the coarsest step that is within that tolerance of its own
finest run (ngspice: the child process's user + system time; svZeroDSolver: this process's).
"""

from __future__ import annotations

import resource
import time
from dataclasses import dataclass

import numpy as np

from generator.formats import svzerod
from generator.io.scratch import private_folder
from generator.model import units
from generator.netlist import open_tree, text
from generator.netlist.circuit import check
from generator.run import engines

SITES = ("asc_aorta", "r_common_carotid", "r_radial", "r_femoral", "r_post_tibial")
SITE_LABELS = {"asc_aorta": "root", "r_common_carotid": "carotid", "r_radial": "radial",
               "r_femoral": "femoral", "r_post_tibial": "tibial"}
GRID = 200  # comparison points a beat
BEATS = 4  # from rest: both solvers follow the same trajectory, so the beat need not be periodic
CONVERGED = 1e-3  # a step is fine enough when a halving changes every waveform by less than this of its pulse
MARGIN = 3.0
FLOOR = 1e-6  # of the pulse: the solvers' own tolerances (ngspice reltol 1e-6) and the file's 10 digits
SOLVERS = ("ngspice", "svzerod")


@dataclass(frozen=True)
class Run:
    """One solver's last beat at the sites: pressure (mmHg) and inflow (ml/s) on the grid, its CPU time."""

    solver: str
    steps_per_beat: int
    beats: int
    pressure_mmhg: dict[str, np.ndarray]
    flow_ml_s: dict[str, np.ndarray]
    cpu_s: float

    @property
    def cpu_s_per_beat(self) -> float:
        return self.cpu_s / self.beats


def grid(tree: open_tree.OpenTree, beats: int) -> np.ndarray:
    t0 = (beats - 1) * tree.period_s
    return t0 + np.arange(GRID) * tree.period_s / GRID


def run_ngspice(tree: open_tree.OpenTree, steps_per_beat: int, beats: int = BEATS) -> Run:
    """hemospice's ngspice run of the open-loop tree."""
    circuit = open_tree.circuit(tree, steps_per_beat, beats)
    check(circuit)
    conv = open_tree.CONSISTENT
    with private_folder(prefix="hemospice-sbs-", what="temporary directory") as tmp:
        deck = tmp / "open_tree.cir"
        deck.write_text(text.write(circuit))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        raw = engines.run_cli(deck, tmp, "open_tree", progress=False)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    t, g = raw["time"], grid(tree, beats)
    p, q = {}, {}
    for site in SITES:
        s = tree.first_segment(site)
        v_in = raw[f"v({s.inlet.lower()})"]
        v_r = raw[f"v({open_tree.after_r(s).lower()})"]
        p[site] = np.interp(g, t, conv.pressure_mmhg(v_in))
        q[site] = np.interp(g, t, conv.flow_ml_s((v_in - v_r) / conv.ohm(s.r)))
    return Run("ngspice", steps_per_beat, beats, p, q, cpu)


def run_svzerod(tree: open_tree.OpenTree, steps_per_beat: int, beats: int = BEATS) -> Run:
    """svZeroDSolver's run of the exported configuration (the last beat it writes)."""
    config = svzerod.to_config(tree, steps_per_beat, beats)
    start = time.process_time()
    result = svzerod.run(config)
    cpu = time.process_time() - start
    g = grid(tree, 1)  # svZeroDSolver writes the last beat from t = 0
    p, q = {}, {}
    for site in SITES:
        rows = result[result["name"] == tree.first_segment(site).name]
        t = rows["time"].to_numpy() - rows["time"].to_numpy()[0]
        p[site] = np.interp(g, t, rows["pressure_in"].to_numpy() / units.CGS_PER_SI["pressure"] / units.PA_PER_MMHG)
        q[site] = np.interp(g, t, rows["flow_in"].to_numpy())  # cm^3/s = ml/s
    return Run("svzerod", steps_per_beat, beats, p, q, cpu)


RUNNERS = {"ngspice": run_ngspice, "svzerod": run_svzerod}


def difference(a: Run, b: Run) -> dict[tuple[str, str], float]:
    """The largest absolute difference over the beat: (site, "pressure_mmhg" | "flow_ml_s") -> value."""
    out = {}
    for site in SITES:
        out[(site, "pressure_mmhg")] = float(np.max(np.abs(a.pressure_mmhg[site] - b.pressure_mmhg[site])))
        out[(site, "flow_ml_s")] = float(np.max(np.abs(a.flow_ml_s[site] - b.flow_ml_s[site])))
    return out


def pulse(run: Run) -> dict[tuple[str, str], float]:
    """Each waveform's range over the beat (what CONVERGED is a fraction of)."""
    out = {}
    for site in SITES:
        out[(site, "pressure_mmhg")] = float(np.ptp(run.pressure_mmhg[site]))
        out[(site, "flow_ml_s")] = float(np.ptp(run.flow_ml_s[site]))
    return out


@dataclass(frozen=True)
class Ladder:
    """One solver's runs, the step halved each time; ``change`` the last halving's difference."""

    solver: str
    runs: tuple[Run, ...]

    @property
    def finest(self) -> Run:
        return self.runs[-1]

    @property
    def change(self) -> dict[tuple[str, str], float]:
        return difference(self.runs[-1], self.runs[-2])

    def converged(self) -> bool:
        span = pulse(self.finest)
        return all(d <= CONVERGED * span[key] for key, d in self.change.items())


def ladder(tree: open_tree.OpenTree, solver: str, start_steps: int, beats: int = BEATS, max_runs: int = 6) -> Ladder:
    """Runs of ``solver`` from ``start_steps`` a beat, doubled until converged (``Ladder.converged``) or
    ``max_runs`` runs."""
    runs = [RUNNERS[solver](tree, start_steps, beats)]
    while True:
        runs.append(RUNNERS[solver](tree, runs[-1].steps_per_beat * 2, beats))
        lad = Ladder(solver, tuple(runs))
        if lad.converged() or len(runs) >= max_runs:
            return lad


@dataclass(frozen=True)
class SideBySide:
    """Both solvers' ladders on one tree, the agreement of their finest runs and its tolerance."""

    model_name: str
    ladders: dict[str, Ladder]

    @property
    def agreement(self) -> dict[tuple[str, str], float]:
        return difference(self.ladders["ngspice"].finest, self.ladders["svzerod"].finest)

    @property
    def tolerance(self) -> dict[tuple[str, str], float]:
        a, b = self.ladders["ngspice"].change, self.ladders["svzerod"].change
        span = pulse(self.ladders["svzerod"].finest)
        return {key: MARGIN * (a[key] + b[key]) + FLOOR * span[key] for key in a}

    def within(self) -> bool:
        tol = self.tolerance
        return all(d <= tol[key] for key, d in self.agreement.items())

    def equal_accuracy(self, solver: str) -> Run:
        """The solver's coarsest run within the tolerance of its own finest run."""
        lad, tol = self.ladders[solver], self.tolerance
        for run in lad.runs:
            if all(d <= tol[key] for key, d in difference(run, lad.finest).items()):
                return run
        return lad.finest


def compare(tree: open_tree.OpenTree, start_steps: dict[str, int], beats: int = BEATS, max_runs: int = 6) -> SideBySide:
    """Both solvers' convergence ladders on ``tree`` (``start_steps``: each solver's coarsest steps a beat)."""
    return SideBySide(tree.model_name, {s: ladder(tree, s, start_steps[s], beats, max_runs) for s in SOLVERS})
