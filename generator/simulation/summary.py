"""summary.json's content: the metrics of the last steady beat and how it was reached
(``summarise``), and the key paths of its numbers for a model without simulating it
(``metric_paths``: the metric code run on a synthetic beat). docs/summary-schema.md."""

from __future__ import annotations

import numpy as np

from generator.model import units
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble, compartments
from generator.netlist.initial_state import stored_volume_ml
from generator.results import metrics
from generator.results import waveforms as results
from generator.simulation import plausibility, steady

KEEP_BEATS = 2


def measured_period_s(w: results.Waveforms, meter: str, nominal_s: float) -> float:
    """The beat period read off the simulated waveform: the time between the last opening of
    the valve ``meter`` (its flow rising through half its maximum, interpolated between the
    simulator's points) and the same rise one beat earlier (of the earlier rises, the one
    nearest to ``nominal_s`` before it: a ringing flow rises through the level several times a beat)."""
    t, q = w.time_s, w.flow(meter)
    level = 0.5 * float(q.max())
    up = np.nonzero((q[:-1] < level) & (q[1:] >= level))[0]
    cross = np.array([t[i] + (level - q[i]) * (t[i + 1] - t[i]) / (q[i + 1] - q[i]) for i in up])
    if len(cross) < 2:
        return float("nan")
    gaps = cross[-1] - cross[:-1]
    return float(gaps[np.argmin(np.abs(gaps - nominal_s))])


def summarise(ss: steady.SteadyState, model: Model, backend: str,
              steps_per_beat: int) -> tuple[dict, results.Waveforms]:
    """summary.json's content and the kept beats (time from 0 at the first kept beat)."""
    layout, circuit, options = ss.layout, ss.circuit, model.options
    T = layout.period_s
    end = ss.beats_in_last_run * T
    # the simulator's own time points: integrals of the valve flows stay exact (results/waveforms.py)
    keep = results.waveforms(ss.raw, circuit, layout, end - KEEP_BEATS * T, end)
    keep = results.Waveforms(keep.time_s - keep.time_s[0], keep.series)
    beat = keep.window(keep.time_s[-1] - T, keep.time_s[-1])
    m = metrics.beat_metrics(beat, layout, model.heart_rate_hz)
    per = ss.periodicity
    conv = units.convention(options.convention)
    summary = {
        **m,
        "measured_period_s": measured_period_s(keep, layout.valve_meter["aortic"], T),
        "beats_simulated": ss.beats_simulated, "simulator_runs": ss.runs,
        "steady_state": per.steady, "max_beat_change_mmhg": per.max_beat_change_mmhg,
        "max_beat_change_node": per.worst_node, "max_stroke_volume_change": per.max_stroke_change,
        "valve_flow_imbalance": per.flow_imbalance,
        "steady_state_criterion": {"pressure_mmhg": steady.PRESSURE_TOL_MMHG,
                                   "stroke_volume_relative": steady.STROKE_TOL,
                                   "flow_imbalance_relative": steady.STROKE_TOL},
        "convention": options.convention, "valve_set": options.valve_set,
        "compartments": options.compartments, "compartments_for": dict(options.compartments_for),
        "model_changes": list(model.changes),
        "backend": backend, "steps_per_beat": steps_per_beat, "period_s": T,
        "stressed_volume_ml": stored_volume_ml(circuit, conv, sum(layout.ventricle_v0_ml.values())),
        "compartment_total": sum(compartments.count(model, v.name) for v in model.data.vessels),
        "capacitance": metrics.capacitance_totals(circuit, layout),
        "steady_state_history": ss.history,
    }
    held_ml = stored_volume_ml(circuit, conv, sum(layout.ventricle_v0_ml.values()), state=ss.final_state)
    summary["plausibility"] = plausibility.entry(plausibility.judge(
        beat, circuit, layout, summary, model.data.parameters["stressed_volume"].value, per, held_ml))
    return summary, keep


def metric_paths(model: Model) -> frozenset[str]:
    """The key paths of summary.json that hold a number (or null) for ``model``: found by
    running the metric code itself on a synthetic beat of the model's circuit (every vector a
    sine; no simulator, milliseconds), so the set cannot drift from what ``simulate`` writes.
    Only the shape is used; the synthetic numbers are thrown away."""
    return frozenset(numeric_paths(_synthetic_summary(model)))


def _synthetic_summary(model: Model) -> dict:
    from generator.io.rawfile import RawData
    from generator.netlist.circuit import GROUND

    steps = 64
    circuit, layout = assemble.build(model, Experiment(KEEP_BEATS, steps))
    T = layout.period_s
    t = np.linspace(0.0, KEEP_BEATS * T, KEEP_BEATS * steps + 1)
    names = ["time"] + [f"v({n})" for n in circuit.nodes() if n != GROUND] + [
        f"i({e.name})" for e in circuit.elements() if e.kind in "LV"]
    columns = [t] + [2.0 + np.sin(2 * np.pi * t / T + 0.1 * k) for k in range(len(names) - 1)]
    raw = RawData("synthetic", [n.lower() for n in names], np.column_stack(columns))
    ss = steady.SteadyState(circuit, layout, raw, KEEP_BEATS, KEEP_BEATS, 1,
                            steady.Periodicity(0.0, "", 0.0, "", 0.0),
                            final_state={e.name: e.ic or 0.0 for e in circuit.elements() if e.kind in "CL"})
    summary, _ = summarise(ss, model, "synthetic", steps)
    return summary


def null_or_yes_no_paths(model: Model) -> frozenset[str]:
    """Of ``metric_paths``, those that are null for this model whatever it simulates (the paper
    model's ventricular volumes) or a yes/no (``steady_state``): no output to analyse."""
    summary = _synthetic_summary(model)
    out = set()
    for path in numeric_paths(summary):
        node = summary
        for part in path.split("."):
            node = node[part]
        if isinstance(node, bool) or (node is None and not path.startswith("incisura.")):
            out.add(path)
    return frozenset(out)


def numeric_paths(node, prefix: str = ""):
    """Key paths of the numbers, booleans and nulls of a nested dict."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from numeric_paths(value, f"{prefix}.{key}" if prefix else str(key))
    elif node is None or isinstance(node, (bool, int, float)):
        yield prefix
