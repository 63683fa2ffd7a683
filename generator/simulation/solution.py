"""``simulate(model)`` -> ``Solution``: the periodic steady state, read by vessel name.

    import generator as hs
    sol = hs.simulate(hs.Model.default())
    sol.time_s                        # the last steady beat, from 0 s
    sol.pressure_mmhg("asc_aorta")    # by vessel, block or node name
    sol.flow_ml_s("r_femoral")        # by vessel or valve name
    sol.metrics.aorta_systolic_mmhg   # every number of summary.json by flat name (named_metrics)
    sol.pressure_mmhg("LV")           # abbreviations of sites: data/site_aliases.csv (model.sites)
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

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generator.errors import HemospiceError, InputError, Problem, suggest
from generator.io.files import atomic_write_text
from generator.io.frozen import digest as sha256_of, frozen
from generator.io.scratch import private_folder
from generator.model import periodic_state, provenance, sites
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist.layout import Layout
from generator.results import waveforms as results
from generator.run.engines import check_timeout, DEFAULT_TIMEOUT_S
from generator.simulation import display, publish, steady
from generator.simulation.display import key_table, _steady_line  # noqa: F401 (the CLI's and tests' names)
from generator.simulation.named_metrics import Metrics
from generator.simulation.set_format import PROVENANCE
from generator.simulation.summary import (  # noqa: F401 (named here for the studies and reports)
    KEEP_BEATS, measured_period_s, metric_paths, null_or_yes_no_paths, numeric_paths, summarise)

MANIFEST = publish.MANIFEST
CHAMBER_VALVES = {  # flow_ml_s of a chamber (LV, ...): the flows through its valves, in and out
    "left_ventricle": "flow_ml_s('mitral') in, flow_ml_s('aortic') out",
    "right_ventricle": "flow_ml_s('tricuspid') in, flow_ml_s('pulmonary') out",
    "left_atrium": "flow_ml_s('mitral') out", "right_atrium": "flow_ml_s('tricuspid') out"}
# every file a results set may hold: what a save does not write again is removed
RESULT_FILES = frozenset({"summary.json", "waveforms.csv", "deck.cir", publish.DIODE_LIBRARY, "ngspice.log", MANIFEST,
                          PROVENANCE,
                          "right_ventricle.png", "left_ventricle.png", "ascending_aorta.png", "pressure_path.png",
                          "terminal_flows.png", "aortic_root.png", "paths.png", "flow_shares.png", "pv_loop.png"})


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
        """Every number of summary.json by one flat name (``simulation.named_metrics``)."""
        return Metrics(self.summary)

    def _repr_html_(self) -> str:
        """The key numbers beside the model's reference bands, for a notebook (``display.solution_html``)."""
        return display.solution_html(self)

    def _window(self, beats: str) -> results.Waveforms:
        if beats not in ("last", "all"):
            raise InputError([Problem("solution", "unknown choice of beats", value=str(beats), allowed="last, all")])
        return self.beat if beats == "last" else self.beats

    def _sites(self) -> list[str]:
        nodes = [k[len("pressure:"):] for k in self.beats.series if k.startswith("pressure:")]
        return list(dict.fromkeys(list(self.layout.vessel_node) + nodes))

    def node_of(self, site: str) -> str:
        """The circuit node whose pressure is ``site``'s: a vessel, a block or a node name, or an
        abbreviation of one (``LV``, ``RA``, ``PA``, ``Ao``: ``model.sites``)."""
        root = self.model.root_vessel
        given, site = site, sites.resolve(site, self._sites(), root)
        if site in self.layout.vessel_node:
            return self.layout.vessel_node[site]
        if f"pressure:{site}" in self.beats.series:
            return site
        raise InputError([Problem("solution", f"unknown site{suggest(str(given), self._sites())}{sites.note(given, root)}",
                                  value=str(given),
                                  allowed="a vessel, a block or a circuit node")])

    def pressure_mmhg(self, site: str, beats: str = "last") -> np.ndarray:
        """Pressure at a vessel (its pressure node), block or node, mmHg, on ``time_s``
        (``beats="all"``: on ``beats.time_s``, the kept beats)."""
        w = self._window(beats)
        return w.pressure(self.node_of(site))

    def flow_ml_s(self, site: str, beats: str = "last") -> np.ndarray:
        """Flow into a vessel (its first compartment) or through a valve, ml/s (``Ao``: the tree's root)."""
        w = self._window(beats)
        root = self.model.root_vessel
        given, site = site, sites.resolve(site, list(self.layout.vessel_flow) + list(self.layout.valve_meter), root)
        if site in self.layout.vessel_flow:
            return w.flow(self.layout.vessel_flow[site])
        if site in self.layout.valve_meter:
            return w.flow(self.layout.valve_meter[site])
        choices = list(self.layout.vessel_flow) + list(self.layout.valve_meter)
        valve = CHAMBER_VALVES.get(sites.resolve(given, CHAMBER_VALVES))  # a chamber: the flows through its valves
        through = f" (a chamber's flows are its valves': {valve})" if valve else ""
        raise InputError([Problem("solution", f"unknown vessel or valve{suggest(str(given), choices)}{sites.note(given, root)}"
                                  f"{through}",
                                  value=str(given),
                                  allowed="a vessel or a valve (aortic, mitral, tricuspid, pulmonary)")])

    def volume_ml(self, chamber: str, beats: str = "last") -> np.ndarray:
        """Stressed volume of ``left_ventricle`` or ``right_ventricle`` (``LV``, ``RV``), ml."""
        w = self._window(beats)
        choices = [k[len("volume:"):] for k in w.series if k.startswith("volume:")]
        key = f"volume:{sites.resolve(chamber, choices)}"
        if key not in w.series:
            raise InputError([Problem("solution", f"unknown chamber{suggest(str(chamber), choices)}{sites.note(chamber)}",
                                      value=str(chamber), allowed=", ".join(choices))])
        return w[key]

    def to_dataframe(self, beats: str = "last"):
        """The waveforms as a pandas DataFrame indexed by ``time_s``: columns
        ``<site>.pressure_mmhg`` for every vessel and block, ``<vessel or valve>.flow_ml_s``,
        ``<chamber>.volume_ml``. Needs pandas (``pip install 'hemospice[pandas]'``)."""
        pd = display.require_pandas("Solution.to_dataframe")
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

    def plot(self, sites: tuple[str, ...] | None = None, ax=None, label: str | None = None):
        """Pressures at ``sites`` (by default the left ventricle, the tree's root, ``r_femoral`` where the
        tree has it, the right ventricle) over the last beat; returns the matplotlib Figure. Each line is labelled
        "<site> (<label>)", ``label`` by default the model's short description (``Model.label``), so two
        solutions drawn on one ``ax`` say which line is which model; on a new figure the title names the model."""
        if ax is None:
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(7, 3.6))
            ax.set_title(display.model_title(self.model), fontsize=8)
        else:
            fig = ax.figure
        label = self.model.label if label is None else str(label)
        if sites is None:
            femoral = ("r_femoral",) if "r_femoral" in self.layout.vessel_node else ()
            sites = ("left_ventricle", self.model.root_vessel, *femoral, "right_ventricle")
        for site in sites:
            ax.plot(self.time_s, self.pressure_mmhg(site), label=f"{site} ({label})" if label else site, lw=1.4)
        ax.set_xlabel("time in the beat (s)")
        ax.set_ylabel("pressure (mmHg)")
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
    return solution_of(ss, model, backend, steps, start, tolerance, max_runs)


def solution_of(ss: steady.SteadyState, model: Model, backend: str, steps: int, start: dict[str, float] | None,
                tolerance: float = 1.0, max_runs: int = steady.MAX_RUNS) -> Solution:
    """The ``Solution`` of a steady solve of ``model``: its summary, kept beats and how it ran (the
    fingerprint's ``run``); ``simulate`` and the interactive page's runner make theirs here."""
    summary, keep = summarise(ss, model, backend, steps)
    run = (("backend", backend), ("steps_per_beat", steps), ("start", provenance.start_kind(start)),
           ("tolerance", tolerance), ("max_runs", max_runs))
    return Solution(model, summary, keep, ss, run)
