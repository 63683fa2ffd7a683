"""Periodic steady state: where "steady" is decided.

Criterion (all must hold for the last simulated beat):
    * every node's pressure within ``PRESSURE_TOL_MMHG`` (0.1 mmHg) of its value at
      the same instant one beat earlier, on the output grid;
    * every valve's net stroke volume within ``STROKE_TOL`` (0.5 %) of the beat before;
    * flow balance: the four valves' net volumes within ``STROKE_TOL`` of each other.
      The first two alone are too weak for the slow modes: 1 ml a beat still moving
      into the veins (109 ml/mmHg) changes their pressure by only 0.01 mmHg a beat.

Method. One beat maps the circuit's state x (capacitor voltages, inductor
currents) to the next, x_{k+1} = F(x_k); the periodic state is F's fixed point.
F is nearly affine (the valves switch at nearly the same instants from beat to
beat), and its slow modes (blood moving between the large venous and pulmonary
compliances) decay over tens of beats, while everything else settles within a
beat. So instead of simulating tens of beats we:

1. start where the answer is: the model's stored periodic state (``make netlists``), or
   for a changed model its base's periodic state (``initial_state.start_state``), with
   every node voltage as .ic so the first time point is consistent; and simulate
   ``CHECK_BEATS`` (2) beats. A named model is steady there: 2 beats in all.
2. Otherwise continue from the last beat-end state (the same beat map, so the runs' states
   form one sequence x_0, x_1, ...) until ``MPE_STATES`` (6) states are known, and
   extrapolate the fixed point with minimal polynomial extrapolation (MPE; Sidi, Ford &
   Smith 1986): weights g_j with sum 1 that best cancel the differences x_{j+1} - x_j,
   then x* = sum g_j x_j (node voltages with the same weights). Because the weights sum
   to 1, the total stored volume, which the closed loop conserves, is kept exactly;
3. check x* with two beats; stop when the criterion holds, else go on from 2 with x*.

Without a known state (another compartment count, a data folder without stored states)
the first run is ``FIRST_RUN_BEATS`` (10) beats from the mean-flow state, whose first
beat carries a fast start-up transient and is left out of the sequence.

Each run is a fresh deck generated with the new initial conditions, kept in
the run folder.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from generator.errors import SimulationError
from generator.io.rawfile import RawData
from generator.io.frozen import frozen
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.circuit import Circuit, check
from generator.netlist.layout import Layout
from generator.netlist.text import write
from generator.results import waveforms as results
from generator.run import engines

PRESSURE_TOL_MMHG = 0.1
STROKE_TOL = 0.005
CURRENT_WEIGHT_OHM = 1e4  # scales inductor currents (A) to volts in the extrapolation
FIRST_RUN_BEATS = Experiment().beats  # the committed netlist's beats
CHECK_BEATS = 2  # a run that only checks a state: two beats, the second against the first
MPE_STATES = 6  # beat-end states (x_0 .. x_5) in one extrapolation: enough for the slow modes
MAX_RUNS = 8


@dataclass(frozen=True)
class Periodicity:
    max_beat_change_mmhg: float
    worst_node: str
    max_stroke_change: float  # relative, beat to beat
    worst_valve: str
    flow_imbalance: float  # (max - min) / max of the four valves' net volumes in the last beat

    @property
    def steady(self) -> bool:
        return self.meets(1.0)

    def meets(self, scale: float) -> bool:
        """The criterion with every tolerance times ``scale`` (1: the harness's own)."""
        return (self.max_beat_change_mmhg <= scale * PRESSURE_TOL_MMHG and self.max_stroke_change <= scale * STROKE_TOL
                and self.flow_imbalance <= scale * STROKE_TOL)


@dataclass(frozen=True)
class SteadyState:
    circuit: Circuit  # circuit of the last run (its ICs are the accepted initial state)
    layout: Layout
    raw: RawData
    beats_in_last_run: int
    beats_simulated: int  # over all runs
    runs: int
    periodicity: Periodicity
    history: list[dict] = field(default_factory=list)
    final_state: dict[str, float] = field(default_factory=dict)  # state at the end of the last run
    log: str = ""  # the simulator's log of the last run (empty for in-process engines)

    def __post_init__(self) -> None:  # immutable all the way down (io.frozen): what a Solution saves
        object.__setattr__(self, "history", frozen(self.history))
        object.__setattr__(self, "final_state", frozen(self.final_state))


def periodicity(raw: RawData, circuit: Circuit, layout: Layout, beats: int,
                step_s: float) -> Periodicity:
    """Compare beat ``beats`` with beat ``beats - 1`` of a run."""
    T = layout.period_s
    w = results.waveforms(raw, circuit, layout, (beats - 2) * T, beats * T, step_s)
    n = int(round(T / step_s))
    worst, worst_node = 0.0, ""
    for name, v in w.series.items():
        if name.startswith("pressure:"):
            d = float(np.max(np.abs(v[n:] - v[: len(v) - n])))
            if d > worst:
                worst, worst_node = d, name[len("pressure:"):]
    worst_sv, worst_valve, nets = 0.0, "", []
    for valve, meter in layout.valve_meter.items():
        sv = [results.volume_ml(raw, meter, (beats - 2 + k) * T, (beats - 1 + k) * T, layout.convention)
              for k in (0, 1)]
        nets.append(sv[1])
        rel = abs(sv[1] - sv[0]) / max(abs(sv[1]), 1e-12)
        if rel > worst_sv:
            worst_sv, worst_valve = rel, valve
    imbalance = (max(nets) - min(nets)) / max(abs(max(nets)), 1e-12)
    return Periodicity(worst, worst_node, worst_sv, worst_valve, float(imbalance))


def _weights(circuit: Circuit, names: list[str]) -> np.ndarray:
    """Inductor currents scaled to volts; the stored-energy norm (sqrt(C) V, sqrt(L) I) was tried
    and took as many beats on the gallery (51 against 51 for the paper model's seven scenarios)."""
    return np.array([CURRENT_WEIGHT_OHM if n.startswith("L_") else 1.0 for n in names])


def mpe_weights(states: list[np.ndarray]) -> np.ndarray:
    """The weights g (sum 1) of minimal polynomial extrapolation: limit = sum g_j x_j."""
    x = np.column_stack(states)
    u = np.diff(x, axis=1)  # u_j = x_{j+1} - x_j
    k = u.shape[1] - 1
    g = np.zeros(x.shape[1])
    g[-1] = 1.0
    if k < 1:
        return g
    c, *_ = np.linalg.lstsq(u[:, :k], -u[:, k], rcond=None)
    c = np.append(c, 1.0)
    if abs(c.sum()) < 1e-12:
        return g
    g[: k + 1] = c / c.sum()
    g[k + 1:] = 0.0
    return g


@dataclass(frozen=True)
class Run:
    """One simulator run of ``solve``, as it ends (what ``on_run`` is given): its number (from 1),
    its beats, circuit, layout and vectors, and its last beat against the one before."""

    number: int
    beats: int
    circuit: Circuit
    layout: Layout
    raw: RawData
    periodicity: Periodicity
    final: bool  # the run whose state ``solve`` returns


def solve(model: Model, workdir: Path, steps_per_beat: int | None = None,
          backend: str = "ngspice", timeout_s: float = engines.DEFAULT_TIMEOUT_S,
          max_runs: int = MAX_RUNS, progress: bool = True, start: dict[str, float] | None = None,
          tolerance: float = 1.0, on_run: Callable[[Run], None] | None = None,
          cancel: threading.Event | None = None) -> SteadyState:
    """Simulate to the periodic steady state (module docstring).

    ``start``: a known state to start from (the steady state of a scenario's base), matched by
    element name; None: the model's stored periodic state (``initial_state.start_state``);
    ``{}``: the mean-flow state. ``tolerance``: the criterion's tolerances times this.
    ``on_run``: called with each ``Run`` as it ends (the interactive page draws its beats);
    ``cancel``: set, the solve stops (``engines.Cancelled``): between runs, and ngspice within a run.
    """
    workdir.mkdir(parents=True, exist_ok=True)
    steps_per_beat = Experiment(steps_per_beat=steps_per_beat).steps(model.default_steps_per_beat)
    library = assemble.include_path(workdir)
    simulator = engines.engine(backend)
    circuit, layout = assemble.build(model, Experiment(CHECK_BEATS, steps_per_beat), start=start,
                                     diode_library=library)
    started = layout.start
    # from a known state (stored, or the base's) two beats show whether it is steady already;
    # from the mean-flow start the first run lets the fast start-up transient die out
    beats = CHECK_BEATS if started == "known" else FIRST_RUN_BEATS
    state: dict[str, float] = {e.name: e.ic for e in circuit.elements() if e.kind in "CL"}
    state.update({f"v({n})": v for n, v in circuit.node_ic})
    sequence: list[dict[str, float]] = [state] if started == "known" else []
    total, history = 0, []
    how = dict(timeout_s=timeout_s, progress=progress)  # an engine's run takes cancel only when it is given
    if cancel is not None:
        how["cancel"] = cancel
    for k in range(1, max_runs + 1):
        if k > 1 or beats != CHECK_BEATS:  # (the first circuit is the one built above)
            circuit, layout = assemble.build(model, Experiment(beats, steps_per_beat), state=state,
                                             diode_library=library)
            layout = replace(layout, start=started)
        check(circuit)
        circuit, layout, raw = _run_deck(simulator, model, circuit, layout, state, k, beats, steps_per_beat, library,
                                         workdir, how)
        total += beats
        step = layout.period_s / steps_per_beat
        per = periodicity(raw, circuit, layout, beats, step)
        history.append({"run": k, "beats": beats, "max_beat_change_mmhg": per.max_beat_change_mmhg,
                        "worst_node": per.worst_node, "max_stroke_change": per.max_stroke_change,
                        "flow_imbalance": per.flow_imbalance})
        last = per.meets(tolerance) or k == max_runs
        if on_run is not None:
            on_run(Run(k, beats, circuit, layout, raw, per, last))
        engines.check_cancel(cancel)
        if last:
            final = results.format_state(results.state_at(raw, circuit, beats * layout.period_s))
            log_file = workdir / f"steady_{k}.log"
            log = log_file.read_text(errors="replace") if log_file.exists() else ""
            return SteadyState(circuit, layout, raw, beats, total, k, per, history, final, log)
        # beat-end states, node voltages included: a run continued from its last one is the same
        # beat map, so the states of consecutive runs form one sequence
        sequence += [results.format_state(x) for x in
                     results.states_at(raw, circuit, [j * layout.period_s for j in range(1, beats + 1)])]
        if len(sequence) < MPE_STATES:
            state, beats = sequence[-1], MPE_STATES - len(sequence)
            continue
        names = [e.name for e in circuit.elements() if e.kind in "CL"]
        weight = _weights(circuit, names)
        g = mpe_weights([np.array([x[n] for n in names]) * weight for x in sequence])
        keys = list(sequence[0])  # node voltages (.ic) move with the same weights as the states
        x_star = np.column_stack([[x[n] for n in keys] for x in sequence]) @ g
        if not np.all(np.isfinite(x_star)):
            raise SimulationError("steady-state extrapolation produced non-finite values")
        state = results.format_state(dict(zip(keys, x_star)))
        sequence, beats = [state], CHECK_BEATS
    raise AssertionError("unreachable")


def _run_deck(simulator, model: Model, circuit: Circuit, layout: Layout, state: dict[str, float], k: int, beats: int,
              steps_per_beat: int, library: str, workdir: Path, how: dict) -> tuple[Circuit, Layout, RawData]:
    """Run ``circuit`` as ``steady_<k>.cir``; returns the circuit run (another one after the retry
    below), its layout and its vectors."""
    deck_path = workdir / f"steady_{k}.cir"
    deck_path.write_text(write(circuit), encoding="utf-8")
    try:
        return circuit, layout, simulator.run(deck_path, workdir, name=f"steady_{k}", **how)
    except SimulationError as exc:
        if not circuit.node_ic or "initial timepoint" not in str(exc):
            raise
    # a valve conducting at the start: ngspice can fail at its first time point with
    # every node's .ic (measured once in 640 runs of the physiological model); the
    # capacitor and inductor ICs alone still hold the whole state
    state = {n: v for n, v in state.items() if not n.startswith("v(")}
    retried, new_layout = assemble.build(model, Experiment(beats, steps_per_beat), state=state, diode_library=library)
    new_layout = replace(new_layout, start=layout.start)
    deck_path.write_text(write(retried), encoding="utf-8")
    return retried, new_layout, simulator.run(deck_path, workdir, name=f"steady_{k}", **how)
