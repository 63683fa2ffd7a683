"""Results folders under attack, as the command line is fuzzed (test_fuzz_commands.py): a real results set
(made once a session with few steps a beat, then copied) with one file replaced by a FIFO, a folder, a link
(to /dev/zero, a folder, nothing, a big file), truncated, given a NaN, deep nesting or a value of the wrong
type, its manifest forged to match or not; then summarise and plot. Each ends within its time with exit 0
(a folder still valid) or 2 and our message: never a hang, a traceback or exit 3, never a manifest that
vouches for a file the command did not write."""

import hashlib
import io
import json
import os
import re
import shutil
import signal
import sys
from contextlib import contextmanager

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzing import FUZZ_EXAMPLES
from generator import cli
from simulators import require_ngspice
from test_tampered_results import forge_manifest

SECONDS = 60  # a command that takes longer on a folder of this size hangs


@pytest.fixture(scope="session")
def results_set(tmp_path_factory):
    """One real results set, with figures, at 50 steps a beat (about 4 s); tests copy it."""
    require_ngspice()
    folder = tmp_path_factory.mktemp("real") / "r"
    code, err = run(["simulate", "--steps-per-beat", "50", "--results", str(folder)])
    assert code in (0, 4), err  # 4: this coarse run may miss the steady criterion; the set is complete either way
    (folder / ".lock").unlink()
    return folder


DRAWN = {}  # figure bytes by what write_figures drew them from, this session only


@pytest.fixture
def drawn_once(monkeypatch):
    """``plots.write_figures`` remembers what it drew from the same waveforms and summary: most tampered
    folders that plot accepts have the real set's summary.json and waveforms.csv (a figure or the log
    replaced, the manifest forged), and drawing their figures again cost nearly all of this module's time.
    The first drawing from each input is a real one; everything plot does around it (loading and
    verifying the folder, staging, the manifest) runs every time."""
    from generator.results import plots

    real = plots.write_figures

    def write_figures(w, layout, summary, ds, out_dir):
        h = hashlib.sha256(json.dumps(summary, sort_keys=True, default=repr).encode())
        h.update(np.ascontiguousarray(w.time_s).tobytes())
        for name in sorted(w.series):
            h.update(name.encode() + b"\0" + np.ascontiguousarray(w.series[name]).tobytes())
        key = h.hexdigest()  # the summary names the model (its options): with the waveforms, all a figure shows
        if key not in DRAWN:
            paths = real(w, layout, summary, ds, out_dir)
            DRAWN[key] = [(p.name, p.read_bytes()) for p in paths]
            return paths
        out = []
        for name, data in DRAWN[key]:
            (out_dir / name).write_bytes(data)
            out.append(out_dir / name)
        return out

    monkeypatch.setattr(plots, "write_figures", write_figures)


class Hang(BaseException):
    """Raised by the alarm: not an Exception, so the command's own handler cannot report it as exit 3."""


@contextmanager
def deadline(seconds):
    def ring(signum, frame):
        raise Hang(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, ring)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def run(argv):
    err, out = io.StringIO(), io.StringIO()
    old = sys.stderr, sys.stdout
    sys.stderr, sys.stdout = err, out
    try:
        with deadline(SECONDS):
            code = cli.main(argv)
    finally:
        sys.stderr, sys.stdout = old
    return code, err.getvalue()


def listing(folder):
    text = (folder / "MANIFEST.txt").read_text()
    return dict(reversed(line.split()) for line in text.split("files (SHA-256):\n", 1)[1].splitlines())


@pytest.mark.simulator
def test_plot_never_makes_the_manifest_vouch_for_a_tampered_deck(results_set, tmp_path, capsys):
    folder = tmp_path / "r"
    shutil.copytree(results_set, folder)
    before = (folder / "MANIFEST.txt").read_bytes()
    with open(folder / "deck.cir", "a") as fh:
        fh.write(".control\nshell touch /tmp/pwned\n.endc\n")
    for command in ("plot", "summarise"):  # plot rewrote MANIFEST so that it listed the tampered deck's hash
        assert cli.main([command, "--results", str(folder)]) == 2
        assert f"{folder / 'deck.cir'} was changed after the run that wrote it" in capsys.readouterr().err
    assert (folder / "MANIFEST.txt").read_bytes() == before


@pytest.mark.simulator
def test_plot_lists_its_figures_by_the_hashes_it_verified(results_set, tmp_path, capsys):
    folder = tmp_path / "r"
    shutil.copytree(results_set, folder)
    before = listing(folder)
    (folder / "pressure_path.png").unlink()  # a listed figure gone: the set is not what its manifest says ...
    assert cli.main(["summarise", "--results", str(folder)]) == 2
    assert f"{folder / 'pressure_path.png'} is missing: the results set lacks a file its MANIFEST.txt lists" \
        in capsys.readouterr().err
    assert cli.main(["plot", "--results", str(folder)]) == 0  # ... until plot draws it again
    after = listing(folder)
    figures = {n for n in after if n.endswith(".png")}
    assert figures == {n for n in before if n.endswith(".png")}
    assert {n: h for n, h in after.items() if n not in figures} == {n: h for n, h in before.items() if n not in figures}
    assert all(after[n] == hashlib.sha256((folder / n).read_bytes()).hexdigest() for n in figures)
    assert not list(folder.glob(".run-*"))
    assert cli.main(["summarise", "--results", str(folder)]) == 0


MUTATIONS = ["fifo", "folder", "link_zero", "link_folder", "link_nothing", "link_big", "truncate", "delete",
             "nan", "deep", "wrong_type", "junk"]


def mutate(folder, name, how, pick, big):
    path = folder / name
    text = path.read_bytes() if path.is_file() else b""
    if how in ("fifo", "folder", "delete") or how.startswith("link"):
        path.unlink()
    if how == "fifo":
        os.mkfifo(path)
    elif how == "folder":
        path.mkdir()
    elif how.startswith("link"):
        path.symlink_to({"link_zero": "/dev/zero", "link_folder": str(folder), "link_nothing": str(folder / "none"),
                         "link_big": str(big)}[how])
    elif how == "truncate":
        path.write_bytes(text[: pick % max(len(text), 1)])
    elif how == "junk":
        path.write_bytes(text[: pick % max(len(text), 1)] + b"\x00\xff{[\"," + text[pick % max(len(text), 1):])
    elif how in ("nan", "deep", "wrong_type"):
        numbers = list(re.finditer(rb"-?\d+\.?\d*(e-?\d+)?", text))
        if numbers:
            m = numbers[pick % len(numbers)]
            new = {"nan": b"NaN", "deep": b"[" * 3000 + b"1" + b"]" * 3000,
                   "wrong_type": [b'"x"', b"null", b"true", b"{}", b"[1, 2]", b"1e999"][pick % 6]}[how]
            path.write_bytes(text[: m.start()] + new + text[m.end():])


def check_folder(results_set, tmp, name, how, pick, forge):
    folder = tmp / "r"
    shutil.copytree(results_set, folder)
    big = tmp / "big"
    with open(big, "wb") as fh:
        fh.truncate(6_000_000)
    mutate(folder, name, how, pick, big)
    if forge and name != "MANIFEST.txt":
        forge_manifest(folder)  # the adversary fixes the hashes of the regular files
    manifest = (folder / "MANIFEST.txt").read_bytes() if os.path.isfile(folder / "MANIFEST.txt") else None
    for argv in (["summarise"], ["summarise", "--json"], ["plot"]):
        code, err = run(argv + ["--results", str(folder)])
        assert code in (0, 2), (name, how, pick, argv, code, err[-800:])
        assert "Traceback" not in err and "internal error" not in err, (name, how, argv, err[-800:])
        if code == 2:
            assert err.startswith("hemospice: error: "), err
        now = (folder / "MANIFEST.txt").read_bytes() if os.path.isfile(folder / "MANIFEST.txt") else None
        if argv[0] == "plot" and code == 0:  # only the figures plot drew may have changed their lines
            old = dict(reversed(line.split()) for line in manifest.decode().split("files (SHA-256):\n")[1].splitlines())
            new = dict(reversed(line.split()) for line in now.decode().split("files (SHA-256):\n")[1].splitlines())
            assert {n: h for n, h in new.items() if not n.endswith(".png")} == \
                   {n: h for n, h in old.items() if not n.endswith(".png")}
            assert all(h == hashlib.sha256((folder / n).read_bytes()).hexdigest()
                       for n, h in new.items() if n.endswith(".png"))
            manifest = now
        else:
            assert now == manifest, (name, how, argv, "the manifest was rewritten")
        redrawn = argv[0] == "plot" and name.endswith(".png")  # plot draws the figures again: not read
        if not forge and not redrawn and name != "MANIFEST.txt" and how not in ("truncate", "junk", "nan", "deep",
                                                                               "wrong_type"):
            assert code == 2, (name, how, argv, "a replaced file went unnoticed")
    shutil.rmtree(folder)


NAMES = ["summary.json", "waveforms.csv", "deck.cir", "diodes.lib", "ngspice.log", "MANIFEST.txt", "pressure_path.png"]
folders = dict(name=st.sampled_from(NAMES), how=st.sampled_from(MUTATIONS), pick=st.integers(0, 10**6),
               forge=st.booleans())


@pytest.mark.simulator
@settings(max_examples=max(6, FUZZ_EXAMPLES // 6), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(**folders)
def test_tampered_results_folders_give_our_error_or_a_valid_answer(results_set, drawn_once, tmp_path_factory, name,
                                                                   how, pick, forge):
    check_folder(results_set, tmp_path_factory.mktemp("fuzz"), name, how, pick, forge)


@pytest.mark.simulator
@pytest.mark.slow
@settings(max_examples=3 * FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(**folders)
def test_tampered_results_folders_at_length(results_set, drawn_once, tmp_path_factory, name, how, pick, forge):
    check_folder(results_set, tmp_path_factory.mktemp("fuzz"), name, how, pick, forge)


@pytest.mark.simulator
@pytest.mark.parametrize("how", MUTATIONS)
@pytest.mark.parametrize("name", ["summary.json", "waveforms.csv"])
def test_each_mutation_of_the_two_data_files_forged_or_not(results_set, drawn_once, tmp_path, name, how):
    """Every mutation at least once on the two files the commands parse (the random ones may miss some)."""
    for forge in (False, True):
        check_folder(results_set, tmp_path / str(forge), name, how, 12345, forge)
