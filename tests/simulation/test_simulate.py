"""The harness end to end: steady state, summary, backends, and every fault."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT
from generator import cli
from generator.model.model import Model
from generator.model.options import Experiment
from generator.run import engines as run
from generator.simulation import solution as simulate
from generator.simulation import steady
from generator.errors import SimulationError
from simulators import require_ngspice

pytestmark = pytest.mark.simulator

REQUIRED_KEYS = ("heart_rate_hz", "beats_simulated", "steady_state", "max_beat_change_mmhg",
                 "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg", "lv_max_mmhg",
                 "lv_min_mmhg", "rv_max_mmhg", "rv_min_mmhg", "cardiac_output_ml_s", "stroke_volume_ml")


@pytest.fixture(scope="module")
def default_run(tmp_path_factory):
    require_ngspice()
    out = tmp_path_factory.mktemp("results")
    assert cli.main(["simulate", "--results", str(out)]) == 0
    return out


def test_default_run_reaches_steady_state(default_run):
    s = json.loads((default_run / "summary.json").read_text())
    for key in REQUIRED_KEYS:
        assert key in s, key
    for valve in ("aortic", "mitral", "tricuspid", "pulmonary"):
        assert 0 <= s["valves"][valve]["regurgitant_fraction"] < 1
    assert s["steady_state"] is True
    assert s["max_beat_change_mmhg"] <= steady.PRESSURE_TOL_MMHG
    assert s["max_stroke_volume_change"] <= steady.STROKE_TOL
    assert s["beats_simulated"] == sum(h["beats"] for h in s["steady_state_history"])
    # the beat read off the waveform (aortic valve openings), not the input echoed back:
    # one period of 1 / 1.219 Hz within one output step (period / 500)
    period = 1 / 1.219
    assert abs(s["measured_period_s"] - period) <= period / 500
    # mass balance of the steady beat: net flow through all four valves is the same
    nets = [s["valves"][v]["net_volume_ml"] for v in ("aortic", "mitral", "tricuspid", "pulmonary")]
    assert max(nets) - min(nets) <= 0.005 * max(nets)
    for name in ("waveforms.csv", "deck.cir", "ngspice.log", "right_ventricle.png", "left_ventricle.png",
                 "ascending_aorta.png", "pressure_path.png", "terminal_flows.png"):
        assert (default_run / name).stat().st_size > 0, name
    assert not [p for p in default_run.iterdir() if p.name.startswith(".run-")]


def test_waveforms_csv_has_physiological_names(default_run):
    header = (default_run / "waveforms.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time (s)"
    assert "asc_aorta outlet pressure (mmHg)" in header and "aortic valve flow (ml/s)" in header
    assert "r_femoral inlet flow (ml/s)" in header and "left_ventricle volume (ml)" in header


def test_deck_in_results_reproduces_the_steady_beat(default_run, tmp_path):
    """The published deck starts from the accepted state: its first beat is already periodic."""
    raw = run.run_cli(default_run / "deck.cir", tmp_path, "again", progress=False)
    t, p = raw["time"], raw["v(asc_aorta_out)"]
    s = json.loads((default_run / "summary.json").read_text())
    T = s["period_s"]
    first = (t > 0) & (t <= T)
    assert p[first].max() == pytest.approx(s["aorta_systolic_mmhg"], abs=0.1)
    assert p[first].min() == pytest.approx(s["aorta_diastolic_mmhg"], abs=0.1)


def test_summarise_and_plot_commands(default_run, capsys):
    assert cli.main(["summarise", "--results", str(default_run)]) == 0
    assert "cardiac output (ml/s)" in capsys.readouterr().out
    (default_run / "left_ventricle.png").unlink()
    assert cli.main(["plot", "--results", str(default_run)]) == 0
    assert (default_run / "left_ventricle.png").exists()


def test_backends_agree(tmp_path):
    require_ngspice()
    deck = ROOT / "netlists" / "hemospice_paper.cir"
    a = run.run_cli(deck, tmp_path, "cli", progress=False)
    b = run.run_pyspice(deck)
    assert len(a["time"]) == len(b["time"])
    for name in ("time", "v(asc_aorta_out)", "v(left_ventricle)", "v(right_atrium)", "i(v_flow_aortic)",
                 "i(l_r_femoral_1)"):
        x, y = a[name], b[name]
        scale = np.max(np.abs(x))
        assert np.max(np.abs(x - y)) <= 1e-6 * scale, name


def test_ngspice_missing_says_how_to_install(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(SimulationError, match=r"ngspice is not installed.*apt-get install ngspice"):
        run.ngspice_path()


def test_ngspice_error_shows_log_lines(tmp_path):
    require_ngspice()
    deck = tmp_path / "bad.cir"
    deck.write_text("* bad\nV1 a 0 DC 1\nR1 a 0 1k\nD1 a 0 NOSUCHMODEL\n.tran 1m 10m\n.end\n")
    with pytest.raises(SimulationError) as info:
        run.run_cli(deck, tmp_path, "bad", progress=False)
    msg = str(info.value)
    assert "ngspice failed" in msg and "nosuchmodel" in msg.lower()
    # the message points to a kept copy of the deck and the log, which outlives the run's folder
    kept = Path(msg.split("kept in ", 1)[1].split(":", 1)[0])
    assert (kept / "bad.log").is_file() and (kept / "bad.cir").is_file()
    shutil.rmtree(kept)


def test_timeout_and_progress(tmp_path, capsys):
    require_ngspice()
    deck = tmp_path / "long.cir"
    deck.write_text("* long\nV1 a 0 SIN(0 1 1k)\nR1 a b 1k\nC1 b 0 1u\n.tran 1n 10 0 1n\n.end\n")
    with pytest.raises(SimulationError, match=r"did not finish within 3.5 s"):
        run.run_cli(deck, tmp_path, "long", timeout_s=3.5, progress=True)
    # progress is shown once a run takes longer than PROGRESS_AFTER_S (2 s)
    assert "ngspice running ... 3 s" in capsys.readouterr().err


@pytest.mark.simulator
@pytest.mark.parametrize("name", ["paper", "consistent", "physiological"])
def test_committed_netlist_starts_at_its_periodic_steady_state(name, tmp_path):
    """The committed netlist itself, run in ngspice as a user would: its first beat meets the
    harness's steady criterion against its second (issue 14), so every beat shown is the steady beat."""
    from generator.io import rawfile
    from generator.netlist import assemble
    from generator.reports import committed

    ngspice = require_ngspice()
    deck = ROOT / "netlists" / f"hemospice_{name}.cir"
    subprocess.run([ngspice, "-b", "-r", str(tmp_path / "out.raw"), str(deck)], cwd=tmp_path,
                   capture_output=True, timeout=300, check=True)
    model = committed.named_model(name)
    circuit, layout = assemble.build(model)
    per = steady.periodicity(rawfile.read(tmp_path / "out.raw"), circuit, layout, 2,
                             layout.period_s / Experiment().steps(model.default_steps_per_beat))
    assert per.steady, per
    assert per.max_beat_change_mmhg < 0.1 and layout.start == "known"


def test_a_scenario_starts_from_its_base(dataset):
    """A changed model with the base's element names starts from the base's periodic state
    (matched to its own stressed volume); other compartment counts take the mean flow for the vessels."""
    from generator.netlist import assemble

    base = Model(dataset)
    stiff = base.with_stiffening(2.0)
    _, layout = assemble.build(stiff)
    assert layout.start == "known"
    _, layout = assemble.build(base.with_options(compartments=2))
    assert layout.start == "partial"  # the blocks and the heart keep their names; vessels from the mean flow
    c, _ = assemble.build(stiff)
    stored = dataset.periodic_states["paper"]
    # one offset on every capacitor: the stiffer arteries hold less at the same pressure
    offsets = {round(e.ic - stored[e.name], 6) for e in c.elements() if e.kind == "C"}
    assert len(offsets) == 1 and offsets.pop() > 0


def test_unwritable_results_folder(dataset, capsys):
    # /proc refuses new folders even to root (CI runs as root, so chmod would not do)
    out = Path("/proc/self/hemospice-results")
    assert cli.main(["simulate", "--results", str(out), "--no-figures"]) == 2
    assert "cannot write to the results folder /proc/self/hemospice-results" in capsys.readouterr().err


def test_results_folder_that_is_a_file(tmp_path, dataset, capsys):
    out = tmp_path / "file"
    out.write_text("x")
    assert cli.main(["simulate", "--results", str(out), "--no-figures"]) == 2
    assert "cannot write to the results folder" in capsys.readouterr().err


def test_failed_run_keeps_previous_results(default_run, tmp_path, dataset, monkeypatch):
    out = tmp_path / "res"
    shutil.copytree(default_run, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}

    def fail(*a, **k):
        raise SimulationError("ngspice did not finish within 0.1 s")

    monkeypatch.setattr(run, "run_cli", fail)
    assert cli.main(["simulate", "--results", str(out)]) == 2
    after = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    assert after == before
    assert not [p for p in out.iterdir() if p.name.startswith(".run-")]


def test_interrupted_run_keeps_previous_results(default_run, tmp_path, dataset, monkeypatch):
    out = tmp_path / "res"
    shutil.copytree(default_run, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(run, "run_cli", interrupt)
    assert cli.main(["simulate", "--results", str(out)]) == 130
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not [p for p in out.iterdir() if p.name.startswith(".run-")]


def test_failure_while_saving_keeps_previous_results(default_run, tmp_path, dataset, monkeypatch):
    """The set is published whole: a figure that cannot be drawn leaves the old set as it was."""
    from generator.results import plots

    out = tmp_path / "res"
    shutil.copytree(default_run, out)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    sol = simulate.simulate(Model(dataset).with_heart_rate(1.5))

    def broken(*a, **k):
        raise SimulationError("figure failed")

    monkeypatch.setattr(plots, "write_figures", broken)
    with pytest.raises(SimulationError):
        sol.save(out)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not [p for p in out.iterdir() if p.name.startswith(".run-")]


@pytest.mark.simulator
def test_a_run_that_fails_at_its_first_time_point_is_run_again_without_node_ics(monkeypatch, dataset):
    """Seen once in 640 runs of the physiological model: ngspice stops at the initial time point
    ('trouble with sd41-instance d_aortic') with every node's .ic; the C and L ICs alone hold the
    state, so the run is repeated without the .ic card (and only for that failure)."""
    require_ngspice()
    real = run.NgspiceCLI.run
    decks = []

    def flaky(self, deck, workdir, name="deck", timeout_s=run.DEFAULT_TIMEOUT_S, progress=True):
        text = deck.read_text()
        decks.append(".ic " in text)
        if ".ic " in text:
            raise SimulationError("ngspice failed (exit 1) on x.cir: doAnalyses: TRAN:  Timestep too small; "
                                  "initial timepoint: trouble with sd41-instance d_aortic")
        return real(self, deck, workdir, name, timeout_s, progress)

    monkeypatch.setattr(run.NgspiceCLI, "run", flaky)
    sol = simulate.simulate(Model(dataset))
    assert decks[:2] == [True, False] and sol.summary["steady_state"]
