"""``simulate(model)`` -> ``Solution``: the periodic steady state, read by vessel name.

    import generator as hs
    sol = hs.simulate(hs.Model.default())
    sol.time_s                        # the last steady beat, from 0 s
    sol.pressure_mmhg("asc_aorta")    # by vessel, block or node name
    sol.flow_ml_s("r_femoral")        # by vessel or valve name
    sol.metrics.aorta_systolic_mmhg   # the numbers of summary.json, typed
    sol.save("results")               # the complete results set, published as one unit

``simulate`` works in a private temporary folder and publishes nothing. ``Solution.save``
writes every file first into a staging folder (``<folder>/.run-*``); only a complete set
is moved into the folder, each file replaced atomically, under an exclusive lock (two runs
never interleave their files). A failed or interrupted save leaves the previous results
as they were and removes its staging folder.

Files of a results set (docs/summary-schema.md):
    summary.json        metrics of the last steady beat
    waveforms.csv       the last ``KEEP_BEATS`` beats, time from the start of the first: the named
                        sites (``generator.results.sites``), or every node (``save(waveforms="all")``)
    deck.cir            the model started from the periodic state found (IC= values): every
                        beat it simulates is the steady beat; it includes diodes.lib, beside it
    ngspice.log         the simulator's log of the final run (ngspice command-line backend)
    provenance.json     what made it (``Solution.fingerprint``, ``generator.model.provenance``): the
                        code, every data file by content hash, the model's content and changes, the
                        options and how it was run; its digest also heads MANIFEST.txt
    *.png               figures (``generator.results.plots.FIGURES``)
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from generator.errors import HemospiceError, InputError, Problem, suggest
from generator.io.files import atomic_write_text
from generator.io.frozen import digest as sha256_of, frozen
from generator.io.scratch import private_folder
from generator.model import periodic_state, provenance, units, variants
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble, compartments
from generator.netlist.initial_state import stored_volume_ml
from generator.netlist.layout import Layout
from generator.results import metrics
from generator.results import waveforms as results
from generator.run.engines import check_timeout, DEFAULT_TIMEOUT_S
from generator.simulation import plausibility, publish, steady
from generator.simulation.set_format import PROVENANCE

KEEP_BEATS = 2
MANIFEST = publish.MANIFEST
# every file a results set may hold: what a save does not write again is removed
RESULT_FILES = frozenset({"summary.json", "waveforms.csv", "deck.cir", publish.DIODE_LIBRARY, "ngspice.log", MANIFEST,
                          PROVENANCE,
                          "right_ventricle.png", "left_ventricle.png", "ascending_aorta.png", "pressure_path.png",
                          "terminal_flows.png", "aortic_root.png", "paths.png", "flow_shares.png", "pv_loop.png"})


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


@dataclass(frozen=True)
class Metrics:
    """The scalar metrics of summary.json as typed attributes (docs/summary-schema.md);
    the nested ones (per vessel, per valve, per bed) as dictionaries."""

    heart_rate_hz: float
    measured_period_s: float
    aorta_systolic_mmhg: float
    aorta_diastolic_mmhg: float
    aorta_mean_mmhg: float
    aorta_peaks: int
    aorta_two_peaks: bool
    lv_max_mmhg: float
    lv_min_mmhg: float
    rv_max_mmhg: float
    rv_min_mmhg: float
    cardiac_output_ml_s: float
    right_cardiac_output_ml_s: float
    stroke_volume_ml: float
    lv_volume_range_ml: float
    rv_volume_range_ml: float
    stressed_volume_ml: float
    steady_state: bool
    beats_simulated: int
    max_beat_change_mmhg: float
    valves: dict
    vessels: dict
    terminal_bed_flow_ml_s: dict

    @classmethod
    def from_summary(cls, summary: dict) -> "Metrics":
        return cls(**{f.name: summary[f.name] for f in fields(cls)})


@dataclass(frozen=True)
class Solution:
    """One periodic steady state of a model (what ``simulate`` returns). Immutable all the way
    down: ``summary`` is a read-only mapping (its nested mappings and lists too, ``io.frozen``), the
    waveforms' arrays are ``writeable=False``. ``digest``: the SHA-256 of what was computed (summary,
    waveforms, final state, log), taken when it is made; ``save`` refuses a solution whose content
    no longer matches it (changed behind the read-only views, or a copy with another summary)."""

    model: Model
    summary: dict
    beats: results.Waveforms  # the last KEEP_BEATS beats, on the simulator's time points, from 0 s
    steady: steady.SteadyState
    run: tuple[tuple[str, object], ...] = ()  # how ``simulate`` ran it (backend, steps, start, ...)
    digest: str = ""  # "": taken now, of the content given

    def __post_init__(self) -> None:
        object.__setattr__(self, "summary", frozen(self.summary))
        if not self.digest:
            object.__setattr__(self, "digest", self.content_digest())

    def content_digest(self) -> str:
        """The SHA-256 (``io.frozen.digest``) of what a results set is written from: the model's options,
        changes and data (by content), the summary, the kept beats' arrays, the final state and the simulator's log."""
        m = self.model  # its data by content too: a model swapped for one of other data is another solution
        return sha256_of(((m.variant.name, m.options, m.changes, m.valve_series_r, m.valve_leak_r,
                           provenance.content_sha256(m.data)), self.summary,
                       self.beats.time_s, self.beats.series, self.steady.final_state, self.steady.log))

    def check_unchanged(self) -> None:
        """Refuse (``HemospiceError``) a solution whose content is not what was computed."""
        if self.content_digest() != self.digest:
            raise HemospiceError("this solution's summary, waveforms or final state were changed after it was "
                                 "computed (its content no longer matches its digest): refusing to save edited "
                                 "results; simulate the model again (a changed model: Model.with_*)")

    def __repr__(self) -> str:
        """One line of key numbers (the dataclass's own, every array and the summary, was 177 338 characters)."""
        s = self.summary
        plausible = s.get("plausibility", {}).get("plausible")
        return (f"Solution({self.model!r}: aorta {s.get('aorta_systolic_mmhg', float('nan')):.1f} / "
                f"{s.get('aorta_diastolic_mmhg', float('nan')):.1f} mmHg, cardiac output "
                f"{s.get('cardiac_output_ml_s', float('nan')):.1f} ml/s, steady {s.get('steady_state')}, "
                f"circulation {plausible})")

    @property
    def fingerprint(self) -> dict:
        """What made this solution (``generator.model.provenance``): its model's (the data files as
        loaded) and how it ran; a Solution made otherwise: the backend and step of its summary."""
        s = self.summary
        return self.model.fingerprint(**(dict(self.run) or {"backend": s.get("backend"),
                                                            "steps_per_beat": s.get("steps_per_beat")}))

    @property
    def layout(self) -> Layout:
        return self.steady.layout

    @property
    def period_s(self) -> float:
        return self.layout.period_s

    @property
    def final_state(self) -> dict[str, float]:
        """The circuit's state at the end of the last beat, by element name (V across each
        capacitor, A through each inductor): where a related model may start (``simulate(start=)``)."""
        return dict(self.steady.final_state)

    def state_table(self) -> str:
        """``final_state`` as the CSV of a stored periodic state (``periodic_state.table_text``)."""
        return periodic_state.table_text(self.steady.final_state)

    @property
    def beat(self) -> results.Waveforms:
        """The last steady beat, time from 0 s."""
        end = self.beats.time_s[-1]
        w = self.beats.window(end - self.period_s, end)
        return results.Waveforms(w.time_s - w.time_s[0], w.series)

    @property
    def time_s(self) -> np.ndarray:
        return self.beat.time_s

    @property
    def metrics(self) -> Metrics:
        return Metrics.from_summary(self.summary)

    def _window(self, beats: str) -> results.Waveforms:
        if beats not in ("last", "all"):
            raise InputError([Problem("solution", "unknown choice of beats", value=str(beats), allowed="last, all")])
        return self.beat if beats == "last" else self.beats

    def _sites(self) -> list[str]:
        nodes = [k[len("pressure:"):] for k in self.beats.series if k.startswith("pressure:")]
        return list(dict.fromkeys(list(self.layout.vessel_node) + nodes))

    def node_of(self, site: str) -> str:
        """The circuit node whose pressure is ``site``'s: a vessel, a block or a node name."""
        if site in self.layout.vessel_node:
            return self.layout.vessel_node[site]
        if f"pressure:{site}" in self.beats.series:
            return site
        raise InputError([Problem("solution", f"unknown site{suggest(str(site), self._sites())}", value=str(site),
                                  allowed="a vessel, a block or a circuit node")])

    def pressure_mmhg(self, site: str, beats: str = "last") -> np.ndarray:
        """Pressure at a vessel (its pressure node), block or node, mmHg, on ``time_s``
        (``beats="all"``: on ``beats.time_s``, the kept beats)."""
        w = self._window(beats)
        return w.pressure(self.node_of(site))

    def flow_ml_s(self, site: str, beats: str = "last") -> np.ndarray:
        """Flow into a vessel (its first compartment) or through a valve, ml/s."""
        w = self._window(beats)
        if site in self.layout.vessel_flow:
            return w.flow(self.layout.vessel_flow[site])
        if site in self.layout.valve_meter:
            return w.flow(self.layout.valve_meter[site])
        choices = list(self.layout.vessel_flow) + list(self.layout.valve_meter)
        raise InputError([Problem("solution", f"unknown vessel or valve{suggest(str(site), choices)}", value=str(site),
                                  allowed="a vessel or a valve (aortic, mitral, tricuspid, pulmonary)")])

    def volume_ml(self, chamber: str, beats: str = "last") -> np.ndarray:
        """Stressed volume of ``left_ventricle`` or ``right_ventricle``, ml."""
        w = self._window(beats)
        key = f"volume:{chamber}"
        if key not in w.series:
            choices = [k[len("volume:"):] for k in w.series if k.startswith("volume:")]
            raise InputError([Problem("solution", f"unknown chamber{suggest(str(chamber), choices)}",
                                      value=str(chamber), allowed=", ".join(choices))])
        return w[key]

    def to_dataframe(self, beats: str = "last"):
        """The waveforms as a pandas DataFrame indexed by ``time_s``: columns
        ``<site>.pressure_mmhg`` for every vessel and block, ``<vessel or valve>.flow_ml_s``,
        ``<chamber>.volume_ml``. Needs pandas (``pip install 'hemospice[pandas]'``)."""
        try:
            import pandas as pd
        except ImportError:
            raise HemospiceError("to_dataframe needs pandas: pip install 'hemospice[pandas]'") from None
        w = self._window(beats)
        columns = {}
        for site, node in self.layout.vessel_node.items():
            columns[f"{site}.pressure_mmhg"] = w.pressure(node)
        for site in ("left_ventricle", "right_ventricle", "aortic_root", "pulm_root"):
            columns[f"{site}.pressure_mmhg"] = w.pressure(site)
        for site, element in list(self.layout.vessel_flow.items()) + list(self.layout.valve_meter.items()):
            columns[f"{site}.flow_ml_s"] = w.flow(element)
        for key, values in w.series.items():
            if key.startswith("volume:"):
                columns[f"{key[len('volume:'):]}.volume_ml"] = values
        return pd.DataFrame(columns, index=pd.Index(w.time_s, name="time_s"))

    def plot(self, sites: tuple[str, ...] = ("left_ventricle", "asc_aorta", "r_femoral", "right_ventricle"), ax=None):
        """Pressures at ``sites`` over the last beat; returns the matplotlib Figure."""
        if ax is None:
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(7, 3.6))
        else:
            fig = ax.figure
        for site in sites:
            ax.plot(self.time_s, self.pressure_mmhg(site), label=site, lw=1.4)
        ax.set_xlabel("time in the beat (s)")
        ax.set_ylabel("pressure (mmHg)")
        ax.set_title(f"{self.model.convention} convention" + (f"; {'; '.join(self.model.changes)}" if self.model.changes else ""),
                     fontsize=8)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        return fig

    def deck(self, folder: Path | str | None = None, beats: int = steady.FIRST_RUN_BEATS) -> str:
        """The netlist of the model started from its periodic state; it includes ``diodes.lib`` by its own
        name (``publish``). ``folder``: also written there, as deck.cir with diodes.lib beside it."""
        text = publish.deck_text(self, beats)
        if folder is not None:
            Path(folder).mkdir(parents=True, exist_ok=True)
            atomic_write_text(Path(folder) / publish.DIODE_LIBRARY, publish.library_text())
            atomic_write_text(Path(folder) / "deck.cir", text)
        return text

    def save(self, folder: Path | str, figures: bool = True, waveforms: str = "sites") -> Path:
        """Publish the complete results set into ``folder`` (module docstring; ``publish.save``); returns it.
        The folder then holds this run's set and nothing of an earlier one: files of a results
        set that this run does not write (figures after ``figures=False``, ngspice.log after the
        PySpice backend) are removed; ``MANIFEST.txt`` lists the set with a SHA-256 of each file.
        ``waveforms``: ``"sites"`` (the named sites, ``generator.results.sites``) or ``"all"`` (every node)."""
        return publish.save(self, Path(folder), figures, waveforms, steady.FIRST_RUN_BEATS, RESULT_FILES)


def simulate(model: Model, *, backend: str = "ngspice", steps_per_beat: int | None = None,
             timeout_s: float = DEFAULT_TIMEOUT_S, progress: bool = False,
             start: dict[str, float] | None = None, tolerance: float = 1.0,
             max_runs: int = steady.MAX_RUNS) -> Solution:
    """The periodic steady state of ``model`` (``generator.simulation.steady``), computed in a
    private temporary folder; nothing is published (``Solution.save`` does that).

    ``start``: a known state to start from, by element name (``Solution.final_state`` of a
    related model, e.g. a scenario's base); None: the model's stored periodic steady state;
    ``{}``: the mean-flow state. ``tolerance`` scales the steady criterion's tolerances."""
    if not isinstance(model, Model):
        raise InputError([Problem("simulate", "expects a generator.Model (for example Model.default())",
                                  value=type(model).__name__)])
    check_timeout(timeout_s)
    steps = Experiment(steady.FIRST_RUN_BEATS, steps_per_beat).steps(model.default_steps_per_beat)
    with private_folder(prefix="hemospice-", what="temporary directory") as tmp:
        ss = steady.solve(model, tmp / "work", steps, backend, timeout_s=timeout_s, progress=progress,
                          start=start, tolerance=tolerance, max_runs=max_runs)
    summary, keep = summarise(ss, model, backend, steps)
    run = (("backend", backend), ("steps_per_beat", steps), ("start", provenance.start_kind(start)),
           ("tolerance", tolerance), ("max_runs", max_runs))
    return Solution(model, summary, keep, ss, run)


KEY_ROWS = (
    ("aortic pressure (mmHg)", "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "120 / 68"),
    ("left ventricle (mmHg)", "lv_max_mmhg", "lv_min_mmhg", "120 / 11"),
    ("right ventricle (mmHg)", "rv_max_mmhg", "rv_min_mmhg", "29 / 7"),
)


def key_table(summary: dict, bands: dict[str, tuple[float, float]] | None = None) -> str:
    """The short table ``make simulate`` prints: the paper model beside the paper's numbers; the
    physiological model beside its target bands (``bands``: target -> (low, high), from
    data/physiological/targets.csv; the caller loads them)."""
    variant = variants.VARIANTS.get(summary.get("model"))
    if variant is not None and not variant.paper_figures:  # no paper numbers to stand beside: its target bands
        return _physiological_key_table(summary, bands or {})
    lines = [f"{'quantity':<30}{'hemospice':>18}{'paper':>12}"]
    for label, a, b, paper in KEY_ROWS:
        lines.append(f"{label:<30}{summary[a]:>8.1f} / {summary[b]:<7.1f}{paper:>12}")
    lines.append(f"{'cardiac output (ml/s)':<30}{summary['cardiac_output_ml_s']:>12.1f}{'100':>18}")
    lines.append(f"{'stroke volume (ml)':<30}{summary['stroke_volume_ml']:>12.1f}")
    lines.append(f"{'aortic pressure two peaks':<30}{str(summary['aorta_two_peaks']):>12}{'yes':>18}")
    rf = ", ".join(f"{v} {summary['valves'][v]['regurgitant_fraction'] * 100:.2f} %" for v in metrics.VALVES)
    lines.append(f"regurgitant fractions: {rf}")
    lines.append(_steady_line(summary))
    return "\n".join(lines)


def _steady_line(summary: dict) -> str:
    line = (f"steady state: {summary['steady_state']} after {summary['beats_simulated']} beats in "
            f"{summary['simulator_runs']} runs (largest beat-to-beat change {summary['max_beat_change_mmhg']:.3f} mmHg)")
    if "plausibility" not in summary:  # a results set from before the checks
        return line
    failed = plausibility.failures(summary)
    checks = len(summary["plausibility"]["checks"])
    return line + ("\ncirculation: NO, " + "; ".join(failed) if failed else
                   f"\ncirculation: yes ({checks} plausibility checks, summary.json 'plausibility')")


def _physiological_key_table(s: dict, bands: dict[str, tuple[float, float]]) -> str:
    def band(*names: str) -> str:
        got = [bands[n] for n in names if n in bands]
        return " / ".join(f"{lo:g}-{hi:g}" for lo, hi in got) if len(got) == len(names) else "-"

    z, mp = s["aortic_input_impedance"], s["mean_pressure_mmhg"]
    rv_ef = (s["rv_edv_ml"] - s["rv_esv_ml"]) / s["rv_edv_ml"]
    rows = [("aortic root (mmHg)", f"{s['aortic_root_systolic_mmhg']:.1f} / {s['aortic_root_diastolic_mmhg']:.1f}",
             band("aortic_root_systolic_mmhg", "aortic_root_diastolic_mmhg")),
            ("aortic root mean (mmHg)", f"{s['aortic_root_mean_mmhg']:.1f}", band("aortic_root_mean_mmhg")),
            ("Zc / Z0 (mmHg s/ml)", f"{z['zc_mmhg_s_per_ml']:.3f} / {z['z0_mmhg_s_per_ml']:.3f}",
             band("characteristic_impedance_mmhg_s_per_ml", "input_resistance_mmhg_s_per_ml")),
            ("carotid-femoral PWV (m/s)", f"{s['pwv_cf_m_s']:.2f}", band("pwv_cf_m_s")),
            ("cardiac output (ml/s)", f"{s['cardiac_output_ml_s']:.1f}", band("cardiac_output_ml_s")),
            ("LV EDV (ml) / EF", f"{s['lv_edv_ml']:.0f} / {s['lv_ejection_fraction']:.2f}",
             band("lv_edv_ml", "lv_ejection_fraction")),
            ("RV EDV (ml) / EF", f"{s['rv_edv_ml']:.0f} / {rv_ef:.2f}", band("rv_edv_ml", "rv_ejection_fraction")),
            ("peak aortic flow (ml/s)", f"{s['peak_aortic_flow_ml_s']:.0f}", band("peak_aortic_flow_ml_s")),
            ("RA / LA / PA mean (mmHg)", f"{mp['right_atrium']:.1f} / {mp['left_atrium']:.1f} / "
             f"{mp['pulmonary_artery']:.1f}", band("right_atrium_mean_mmhg", "left_atrium_mean_mmhg",
                                                   "pulmonary_artery_mean_mmhg"))]
    lines = [f"{'quantity':<30}{'hemospice':>18}   target band"]
    lines += [f"{label:<30}{value:>18}   {b}" for label, value, b in rows]
    rf = ", ".join(f"{v} {s['valves'][v]['regurgitant_fraction'] * 100:.2f} %" for v in metrics.VALVES)
    lines.append(f"regurgitant fractions: {rf}")
    lines.append("output to: " + ", ".join(f"{g} {v:.1f} %" for g, v in s["flow_share_percent"].items()))
    lines.append(_steady_line(s))
    return "\n".join(lines)
