"""Tampered results folders (issue 21, items 10 and 11): every file summarise and plot read is verified
against MANIFEST.txt, read only if it is a regular file within its cap, and parsed with bounded nesting and
finite numbers; plot never makes the manifest vouch for a file it did not write. Hand-made sets here (no
simulator); a real one in test_fuzz_results.py."""

import hashlib
import json
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from generator import cli

SUMMARY = {"aorta_systolic_mmhg": 120.1, "aorta_diastolic_mmhg": 62.8, "lv_max_mmhg": 120.3, "lv_min_mmhg": 11.0,
           "rv_max_mmhg": 29.0, "rv_min_mmhg": 7.0, "cardiac_output_ml_s": 99.1, "stroke_volume_ml": 81.3,
           "aorta_two_peaks": False, "steady_state": True, "beats_simulated": 6, "simulator_runs": 2,
           "max_beat_change_mmhg": 0.004, "convention": "paper",
           "valves": {v: {"regurgitant_fraction": 0.001} for v in ("aortic", "mitral", "tricuspid", "pulmonary")}}


def forge_manifest(folder):
    """What an adversary does after an edit: MANIFEST.txt rewritten to match the regular files as they are."""
    names = sorted(p.name for p in folder.iterdir()
                   if p.is_file() and not p.is_symlink() and p.name not in ("MANIFEST.txt", ".lock"))
    lines = [f"{hashlib.sha256((folder / n).read_bytes()).hexdigest()}  {n}" for n in names]
    (folder / "MANIFEST.txt").write_text("hemospice 0.2.0 results set\nfiles (SHA-256):\n" + "\n".join(lines) + "\n")


def hand_made(folder, summary_text=None):
    folder.mkdir(exist_ok=True)
    (folder / "summary.json").write_text(summary_text if summary_text is not None else json.dumps(SUMMARY, indent=2))
    (folder / "waveforms.csv").write_text("time_s,pressure:x\n0,1\n0.5,2\n1,1\n")
    (folder / "deck.cir").write_text("* hand-made\n.end\n")
    forge_manifest(folder)
    return folder


def run(argv, timeout=60):
    """The command in a process of its own: a hang is a failed test (TimeoutExpired), not a stuck suite."""
    p = subprocess.run([sys.executable, "-m", "generator", *argv], cwd=ROOT, capture_output=True, text=True,
                       timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def test_a_hand_made_set_with_a_valid_manifest_is_summarised(tmp_path, capsys):
    folder = hand_made(tmp_path / "r")
    assert cli.main(["summarise", "--results", str(folder)]) == 0
    assert "120.1 / 62.8" in capsys.readouterr().out


@pytest.mark.parametrize("command", ["summarise", "plot"])
@pytest.mark.parametrize("name", ["summary.json", "waveforms.csv", "deck.cir"])
def test_a_fifo_in_place_of_a_results_file_is_refused_not_waited_on(tmp_path, command, name):
    folder = hand_made(tmp_path / "r")
    (folder / name).unlink()
    os.mkfifo(folder / name)  # summarise and plot waited for a writer for ever
    code, _, err = run([command, "--results", str(folder)])
    assert code == 2, err
    assert f"hemospice: error: cannot read {folder / name}: not a regular file (a FIFO, a named pipe); " \
           "run 'hemospice simulate' again" in err


@pytest.mark.parametrize("target,reason", [("/dev/zero", "not a regular file (a device)"),
                                           ("nothing", "a symbolic link to nothing"), (".", "a folder")])
def test_a_link_in_place_of_a_results_file_is_refused(tmp_path, capsys, target, reason):
    folder = hand_made(tmp_path / "r")
    (folder / "waveforms.csv").unlink()
    (folder / "waveforms.csv").symlink_to(target if target.startswith("/") else folder / target)
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"cannot read {folder / 'waveforms.csv'}: {reason}" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["waveforms.csv", "deck.cir", "summary.json"])
def test_a_results_set_missing_a_file_is_refused_by_name(tmp_path, capsys, name):
    folder = hand_made(tmp_path / "r")
    (folder / name).unlink()  # summarise exited 0 with waveforms.csv deleted
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"hemospice: error: {folder / name} is missing: the results set lacks a file its MANIFEST.txt lists; " \
           "run 'hemospice simulate' again" in capsys.readouterr().err


def test_a_manifest_that_omits_the_deck_is_no_complete_set(tmp_path, capsys):
    folder = hand_made(tmp_path / "r")
    (folder / "deck.cir").unlink()
    forge_manifest(folder)
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"{folder / 'MANIFEST.txt'} does not list deck.cir: not a complete results set" in capsys.readouterr().err


@pytest.mark.parametrize("line", ["0123  summary.json", f"{'a' * 64}  ../../etc/passwd", f"{'a' * 64}  notes.txt"])
def test_a_manifest_line_that_names_no_file_of_a_set_is_refused(tmp_path, capsys, line):
    folder = hand_made(tmp_path / "r")
    with open(folder / "MANIFEST.txt", "a") as fh:
        fh.write(line + "\n")
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"MANIFEST.txt, line 6: not a file of a hemospice results set with its SHA-256 (value '{line}')" \
        in capsys.readouterr().err


@pytest.mark.parametrize("literal", ["NaN", "Infinity", "-Infinity", "1e999"])
def test_a_non_finite_number_in_summary_json_is_refused_by_its_key(tmp_path, capsys, literal):
    text = json.dumps(SUMMARY, indent=2).replace('"aorta_systolic_mmhg": 120.1', f'"aorta_systolic_mmhg": {literal}')
    folder = hand_made(tmp_path / "r", text)  # its hash fixed: the manifest matches
    assert cli.main(["summarise", "--results", str(folder)]) == 2  # printed "nan / 62.8", exit 0
    captured = capsys.readouterr()
    assert "nan" not in captured.out and "inf" not in captured.out
    assert f"hemospice: error: {folder / 'summary.json'}: 'aorta_systolic_mmhg' is not a finite number (value " \
           in captured.err


def test_a_deeply_nested_summary_with_its_hash_fixed_is_our_error(tmp_path, capsys):
    text = json.dumps(SUMMARY)[:-1] + ', "deep": ' + "[" * 5000 + "]" * 5000 + "}"
    folder = hand_made(tmp_path / "r", text)
    for command in ("summarise", "plot"):  # exit 3, RecursionError in json
        assert cli.main([command, "--results", str(folder)]) == 2
        assert f"hemospice: error: {folder / 'summary.json'} is nested deeper than 32 levels (MAX_JSON_DEPTH in " \
               "generator/io/reading.py)" in capsys.readouterr().err


def test_a_summary_larger_than_its_cap_is_not_read(tmp_path, capsys):
    text = json.dumps({**SUMMARY, "padding": "x" * 5_000_001})
    folder = hand_made(tmp_path / "r", text)
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"cannot read {folder / 'summary.json'}: file larger than 5000000 bytes" in capsys.readouterr().err


@pytest.mark.parametrize("key,value", [("compartments_for", "x"), ("compartments_for", {"asc_aorta": "2"}),
                                       ("compartments", True), ("compartments", "3"), ("convention", 5),
                                       ("valve_set", None), ("model", ["paper"])])
def test_plot_refuses_a_model_option_of_the_wrong_type_by_its_key(tmp_path, capsys, key, value):
    options = {"compartments": 1, "compartments_for": {}, "valve_set": "default", "model": "paper", key: value}
    folder = hand_made(tmp_path / "r", json.dumps({**SUMMARY, **options}))
    assert cli.main(["plot", "--results", str(folder)]) == 2  # compartments_for "x": exit 3, a ValueError in Options
    assert f"hemospice: error: {folder / 'summary.json'}: '{key}' is not the model's {key} (value " \
        in capsys.readouterr().err


def test_plot_names_a_model_option_the_summary_lacks(tmp_path, capsys):
    folder = hand_made(tmp_path / "r")
    assert cli.main(["plot", "--results", str(folder)]) == 2
    assert f"{folder / 'summary.json'} lacks 'valve_set', of the model it was made with" in capsys.readouterr().err


def test_the_waveforms_are_read_only_within_their_cap(tmp_path, capsys, monkeypatch):
    from generator.simulation import results_set, set_format

    # one constant for the reader and the writer (Solution.save refuses a larger file before writing it)
    assert results_set.MAX_BYTES is set_format.MAX_READ_BYTES
    assert results_set.MAX_BYTES == {"summary.json": 5_000_000, "waveforms.csv": 200_000_000,
                                     "provenance.json": 5_000_000}
    monkeypatch.setitem(results_set.MAX_BYTES, "waveforms.csv", 20)  # the hand-made file has 35 bytes
    folder = hand_made(tmp_path / "r")
    assert cli.main(["plot", "--results", str(folder)]) == 2
    assert f"cannot read {folder / 'waveforms.csv'}: file larger than 20 bytes" in capsys.readouterr().err
