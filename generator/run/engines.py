"""Simulator engines, one class per simulator behind one interface (``Engine.run``):

    NgspiceCLI      ``ngspice -b -r out.raw deck.cir`` (the default; the output request is
                    the ``-r`` flag, so the deck stays portable)
    PySpiceShared   the same text loaded into libngspice through PySpice 1.5, in-process

gnucap 2017.10 runs in batch mode through ``run_gnucap`` (a second, independent engine for the
verification): it prints only the node voltages a deck asks for, so it is not an ``Engine``.

Every engine takes the deck file unchanged and returns ``rawfile.RawData`` with
ngspice's lower-case vector names (``time``, ``v(node)``, ``i(element)``). This layer
knows SPICE, not physiology. ``engine(name)`` gives the engine of a backend name.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

from generator.errors import HemospiceError, InputError, Problem, SimulationError
from generator.io import rawfile
from generator.io.numbers import NotANumber, real_number, shown
from generator.io.ranges import Range
from generator.netlist.text import include_target
from generator.io.scratch import private_folder

DEFAULT_TIMEOUT_S = 300.0
# seconds allowed per simulator run: any positive time is honoured (a tiny one stops the run at
# once); beyond a day is refused as a mistake (threading's waits overflow near 1e9 s)
TIMEOUT_RANGE = Range(0.0, 86_400.0, unit="s")
PROGRESS_AFTER_S = 2.0
CANCEL_POLL_S = 0.02  # how often a run given a ``cancel`` event looks at it (ngspice is killed within this)
LIBNGSPICE_CANDIDATES = (
    "/usr/lib/x86_64-linux-gnu/libngspice.so.0",
    "/usr/lib/aarch64-linux-gnu/libngspice.so.0",
    "/usr/lib/libngspice.so.0",
    "/usr/local/lib/libngspice.so.0",
    "/usr/local/lib/libngspice.so",
)
_ERROR_LINE = re.compile(r"error|singular|timestep too small|aborted|fatal|no such file|not found|"
                         r"could not find|can't find|unknown", re.I)
_BENIGN = re.compile(r"^\s*(Note:|Warning: .*(?:ngspice\.tmp|spinit))", re.I)


def check_timeout(timeout_s: float) -> float:
    """``timeout_s`` as a float if it is a number of seconds (the API's one rule, ``io.numbers``) in
    TIMEOUT_RANGE; InputError otherwise."""
    allowed = f"{TIMEOUT_RANGE.text()} (TIMEOUT_RANGE in generator/run/engines.py)"
    try:
        x = real_number(timeout_s)
    except NotANumber as exc:
        raise InputError([Problem("option --timeout", f"timeout {exc.reason}", value=shown(timeout_s),
                                  allowed=allowed)]) from None
    if not TIMEOUT_RANGE.contains(x):
        raise InputError([Problem("option --timeout", "timeout out of range", value=shown(timeout_s),
                                  allowed=allowed)])
    return x


def ngspice_path() -> str:
    path = shutil.which("ngspice")
    if path is None:
        raise SimulationError(
            "ngspice is not installed. Install it with 'make setup', or on Debian/Ubuntu: "
            "sudo apt-get install ngspice libngspice0")
    return path


def error_lines(log: str, limit: int = 12) -> list[str]:
    """The log lines that matter when a run fails."""
    out: list[str] = []
    all_lines = log.splitlines()
    for i, line in enumerate(all_lines):
        if _ERROR_LINE.search(line) and not _BENIGN.search(line):
            out.append(line.rstrip())
            # "Error on line 4 ...:" and "can't find model ... from line" are followed by the card
            if line.rstrip().endswith((":", "from line")) and i + 1 < len(all_lines):
                out.append(all_lines[i + 1].rstrip())
    return list(dict.fromkeys(out))[:limit]


PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def parent_death_signal(signum: int):
    """Linux: a function that asks the kernel to send ``signum`` to the calling process when its
    parent (the thread that started it) dies, SIGKILL included; None elsewhere. Looked up before a
    fork, so the child (``preexec_fn``) only makes the one system call."""
    if not sys.platform.startswith("linux"):
        return None
    try:
        import ctypes

        prctl = ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None
    return lambda: prctl(PR_SET_PDEATHSIG, int(signum), 0, 0, 0)


class Cancelled(HemospiceError):
    """A run stopped because its ``cancel`` event was set (the interactive page's stale runs)."""


def check_cancel(cancel) -> None:
    """Raise ``Cancelled`` when ``cancel`` (a ``threading.Event`` or None) is set."""
    if cancel is not None and cancel.is_set():
        raise Cancelled("cancelled")


def run_cli(deck: Path, workdir: Path, name: str = "deck", timeout_s: float = DEFAULT_TIMEOUT_S,
            progress: bool = True, cancel: threading.Event | None = None) -> rawfile.RawData:
    """Run ngspice in batch mode on ``deck`` (unchanged); raw and log go to ``workdir/name.*``.
    ngspice is stopped once ``timeout_s`` (TIMEOUT_RANGE) has passed, however small it is, or
    within ``CANCEL_POLL_S`` of ``cancel`` being set (then ``Cancelled`` is raised)."""
    timeout_s = check_timeout(timeout_s)
    check_cancel(cancel)
    exe = ngspice_path()
    workdir.mkdir(parents=True, exist_ok=True)
    raw, log = workdir / f"{name}.raw", workdir / f"{name}.log"
    for stale in (raw, log):
        if stale.exists():
            stale.unlink()
    start = time.monotonic()
    with open(log, "wb") as fh:
        # ngspice 39 dies of a segmentation fault when HOME is unset (it looks for ~/.spiceinit):
        # give it the work folder then (seen with `env -i`, cron jobs and some CI runners)
        env = dict(os.environ)
        env.setdefault("HOME", str(workdir.resolve()))
        # ngspice dies with its parent, even a killed one (Linux; elsewhere it runs its deck to the end)
        import signal

        proc = subprocess.Popen([exe, "-b", "-r", str(raw), str(deck)], stdout=fh, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=workdir, env=env,
                                preexec_fn=parent_death_signal(signal.SIGKILL))
        try:
            finished = _wait(proc, start, timeout_s, progress, cancel)
        except BaseException:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            raise
        if not finished:
            raise SimulationError(f"ngspice did not finish within {timeout_s:g} s "
                                  f"(deck and log kept in {keep_log(log, deck)})") from None
    text = log.read_text(errors="replace")
    errors = error_lines(text)
    if proc.returncode != 0 or errors or not raw.exists():
        detail = "\n".join(f"  | {l}" for l in (errors or text.splitlines()[-12:]))
        kept = keep_log(log, deck)
        raise SimulationError(f"ngspice failed (exit {proc.returncode}) on {deck.name}; its deck and log are kept "
                              f"in {kept}:\n{detail}")
    return rawfile.read(raw)


def _wait(proc: subprocess.Popen, start: float, timeout_s: float, progress: bool,
          cancel: threading.Event | None = None) -> bool:
    """Wait for ``proc`` until ``start + timeout_s``: True when it ended, False when the time
    passed first (then it is killed). Each wait lasts the time remaining, or until the next
    progress second (or ``CANCEL_POLL_S`` with a ``cancel`` event: set, it is killed and
    ``Cancelled`` raised): never longer, however small the timeout."""
    # a thread blocks in wait(): the loop wakes the moment ngspice ends (Popen.wait with a
    # timeout polls with sleeps of up to 50 ms, a tenth of a whole run of the paper model)
    waiter = threading.Thread(target=proc.wait, daemon=True)
    waiter.start()
    deadline, shown = start + timeout_s, 0
    try:
        while True:
            next_tick = start + max(PROGRESS_AFTER_S, shown + 1.0) if progress else deadline
            if cancel is not None:
                next_tick = min(next_tick, time.monotonic() + CANCEL_POLL_S)
            waiter.join(max(0.0, min(deadline, next_tick) - time.monotonic()))
            if not waiter.is_alive():
                return True
            if cancel is not None and cancel.is_set():
                proc.kill()
                proc.wait()
                raise Cancelled("cancelled")
            elapsed = time.monotonic() - start
            if elapsed >= timeout_s:
                proc.kill()
                proc.wait()
                return False
            if progress and elapsed > PROGRESS_AFTER_S and int(elapsed) > shown:
                shown = int(elapsed)
                print(f"\rngspice running ... {shown} s", end="", file=sys.stderr, flush=True)
    finally:
        if shown:
            print(file=sys.stderr)


def keep_log(log: Path, deck: Path) -> Path:
    """A copy of a failed run's log and deck in a folder that outlives the run's private one
    (an error message must not point into a folder removed before it is read)."""
    kept = Path(tempfile.mkdtemp(prefix="hemospice-failed-"))
    for f in (log, deck):
        try:
            shutil.copyfile(f, kept / f.name)
        except OSError:
            pass
    return kept


def libngspice_path() -> str:
    env = os.environ.get("NGSPICE_LIBRARY_PATH")
    for candidate in ([env] if env else []) + list(LIBNGSPICE_CANDIDATES):
        if candidate and Path(candidate).exists():
            return candidate
    raise SimulationError("libngspice.so.0 not found for the PySpice backend. Install it with "
                          "'sudo apt-get install libngspice0', or set NGSPICE_LIBRARY_PATH to the library file")


# an .include card's path, bare or double-quoted (netlist.text.include_target writes both)
_INCLUDE = re.compile(r'^(\.include\s+)(?:"([^"\n]*)"|(\S+))[ \t]*$', re.I | re.M)


def resolve_includes(deck_text: str, folder: Path) -> str:
    """Relative .include paths made absolute against the deck's folder, as a SPICE tool
    resolves them (libngspice, loaded from text, has no deck folder of its own); written
    back as ``netlist.text`` writes them (quoted when the path has spaces or non-ASCII)."""
    def absolute(m: re.Match) -> str:
        path = m.group(2) if m.group(2) is not None else m.group(3)
        return m.group(1) + include_target(str((folder / path).resolve()))

    return _INCLUDE.sub(absolute, deck_text)


# libngspice is one C library per process with global state, and PySpice 1.5 shares one instance
# of it (NgSpiceShared.new_instance, unlocked; its cffi cdef not re-entrant): two threads at once
# raised cffi.CDefError ("duplicate declaration of struct ngcomplex"), hung, or killed the
# interpreter (exit 139, once 134 "realloc: can't allocate"). Every use of it, loading and
# initialisation included, holds this lock: threads of one process run PySpice one at a time.
_PYSPICE_LOCK = threading.Lock()
# a process forked while another of its threads held the lock inherits libngspice mid-run and a lock
# no thread of it will release: its runs are refused at once, saying why (not after the whole timeout)
_FORKED_MID_RUN = False


def _before_fork() -> None:
    global _LOCKED_AT_FORK
    _LOCKED_AT_FORK = _PYSPICE_LOCK.locked()


def _after_fork_in_child() -> None:
    global _PYSPICE_LOCK, _FORKED_MID_RUN
    _FORKED_MID_RUN = _FORKED_MID_RUN or _LOCKED_AT_FORK
    _PYSPICE_LOCK = threading.Lock()


_LOCKED_AT_FORK = False
if hasattr(os, "register_at_fork"):
    os.register_at_fork(before=_before_fork, after_in_child=_after_fork_in_child)


def run_pyspice(deck: Path, timeout_s: float = DEFAULT_TIMEOUT_S) -> rawfile.RawData:
    """Run the deck in libngspice through PySpice 1.5, in this process. Thread-safe by
    serialising: a run waits for another thread's (``_PYSPICE_LOCK``) up to ``timeout_s``; the run
    itself cannot be stopped (libngspice runs inside this process)."""
    timeout_s = check_timeout(timeout_s)
    if _FORKED_MID_RUN:
        raise SimulationError("the PySpice backend cannot run in this process: it was forked while another "
                              "thread ran libngspice, whose state it inherited mid-run (use the ngspice backend "
                              "in forked processes, or start them with multiprocessing's 'spawn')")
    deck_text = resolve_includes(deck.read_text(encoding="utf-8"), deck.parent)
    if not _PYSPICE_LOCK.acquire(timeout=timeout_s):
        raise SimulationError(f"the PySpice backend waited {timeout_s:g} s for another thread's run to end: "
                              "libngspice runs one simulation at a time in a process (use the ngspice "
                              "backend, or processes, for parallel runs)")
    try:
        return _run_pyspice_locked(deck_text)
    finally:
        _PYSPICE_LOCK.release()


def _run_pyspice_locked(deck_text: str) -> rawfile.RawData:
    # PySpice 1.5 looks for 'libngspice.so'; Debian ships 'libngspice.so.0': name it explicitly.
    os.environ["NGSPICE_LIBRARY_PATH"] = libngspice_path()
    import logging

    logging.getLogger("PySpice").setLevel(logging.ERROR)  # "Unsupported Ngspice version 39" is harmless
    from PySpice.Spice.NgSpice.Shared import NgSpiceShared

    ng = NgSpiceShared.new_instance()
    try:
        ng.load_circuit(deck_text)
        ng.run()
        plot = ng.plot(None, ng.last_plot)
        keys = sorted(k for k in plot if k.lower() != "time")
        # libngspice names vectors 'node' and 'element#branch'; raw files 'v(node)' and 'i(element)'
        names = ["time"] + [f"i({k.lower()[:-7]})" if k.lower().endswith("#branch") else f"v({k.lower()})"
                            for k in keys]
        columns = [np.real(plot["time"]._data)] + [np.real(plot[k]._data) for k in keys]
        return rawfile.RawData(ng.last_plot, names, np.column_stack(columns).astype(float))
    except SimulationError:
        raise
    except Exception as exc:  # PySpice raises its own NgSpiceCommandError and friends
        raise SimulationError(f"PySpice/libngspice failed: {exc}") from None
    finally:
        ng.destroy()


# --- gnucap ------------------------------------------------------------------------

_SUFFIX = {"f": 1e-15, "p": 1e-12, "n": 1e-9, "u": 1e-6, "m": 1e-3, "k": 1e3, "meg": 1e6, "g": 1e9, "t": 1e12}


def spice_number(text: str) -> float:
    """A number as SPICE tools print it, with an optional scale suffix (1.5K, 2.2u, 3Meg)."""
    t = text.strip().lower()
    for suffix in ("meg", "f", "p", "n", "u", "m", "k", "g", "t"):
        if t.endswith(suffix) and t[: -len(suffix)].replace(".", "", 1).replace("-", "", 1).replace("e", "", 1) \
                .replace("+", "", 1).isdigit():
            return float(t[: -len(suffix)]) * _SUFFIX[suffix]
    return float(t)


def ngspice_version() -> str:
    """'ngspice-39' as ``ngspice --version`` prints it (for reports)."""
    out = subprocess.run([ngspice_path(), "--version"], capture_output=True, text=True, timeout=30).stdout
    m = re.search(r"ngspice-\S+", out)
    return m.group(0) if m else "ngspice (version not printed)"


def package_version(name: str) -> str:
    """The Debian package version of a simulator (gnucap prints none of its own), or ''."""
    exe = shutil.which("dpkg-query")
    if exe is None:
        return ""
    proc = subprocess.run([exe, "-W", "-f", "${Version}", name], capture_output=True, text=True, timeout=30)
    return proc.stdout.strip() if proc.returncode == 0 else ""


def gnucap_path() -> str | None:
    return shutil.which("gnucap")


def run_gnucap(deck_text: str, nodes: list[str], timeout_s: float = DEFAULT_TIMEOUT_S,
               folder: Path | None = None) -> tuple[np.ndarray, dict[str, np.ndarray], str]:
    """Run a deck in gnucap with `.print tran v(node) ...` added; parse its table.

    gnucap does not read ngspice's `-r` raw output request, so this adapter adds the
    output request to a copy of the deck (the only change), and resolves its relative .include
    paths against ``folder`` (the deck's own; default the current folder, where gnucap itself
    reads them)."""
    exe = gnucap_path()
    if exe is None:
        raise SimulationError("gnucap is not installed (Debian: apt-get install gnucap)")
    with private_folder(prefix="hemospice-gnucap-") as tmp:
        text = resolve_includes(deck_text, folder or Path.cwd()).replace(
            "\n.tran", "\n.print tran " + " ".join(f"v({n})" for n in nodes) + "\n.tran", 1)
        deck = Path(tmp) / "deck.cir"
        deck.write_text(text, encoding="utf-8")
        # the deck by its bare name from its folder: gnucap cuts a -b argument at its first space
        # (a temporary folder under a TMPDIR with a space)
        try:
            proc = subprocess.run([exe, "-b", deck.name], cwd=tmp, capture_output=True, text=True,
                                  timeout=check_timeout(timeout_s))
        except subprocess.TimeoutExpired:
            raise SimulationError(f"gnucap did not finish within {timeout_s:g} s") from None
    log = proc.stdout + proc.stderr
    rows, header = [], None
    for line in log.splitlines():
        if line.startswith("#Time"):
            header = line.split()[1:]
            continue
        if header is not None:
            fields = line.split()
            if len(fields) == len(header) + 1:
                try:
                    rows.append([spice_number(x) for x in fields])
                except ValueError:
                    pass
    if not rows:
        raise SimulationError("gnucap printed no transient table:\n" + log[-2000:])
    data = np.array(rows)
    return data[:, 0], {n: data[:, i + 1] for i, n in enumerate(nodes)}, log




# --- one interface -------------------------------------------------------------------

class Engine:
    """A simulator: ``run(deck, workdir, name)`` simulates a deck file and returns its vectors."""

    name = ""

    def run(self, deck: Path, workdir: Path, name: str = "deck", timeout_s: float = DEFAULT_TIMEOUT_S,
            progress: bool = True, cancel: threading.Event | None = None) -> rawfile.RawData:
        """``cancel``: a run stops (``Cancelled``) when it is set: before it starts, or (ngspice) while it runs."""
        raise NotImplementedError


class NgspiceCLI(Engine):
    name = "ngspice"

    def run(self, deck, workdir, name="deck", timeout_s=DEFAULT_TIMEOUT_S, progress=True, cancel=None):
        return run_cli(deck, workdir, name, timeout_s, progress, cancel)


class PySpiceShared(Engine):
    name = "pyspice"

    def run(self, deck, workdir, name="deck", timeout_s=DEFAULT_TIMEOUT_S, progress=True, cancel=None):
        check_cancel(cancel)  # libngspice in-process cannot be stopped halfway: only before it starts
        return run_pyspice(deck, timeout_s)


ENGINES = {"ngspice": NgspiceCLI, "pyspice": PySpiceShared}
BACKENDS = tuple(ENGINES)  # the names ``simulate(model, backend=...)`` and ``--backend`` accept


def engine(backend: str) -> Engine:
    """The engine of a backend name (the ones ``simulate`` accepts: BACKENDS)."""
    if backend not in ENGINES:
        raise SimulationError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
    return ENGINES[backend]()
