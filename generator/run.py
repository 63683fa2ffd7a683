"""Running a netlist: the ngspice command line (default) or PySpice (in-process).

Both take the netlist text unchanged: the CLI backend runs ``ngspice -b -r
out.raw deck.cir`` (the output request is the ``-r`` flag, so the deck stays
portable); the PySpice backend loads the same text into libngspice. Both return
``rawfile.RawData`` with ngspice's lower-case vector names (``v(node)``,
``i(element)``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from . import rawfile
from .errors import SimulationError

DEFAULT_TIMEOUT_S = 300.0
PROGRESS_AFTER_S = 2.0
BACKENDS = ("ngspice", "pyspice")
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


def run_cli(deck: Path, workdir: Path, name: str = "deck", timeout_s: float = DEFAULT_TIMEOUT_S,
            progress: bool = True) -> rawfile.RawData:
    """Run ngspice in batch mode on ``deck`` (unchanged); raw and log go to ``workdir/name.*``."""
    exe = ngspice_path()
    workdir.mkdir(parents=True, exist_ok=True)
    raw, log = workdir / f"{name}.raw", workdir / f"{name}.log"
    for stale in (raw, log):
        if stale.exists():
            stale.unlink()
    start = time.monotonic()
    with open(log, "wb") as fh:
        proc = subprocess.Popen([exe, "-b", "-r", str(raw), str(deck)], stdout=fh, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, cwd=workdir)
        shown = 0
        try:
            while True:
                try:
                    proc.wait(timeout=0.25)
                    break
                except subprocess.TimeoutExpired:
                    elapsed = time.monotonic() - start
                    if elapsed > timeout_s:
                        proc.kill()
                        proc.wait()
                        raise SimulationError(f"ngspice did not finish within {timeout_s:g} s "
                                              f"(deck {deck}; log {log})") from None
                    if progress and elapsed > PROGRESS_AFTER_S and int(elapsed) > shown:
                        shown = int(elapsed)
                        print(f"\rngspice running ... {shown} s", end="", file=sys.stderr, flush=True)
        except BaseException:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
            raise
        finally:
            if shown:
                print(file=sys.stderr)
    text = log.read_text(errors="replace")
    errors = error_lines(text)
    if proc.returncode != 0 or errors or not raw.exists():
        detail = "\n".join(f"  | {l}" for l in (errors or text.splitlines()[-12:]))
        raise SimulationError(f"ngspice failed (exit {proc.returncode}) on {deck}; log {log}:\n{detail}")
    return rawfile.read(raw)


def libngspice_path() -> str:
    env = os.environ.get("NGSPICE_LIBRARY_PATH")
    for candidate in ([env] if env else []) + list(LIBNGSPICE_CANDIDATES):
        if candidate and Path(candidate).exists():
            return candidate
    raise SimulationError("libngspice.so.0 not found for the PySpice backend. Install it with "
                          "'sudo apt-get install libngspice0', or set NGSPICE_LIBRARY_PATH to the library file")


_INCLUDE = re.compile(r"^(\.include\s+)(\S+)\s*$", re.I | re.M)


def resolve_includes(deck_text: str, folder: Path) -> str:
    """Relative .include paths made absolute against the deck's folder, as a SPICE tool
    resolves them (libngspice, loaded from text, has no deck folder of its own)."""
    return _INCLUDE.sub(lambda m: m.group(1) + str((folder / m.group(2)).resolve()), deck_text)


def run_pyspice(deck: Path) -> rawfile.RawData:
    """Run the deck in libngspice through PySpice 1.5, in this process."""
    deck_text = resolve_includes(deck.read_text(), deck.parent)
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


def run(deck: Path, workdir: Path, backend: str = "ngspice", name: str = "deck",
        timeout_s: float = DEFAULT_TIMEOUT_S, progress: bool = True) -> rawfile.RawData:
    """Simulate the deck file with the chosen backend; ngspice's raw and log go to workdir."""
    if backend == "ngspice":
        return run_cli(deck, workdir, name, timeout_s, progress)
    if backend == "pyspice":
        return run_pyspice(deck)
    raise SimulationError(f"unknown backend {backend!r}; choose one of {', '.join(BACKENDS)}")
