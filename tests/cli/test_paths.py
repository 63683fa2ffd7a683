"""Paths as people have them: the package, the working folder, the results folder, the output
netlist and the temporary folder in folders with spaces and non-ASCII letters (issue 21).

Before the fix every simulation of a package under such a folder failed: the deck's unquoted
``.include`` was cut at the space ("Could not find include file", exit 2)."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import ROOT
from simulators import gnucap_or_skip, require_ngspice

SHIPPED = ("generator", "data", "models", "scenarios", "pyproject.toml")


@pytest.fixture(scope="module")
def spaced(tmp_path_factory):
    """A copy of the package in ``my models ü/hemospice ü/`` and the environment that runs it from
    ``work ü/`` with TMPDIR in ``tmp dir ü/`` (each folder with a space and a non-ASCII letter)."""
    base = tmp_path_factory.mktemp("paths") / "my models ü"
    package = base / "hemospice ü"
    package.mkdir(parents=True)
    for name in SHIPPED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, package / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copyfile(src, package / name)
    work, tmp = base / "work ü", base / "tmp dir ü"
    work.mkdir()
    tmp.mkdir()
    env = {**os.environ, "PYTHONPATH": str(package), "TMPDIR": str(tmp)}
    return package, work, tmp, env


def _hemospice(args, spaced):
    package, work, _, env = spaced
    return subprocess.run([sys.executable, "-m", "generator", *args], cwd=work, env=env, capture_output=True,
                          text=True, timeout=300)


@pytest.mark.simulator
@pytest.mark.parametrize("backend", ["ngspice", "pyspice"])
def test_simulate_from_a_package_in_a_folder_with_spaces_and_non_ascii(backend, spaced):
    require_ngspice()
    package, work, tmp, _ = spaced
    proc = _hemospice(["simulate", "--backend", backend, "--results", f"results {backend} ü", "--no-figures"], spaced)
    assert proc.returncode == 0, proc.stderr
    results = work / f"results {backend} ü"
    summary = json.loads((results / "summary.json").read_text(encoding="utf-8"))
    assert summary["steady_state"] is True
    # the package copy ran (not the checkout); the set holds its library beside the deck, included by its own name
    deck = (results / "deck.cir").read_text(encoding="utf-8")
    assert ".include diodes.lib\n" in deck
    assert (results / "diodes.lib").read_bytes() == (package / "models" / "diodes.lib").read_bytes()
    assert not list(tmp.iterdir())  # the work folders under TMPDIR removed


@pytest.mark.simulator
def test_generate_into_a_folder_with_spaces_and_read_it_in_ngspice_and_gnucap(spaced):
    ngspice = require_ngspice()
    package, work, _, env = spaced
    proc = _hemospice(["generate", "-o", "decks ü/the deck ü.cir"], spaced)
    assert proc.returncode == 0, proc.stderr
    deck = work / "decks ü" / "the deck ü.cir"
    assert ".include diodes.lib\n" in deck.read_text(encoding="utf-8")  # self-contained: the library beside it
    assert (deck.parent / "diodes.lib").read_bytes() == (package / "models" / "diodes.lib").read_bytes()
    run = subprocess.run([ngspice, "-b", "-r", "out.raw", str(deck)], cwd=work, capture_output=True, text=True,
                         timeout=120, env=env)
    assert run.returncode == 0 and "could not find" not in (run.stdout + run.stderr).lower(), run.stdout + run.stderr
    gnucap = gnucap_or_skip()
    # gnucap reads the .include against its working folder, and cuts its -b argument at a space:
    # run it from the deck's folder, the deck's name quoted (README, "Open the model in your SPICE tool")
    run = subprocess.run([gnucap, "-b", f'"{deck.name}"'], cwd=deck.parent, capture_output=True, text=True,
                         timeout=300)
    output = run.stdout + run.stderr
    assert "No such file" not in output and "SD41: bad parameter IKF ignored" in output, output[-2000:]
