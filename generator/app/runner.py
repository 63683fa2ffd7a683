"""The interactive page's simulations, off the page's thread (no Panel here).

``Runner.submit(model, start)`` starts a job on its own threads and returns its number; a new job
sets the previous one's ``cancel`` event, which stops its ngspice within ``engines.CANCEL_POLL_S``
(``steady.solve(cancel=)``), so a stale run never delays a new one. A job streams what it has, as
``Update``s given to ``publish`` (called on the job's threads: the page queues them for its own):

1. ``transient``: one beat from ``start`` (the state shown before the change) at ``PREVIEW_STEPS``
   steps a beat, before the steady solve starts (``preview="first"``, the default: measured on the
   loaded 2-core machine, 0.55-0.87 s to this beat against 1.3-2.1 s on a thread beside the steady
   solve, ``preview=True``, whose steady state came no sooner); the change's first beat;
2. ``run``: the last beat of each run of the steady solve as it ends (``steady.solve(on_run=)``);
3. ``steady``: the periodic steady state, a ``Solution`` as ``simulate`` makes it (its downloads);
4. ``error``: the message of a ``HemospiceError`` (never a traceback; another exception says it
   is a bug in one line).

Nothing is written but each job's private work folder (removed when it ends); a results set is
written only when the page asks (``results_zip``).
"""

from __future__ import annotations

import io
import threading
import time
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from generator.errors import HemospiceError
from generator.io.scratch import private_folder
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.circuit import check
from generator.netlist.text import write
from generator.results import waveforms as results
from generator.run import engines
from generator.simulation import publish, steady
from generator.simulation.solution import Solution, solution_of

BACKEND = "ngspice"  # the command-line engine: a cancelled run is killed halfway (PySpice's cannot be)
PREVIEW_STEPS = 200  # steps of the first beat: 0.1 s of ngspice for the physiological model (1000 a beat: 0.3 s)
STAGES = ("transient", "run", "steady", "error")
DRAW_STEPS = 400  # a run's last beat as drawn: on this many steps


@dataclass(frozen=True)
class Beat:
    """One beat to draw, time from 0 s: every pressure (by node), flow (by element) and volume."""

    waveforms: results.Waveforms
    layout: object  # generator.netlist.layout.Layout

    def pressure_mmhg(self, site: str) -> np.ndarray:
        node = self.layout.vessel_node.get(site, site)
        return self.waveforms.pressure(node)

    def sites(self) -> list[str]:
        """The sites a pressure may be drawn at: the heart's chambers and roots, every vessel."""
        return [c for c in CHAMBERS if f"pressure:{c}" in self.waveforms.series] + list(self.layout.vessel_node)

    @property
    def time_s(self) -> np.ndarray:
        return self.waveforms.time_s

    def aortic_flow_ml_s(self) -> np.ndarray:
        return self.waveforms.flow(self.layout.valve_meter["aortic"])

    def lv_volume_ml(self) -> np.ndarray:
        return self.waveforms["volume:left_ventricle"]


CHAMBERS = ("left_ventricle", "right_ventricle", "left_atrium", "right_atrium", "aortic_root", "pulm_root")


def last_beat(raw, circuit, layout, beats: int, step_s: float | None = None) -> Beat:
    """Beat ``beats`` of a run, time from 0 s (on the simulator's own points, or a grid of ``step_s``)."""
    T = layout.period_s
    w = results.waveforms(raw, circuit, layout, (beats - 1) * T, beats * T, step_s)
    return Beat(results.Waveforms(w.time_s - w.time_s[0], w.series), layout)


def solution_beat(sol: Solution) -> Beat:
    return Beat(sol.beat, sol.layout)


@dataclass(frozen=True)
class Update:
    generation: int
    stage: str  # one of STAGES
    elapsed_s: float  # since the job was submitted
    beat: Beat | None = None
    solution: Solution | None = None
    message: str = ""
    run: int = 0  # the steady solve's run (stage "run")


def transient_beat(model: Model, start: dict[str, float] | None, workdir: Path, cancel: threading.Event,
                   steps: int = PREVIEW_STEPS) -> Beat:
    """One beat of ``model`` from ``start`` (matched by element name), ``steps`` steps a beat."""
    circuit, layout = assemble.build(model, Experiment(1, steps), start=start,
                                     diode_library=assemble.include_path(workdir))
    check(circuit)
    deck = workdir / "transient.cir"
    deck.write_text(write(circuit), encoding="utf-8")
    raw = engines.engine(BACKEND).run(deck, workdir, name="transient", progress=False, cancel=cancel)
    return last_beat(raw, circuit, layout, 1)


def solve(model: Model, start: dict[str, float] | None, workdir: Path, cancel: threading.Event | None = None,
          on_run: Callable[[steady.Run], None] | None = None) -> Solution:
    """The periodic steady state of ``model`` as ``simulate(model, start=start)`` gives it, with the
    steady solve's runs given to ``on_run`` and stopped by ``cancel``."""
    steps = model.default_steps_per_beat
    ss = steady.solve(model, workdir, steps, BACKEND, progress=False, start=start, on_run=on_run, cancel=cancel)
    return solution_of(ss, model, BACKEND, steps, start)


@dataclass
class _Job:
    generation: int
    submitted: float
    cancel: threading.Event = field(default_factory=threading.Event)
    ran: bool = False  # a run of the steady solve has ended (a transient beat after it is not shown)


class Runner:
    """One page's simulations: one job at a time, the newest; ``publish(update)`` is called from
    the job's threads. ``preview``: "first" (the transient beat, then the steady solve), True (the
    two side by side), False (no transient beat)."""

    def __init__(self, publish: Callable[[Update], None], preview: bool | str = "first"):
        self._publish = publish
        self._preview = preview
        self._lock = threading.Lock()
        self._job: _Job | None = None
        self._generation = 0

    def submit(self, model: Model, start: dict[str, float] | None = None) -> int:
        """Cancel the running job, start one for ``model``; returns its generation."""
        with self._lock:
            if self._job is not None:
                self._job.cancel.set()
            self._generation += 1
            job = self._job = _Job(self._generation, time.monotonic())
        threading.Thread(target=self._work, args=(job, model, start), daemon=True,
                         name=f"hemospice-page-{job.generation}").start()
        return job.generation

    def cancel(self) -> None:
        with self._lock:
            if self._job is not None:
                self._job.cancel.set()

    def current(self, generation: int) -> bool:
        with self._lock:
            return self._job is not None and self._job.generation == generation and not self._job.cancel.is_set()

    def _send(self, job: _Job, stage: str, **what) -> None:
        if not job.cancel.is_set():
            self._publish(Update(job.generation, stage, time.monotonic() - job.submitted, **what))

    def _work(self, job: _Job, model: Model, start: dict[str, float] | None) -> None:
        try:
            with private_folder(prefix="hemospice-page-", what="temporary directory") as tmp:
                preview = None
                if self._preview == "first":
                    self._transient(job, model, start, tmp / "transient")
                elif self._preview:
                    preview = threading.Thread(target=self._transient, args=(job, model, start, tmp / "transient"),
                                               daemon=True)
                    preview.start()
                sol = solve(model, start, tmp / "steady", job.cancel, on_run=lambda r: self._on_run(job, r))
                if preview is not None:
                    preview.join()
                self._send(job, "steady", beat=solution_beat(sol), solution=sol)
        except engines.Cancelled:
            pass
        except HemospiceError as exc:
            self._send(job, "error", message=str(exc))
        except Exception as exc:  # a bug: one line on the page, never a traceback
            self._send(job, "error", message=f"internal error ({type(exc).__name__}: {exc}); please report it")

    def _transient(self, job: _Job, model: Model, start: dict[str, float] | None, workdir: Path) -> None:
        try:
            workdir.mkdir(parents=True, exist_ok=True)
            beat = transient_beat(model, start, workdir, job.cancel)
        except HemospiceError:  # the steady solve meets the same problem and says it
            return
        with self._lock:  # only before the steady solve's first run: later beats are better ones
            late = self._job is not job or job.ran
        if not late:
            self._send(job, "transient", beat=beat)

    def _on_run(self, job: _Job, run: steady.Run) -> None:
        with self._lock:
            job.ran = True
        if not run.final:  # the final run's beat comes with the steady state
            step = run.layout.period_s / DRAW_STEPS  # a grid: every vector on the simulator's points took longer
            self._send(job, "run", beat=last_beat(run.raw, run.circuit, run.layout, run.beats, step), run=run.number)


def results_zip(sol: Solution, figures: bool = True) -> bytes:
    """The results set of ``sol`` (``Solution.save``) as a zip, written in a private folder."""
    with private_folder(prefix="hemospice-page-", what="temporary directory") as tmp:
        folder = sol.save(tmp / "results", figures=figures)
        return _zip({f.name: f.read_bytes() for f in sorted(folder.iterdir()) if f.is_file()})


def deck_zip(sol: Solution) -> bytes:
    """The SPICE deck of ``sol`` (its model from its periodic state) and the diode library it
    includes, side by side: ``ngspice -b deck.cir`` runs where the two are unpacked."""
    return _zip({"deck.cir": sol.deck().encode("utf-8"), publish.DIODE_LIBRARY: publish.library_text().encode("utf-8")})


def _zip(files: dict[str, bytes]) -> bytes:
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            info = zipfile.ZipInfo(f"hemospice/{name}", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, data)
    return out.getvalue()
