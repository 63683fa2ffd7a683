"""The simulator engines: PySpice in threads, and the timeout of a run at any size."""

import contextlib
import os
import subprocess
import sys
import textwrap
import threading
import time

import pytest

from conftest import ROOT
from generator.errors import InputError, SimulationError
from generator.run import engines
from simulators import require_ngspice

# two threads of one process run the committed deck through PySpice, once with and once without
# a first serial run (which decides whether the crash is in initialisation or in the runs)
THREADS = textwrap.dedent("""
    import sys, threading
    from pathlib import Path
    from generator.run import engines
    deck = Path(sys.argv[1])
    if sys.argv[2] == "serial-first":
        engines.run_pyspice(deck)
    out, errors = {}, []
    def work(i):
        try:
            out[i] = len(engines.run_pyspice(deck)["time"])
        except Exception as exc:
            errors.append(f"{type(exc).__module__}.{type(exc).__name__}: {exc}")
    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    print("rows", sorted(out.values()), "errors", errors)
""")


@pytest.mark.simulator
@pytest.mark.parametrize("first", ["serial-first", "threads-only"])
def test_pyspice_in_two_threads_runs_both_one_after_the_other(first, tmp_path):
    """Before the lock: exit 139 (segmentation fault), a hang, or cffi.CDefError in one thread.
    In a subprocess, so that a crash fails this test instead of killing pytest."""
    require_ngspice()
    deck = ROOT / "netlists" / "hemospice_paper.cir"
    rows = len(engines.run_cli(deck, tmp_path, progress=False)["time"])
    proc = subprocess.run([sys.executable, "-c", THREADS, str(deck), first], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.returncode == 0, f"exit {proc.returncode}: {proc.stderr[-2000:]}"
    assert proc.stdout.strip().splitlines()[-1] == f"rows {[rows, rows]} errors []"


@contextlib.contextmanager
def another_thread_holds_the_pyspice_lock(seconds: float):
    """Another thread holds the PySpice backend's lock (as during its run) for at most ``seconds``,
    released when the block ends."""
    released = threading.Event()
    holder = threading.Thread(target=lambda: (engines._PYSPICE_LOCK.acquire(), released.wait(seconds),
                                              engines._PYSPICE_LOCK.release()))
    holder.start()
    try:
        while not engines._PYSPICE_LOCK.locked():
            time.sleep(0.001)
        yield
    finally:
        released.set()
        holder.join()


def test_a_pyspice_run_waits_for_another_threads_and_says_so_when_its_time_is_up(tmp_path):
    deck = tmp_path / "deck.cir"
    deck.write_text("* x\n.end\n")
    with another_thread_holds_the_pyspice_lock(5):
        start = time.monotonic()
        with pytest.raises(SimulationError) as info:
            engines.run_pyspice(deck, timeout_s=0.2)
        assert 0.2 <= time.monotonic() - start < 2.0
    assert str(info.value) == ("the PySpice backend waited 0.2 s for another thread's run to end: libngspice runs "
                               "one simulation at a time in a process (use the ngspice backend, or processes, "
                               "for parallel runs)")


def test_a_process_forked_during_a_pyspice_run_is_told_why_it_cannot_run_one(tmp_path):
    """A child forked while another thread held the lock inherited it held: its run waited its whole
    timeout, then blamed 'another thread's run' (there is none in the child) and advised processes."""
    deck = tmp_path / "deck.cir"
    deck.write_text("* x\n.end\n")
    read, write = os.pipe()
    with another_thread_holds_the_pyspice_lock(10):
        pid = os.fork()
        if pid == 0:  # the child: one run, its message into the pipe
            try:
                start = time.monotonic()
                engines.run_pyspice(deck, timeout_s=5)
                message = "ran"
            except SimulationError as exc:
                message = f"{time.monotonic() - start:.3f} {exc}"
            os.write(write, message.encode())
            os._exit(0)
        os.close(write)
        os.waitpid(pid, 0)
        took, said = os.read(read, 4096).decode().split(" ", 1)
    assert float(took) < 1.0 and said.startswith("the PySpice backend cannot run in this process: it was forked "
                                                 "while another thread ran libngspice")
    assert not engines._FORKED_MID_RUN  # the parent itself is not concerned


SLOW_DECK = "* long\nV1 a 0 SIN(0 1 1k)\nR1 a b 1k\nC1 b 0 1u\n.tran 1n 10 0 1n\n.end\n"


@pytest.mark.simulator
@pytest.mark.parametrize("timeout_s", [1e-9, 0.05])
def test_a_tiny_timeout_stops_ngspice_at_once(timeout_s, tmp_path):
    """Before: the time was checked only after a first wait of 0.25 s."""
    require_ngspice()
    deck = tmp_path / "long.cir"
    deck.write_text(SLOW_DECK)
    start = time.monotonic()
    with pytest.raises(SimulationError, match=rf"^ngspice did not finish within {timeout_s:g} s \(deck and log kept in "):
        engines.run_cli(deck, tmp_path, "long", timeout_s=timeout_s, progress=False)
    assert time.monotonic() - start < timeout_s + 0.2  # the kill included; before: at least 0.25 s


@pytest.mark.parametrize("timeout_s", [0, -1.0, 86_401, 1e300])
def test_a_timeout_out_of_range_is_refused_before_anything_runs(timeout_s, tmp_path):
    with pytest.raises(InputError) as info:
        engines.run_cli(tmp_path / "missing.cir", tmp_path, timeout_s=timeout_s)
    assert str(info.value) == ("1 problem in the input:\n  - option --timeout: timeout out of range "
                               f"(value {str(timeout_s)!r}); allowed: > 0 and ≤ 86400 s "
                               "(TIMEOUT_RANGE in generator/run/engines.py)")
    with pytest.raises(InputError, match="option --timeout: timeout out of range"):
        engines.run_pyspice(tmp_path / "missing.cir", timeout_s=timeout_s)


@pytest.mark.parametrize("timeout_s, reason", [(10**400, "not a finite number"), (float("inf"), "not a finite number"),
                                               (float("nan"), "not a finite number"), ("10", "not a real number"),
                                               (True, "not a real number"), (None, "not a real number")])
def test_a_timeout_that_is_no_number_is_refused_saying_why(timeout_s, reason, tmp_path):
    for run in (lambda: engines.run_cli(tmp_path / "missing.cir", tmp_path, timeout_s=timeout_s),
                lambda: engines.run_pyspice(tmp_path / "missing.cir", timeout_s=timeout_s)):
        with pytest.raises(InputError, match=f"option --timeout: timeout {reason}"):
            run()


def test_a_timeout_follows_the_api_number_rule():
    """NumPy scalars and 0-d arrays, Fraction and Decimal are numbers as for every with_* value (they were
    refused as 'out of range (value '100')')."""
    import decimal
    import fractions

    import numpy as np
    for value in (100, 100.0, np.int64(100), np.float32(100), np.array(100.0), fractions.Fraction(100),
                  decimal.Decimal("100")):
        assert engines.check_timeout(value) == 100.0 and type(engines.check_timeout(value)) is float
