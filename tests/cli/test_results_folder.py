"""A results folder holds one run, whole: runs into one folder do not interleave, tampered or edited folders
are refused, nothing is half-written."""

import json
import os
import subprocess
import sys

import pytest

import generator as hs
from conftest import ROOT
from generator import cli
from generator.errors import HemospiceError
from generator.model.model import Model
from simulators import require_ngspice


@pytest.mark.simulator
def test_two_runs_into_one_folder_do_not_interleave(tmp_path):
    require_ngspice()
    out = tmp_path / "shared"
    procs = [subprocess.Popen([sys.executable, "-m", "generator", "simulate", "--convention", conv, "--no-figures",
                               "--results", str(out)], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
             for conv in ("paper", "consistent")]
    for p in procs:
        assert p.wait(timeout=300) == 0, p.stderr.read()
    summary = json.loads((out / "summary.json").read_text())
    deck = (out / "deck.cir").read_text()
    header = (out / "waveforms.csv").read_text().splitlines()[0]
    # every published file comes from the same run: the deck's convention is the summary's
    assert f"({summary['convention']} convention)" in deck.splitlines()[0]
    assert len(list(out.glob(".run-*"))) == 0 and header.startswith("time (s),")
    n_points = len((out / "waveforms.csv").read_text().splitlines()) - 1
    steps = Model.default(convention=summary["convention"]).default_steps_per_beat
    assert n_points >= 2 * steps  # the waveforms of that same run (its own time step)


@pytest.mark.simulator
def test_results_set_is_one_run_whole(tmp_path):
    require_ngspice()
    sol = hs.simulate(hs.Model.default())
    out = tmp_path / "r"
    sol.save(out)
    assert (out / "pressure_path.png").exists()
    sol.save(out, figures=False)  # no figures this time: the old ones must go
    assert not list(out.glob("*.png"))
    manifest = (out / "MANIFEST.txt").read_text()
    listed = {line.split()[-1] for line in manifest.split("files (SHA-256):\n", 1)[1].splitlines()}
    assert listed == {"summary.json", "waveforms.csv", "deck.cir", "diodes.lib", "ngspice.log", "provenance.json"}
    # a folder where a file should go: refused before anything moves
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    (out / "pressure_path.png").mkdir()
    with pytest.raises(HemospiceError, match="is not a plain file"):
        sol.save(out)
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert not list(out.glob(".run-*"))


def test_compare_on_a_folder_or_a_device(tmp_path, capsys):
    assert cli.main(["compare", str(tmp_path)]) == 2
    assert "a folder, not a scenario file" in capsys.readouterr().err
    assert cli.main(["compare", "/dev/zero"]) == 2
    assert "not a scenario file" in capsys.readouterr().err


@pytest.mark.parametrize("content", ['[1, 2]', '{"convention": "paper"}', '{"aorta_systolic_mmhg": "x"}'])
def test_summarise_and_plot_on_a_tampered_results_folder(tmp_path, capsys, content):
    (tmp_path / "summary.json").write_text(content)
    (tmp_path / "waveforms.csv").write_text("time_s,pressure:x\n0,1\n1\n")
    assert cli.main(["summarise", "--results", str(tmp_path)]) == 2
    assert cli.main(["plot", "--results", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and "internal error" not in err


def test_output_never_replaces_a_device_or_fifo(tmp_path, capsys):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    assert cli.main(["generate", "-o", str(fifo)]) == 2  # as root, -o /dev/null replaced the device
    assert "it exists and is not a plain file" in capsys.readouterr().err
    import stat

    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.simulator
def test_plot_and_summarise_refuse_an_edited_results_set(tmp_path, capsys):
    require_ngspice()
    out = tmp_path / "r"
    assert cli.main(["simulate", "--results", str(out)]) == 0
    assert cli.main(["plot", "--results", str(out)]) == 0  # redrawn: the manifest is rewritten to match
    assert cli.main(["summarise", "--results", str(out)]) == 0
    text = (out / "waveforms.csv").read_text().splitlines()
    text[5] = ",".join(["nan"] * len(text[5].split(",")))
    (out / "waveforms.csv").write_text("\n".join(text) + "\n")
    capsys.readouterr()
    assert cli.main(["plot", "--results", str(out)]) == 2
    assert cli.main(["summarise", "--results", str(out)]) == 2
    assert capsys.readouterr().err.count("was changed after the run that wrote it") == 2


def test_summarise_refuses_a_hand_made_folder(tmp_path, capsys):
    """A folder with a summary.json but no MANIFEST.txt is no results set: --json printed it."""
    (tmp_path / "summary.json").write_text('{"aorta_systolic_mmhg": 120}')
    assert cli.main(["summarise", "--json", "--results", str(tmp_path)]) == 2
    assert f"{tmp_path} holds no MANIFEST.txt: not a results set written by 'hemospice simulate'" in capsys.readouterr().err
    (tmp_path / "MANIFEST.txt").write_text("files (SHA-256):\n")
    assert cli.main(["summarise", "--json", "--results", str(tmp_path)]) == 2
    assert "does not list summary.json" in capsys.readouterr().err
    assert cli.main(["summarise", "--results", str(tmp_path / "nothing")]) == 2
    assert "summary.json: run 'hemospice simulate' first" in capsys.readouterr().err


@pytest.mark.parametrize("name, kind", [("comparison.csv", "a comparison"), ("sweep.csv", "a sweep"),
                                        ("cohort.parquet", "a cohort")])
def test_summarise_of_a_study_folder_says_what_it_is(tmp_path, capsys, name, kind):
    """summarise results/compare/x said 'run hemospice simulate first', though a comparison was there."""
    (tmp_path / name).write_text("x\n")
    assert cli.main(["summarise", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert f"no {tmp_path / 'summary.json'}: {tmp_path} is {kind} (" in err
    assert "not one run's results (summarise and plot read what 'hemospice simulate' writes)" in err
