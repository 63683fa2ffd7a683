"""The page's simulations off its thread (generator.app.runner): streamed, cancelled when stale; the
steady solve's per-run hook and the ngspice run's cancellation they stand on."""

from __future__ import annotations

import io
import threading
import time
import zipfile

import pytest

import generator as hs
from generator import resources
from generator.app import runner
from generator.errors import HemospiceError
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.results import waveforms as results
from generator.run import engines
from generator.simulation import steady
from simulators import require_ngspice

pytestmark = pytest.mark.simulator


@pytest.fixture(scope="module")
def physio() -> Model:
    return Model.physiological()


@pytest.fixture(scope="module")
def base(physio, tmp_path_factory) -> hs.Solution:
    require_ngspice()
    return runner.solve(physio, None, tmp_path_factory.mktemp("base"))


def test_a_set_cancel_event_kills_ngspice_midway(physio, tmp_path):
    require_ngspice()
    deck = tmp_path / "long.cir"
    deck.write_text(assemble.deck(physio, Experiment(40), tmp_path), encoding="utf-8")  # 40 beats: ~10 s of ngspice
    cancel = threading.Event()
    threading.Timer(0.5, cancel.set).start()
    with pytest.raises(engines.Cancelled):
        engines.engine("ngspice").run(deck, tmp_path, name="long", progress=False, cancel=cancel)
    with pytest.raises(engines.Cancelled):  # set before: not started at all
        engines.engine("ngspice").run(deck, tmp_path, name="long2", progress=False, cancel=cancel)
    assert not (tmp_path / "long2.log").exists()


def test_the_steady_solve_gives_each_run_as_it_ends(physio, tmp_path):
    require_ngspice()
    runs = []
    ss = steady.solve(physio.with_stenosis("r_int_carotid", 70), tmp_path, progress=False, on_run=runs.append)
    assert [r.number for r in runs] == list(range(1, ss.runs + 1)) and ss.runs > 1
    assert [r.final for r in runs] == [False] * (ss.runs - 1) + [True]
    assert [r.beats for r in runs] == [h["beats"] for h in ss.history]
    assert runs[-1].periodicity == ss.periodicity and runs[-1].raw is ss.raw
    first, T = runs[0], runs[0].layout.period_s  # the beat-end states, read in one pass: the same numbers
    assert results.states_at(first.raw, first.circuit, [T, 2 * T]) == [
        results.state_at(first.raw, first.circuit, t) for t in (T, 2 * T)]


def test_the_runner_streams_a_transient_beat_then_the_steady_state_of_simulate(physio, base):
    got, done = [], threading.Event()

    def publish(u):
        got.append(u)
        if u.stage in ("steady", "error"):
            done.set()

    r = runner.Runner(publish)
    model = physio.with_peripheral_resistance(1.4)
    generation = r.submit(model, base.final_state)
    assert done.wait(300), got
    stages = [u.stage for u in got]
    assert stages[0] == "transient" and stages[-1] == "steady" and set(stages) <= {"transient", "run", "steady"}, stages
    assert all(u.generation == generation for u in got)
    sol = got[-1].solution
    direct = hs.simulate(model, start=base.final_state)  # the same solve as simulate's
    assert sol.summary["aorta_systolic_mmhg"] == pytest.approx(direct.summary["aorta_systolic_mmhg"], abs=1e-6)
    assert got[0].beat.pressure_mmhg("asc_aorta").max() > base.summary["aorta_systolic_mmhg"]  # already higher


def test_a_new_change_cancels_the_stale_run(physio, base):
    got, done = [], threading.Event()

    def publish(u):
        got.append(u)
        if u.generation == 2 and u.stage in ("steady", "error"):
            done.set()

    r = runner.Runner(publish, preview=False)
    first = r.submit(physio.with_heart_rate(1.6), base.final_state)  # 10 beats from a partial state: seconds
    time.sleep(0.3)
    second = r.submit(physio.with_contractility(1.2), base.final_state)
    assert (first, second) == (1, 2)
    assert done.wait(300), got
    assert [u.stage for u in got if u.generation == 1] == []  # the stale job published nothing
    assert got[-1].stage == "steady" and got[-1].solution.model.changes == ("left ventricular contractility (Ees) x 1.2",)


@pytest.mark.parametrize("error, message", [
    (HemospiceError("ngspice failed (exit 1) on steady_1.cir"), "ngspice failed (exit 1) on steady_1.cir"),
    (ValueError("bad"), "internal error (ValueError: bad); please report it")])
def test_an_error_is_a_message_not_a_traceback(physio, monkeypatch, error, message):
    def fails(*args, **kwargs):
        raise error

    monkeypatch.setattr(runner, "solve", fails)
    got, done = [], threading.Event()
    r = runner.Runner(lambda u: (got.append(u), done.set()), preview=False)
    r.submit(physio)
    assert done.wait(60)
    assert [(u.stage, u.message) for u in got] == [("error", message)]


def test_the_downloads_are_the_results_set_and_a_deck_that_runs_beside_its_library(base, tmp_path):
    names = zipfile.ZipFile(io.BytesIO(runner.results_zip(base, figures=False))).namelist()
    assert {"hemospice/summary.json", "hemospice/deck.cir", "hemospice/diodes.lib", "hemospice/MANIFEST.txt"} <= set(names)
    shipped = sorted(p.name for p in resources.DIODE_LIBRARY.parent.iterdir())
    z = zipfile.ZipFile(io.BytesIO(runner.deck_zip(base)))
    assert sorted(p.name for p in resources.DIODE_LIBRARY.parent.iterdir()) == shipped  # nothing written there
    assert sorted(z.namelist()) == ["hemospice/deck.cir", "hemospice/diodes.lib"]
    z.extractall(tmp_path)
    assert ".include diodes.lib" in (tmp_path / "hemospice" / "deck.cir").read_text()
    raw = engines.engine("ngspice").run(tmp_path / "hemospice" / "deck.cir", tmp_path / "hemospice", name="d",
                                        progress=False)
    assert len(raw["time"]) > 100
