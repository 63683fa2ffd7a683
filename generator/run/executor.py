"""Where a study's work runs: one interface, two engines.

    LocalExecutor(jobs)               a process pool on this machine (the default; nothing to start)
    DaskExecutor(scheduler, jobs)     Dask distributed: an existing cluster (``tcp://host:8786``), or
                                      without an address a local cluster of ``jobs`` worker processes

A study calls ``executor.run(func, chunks, on_done)``: ``func`` is a module-level function (it
is pickled to the workers), each chunk a picklable argument (a list of subjects);
``on_done(index, result)`` is called in the calling process as each chunk finishes, in the
order they finish, so the study can write every chunk at once and a rerun can skip it.
A chunk whose worker is lost is run again: Dask reschedules the tasks of a lost worker by
itself; the local pool, when a worker dies, starts a new pool for the chunks not yet done
(``RETRIES`` times). Both are kept libraries (``concurrent.futures``, ``distributed``); the
only code here is the common interface and the clean stop on Ctrl-C or a signal.
"""

from __future__ import annotations

import os
import re
import sys
from contextlib import contextmanager
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Protocol, Sequence

from generator.errors import HemospiceError, InputError, Problem
from generator.io.numbers import shown
from generator.io.ranges import count_range

MAX_JOBS = 64
RETRIES = 2  # new local pools after a worker died


class Executor(Protocol):
    name: str

    def run(self, func: Callable[[Any], Any], chunks: Sequence[Any],
            on_done: Callable[[int, Any], None]) -> None: ...


def check_jobs(jobs: int) -> int:
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not 1 <= jobs <= MAX_JOBS:
        raise InputError([Problem("option --jobs", "worker count out of range", value=shown(jobs),
                                  allowed=count_range(1, MAX_JOBS).text())])
    return jobs


class LocalExecutor:
    """``jobs`` worker processes on this machine; ``jobs`` = 1 runs in this process."""

    name = "local"

    def __init__(self, jobs: int = 1):
        self.jobs = check_jobs(jobs)

    def run(self, func, chunks, on_done) -> None:
        todo = list(range(len(chunks)))
        if self.jobs == 1 or len(todo) <= 1:
            for i in todo:
                on_done(i, func(chunks[i]))
            return
        for attempt in range(RETRIES + 1):
            pool = ProcessPoolExecutor(max_workers=min(self.jobs, len(todo)), initializer=die_with_parent,
                                       initargs=(os.getpid(),))
            try:
                futures = {pool.submit(func, chunks[i]): i for i in todo}
                for f in as_completed(futures):
                    try:
                        result = f.result()
                    except BrokenProcessPool:
                        continue  # run again below, in a new pool
                    on_done(futures[f], result)
                    todo.remove(futures[f])
            except BaseException:
                _stop(pool)
                raise
            pool.shutdown()
            if not todo:
                return
        raise HemospiceError(f"{len(todo)} chunk(s) lost their worker {RETRIES + 1} times; see the system log "
                             "(out of memory?)")


WATCH_S = 0.5  # how often a worker looks whether its parent is gone (the portable fallback)
UNWIND_S = 2.0  # then the time its SIGTERM clean-up gets before it exits regardless


def die_with_parent(creator: int) -> None:
    """A pool worker's initializer: the worker ends when the process that started it (``creator``,
    its pid) dies, even of SIGKILL, which leaves it no chance to stop its pool (a worker blocks on
    its task queue for ever otherwise). Linux: the kernel sends it SIGTERM the moment its parent
    dies (``prctl(PR_SET_PDEATHSIG)``, ``engines.parent_death_signal``); a creator already gone
    when the worker starts is seen too. Every POSIX system (Linux, macOS, the BSDs): a daemon thread
    sees ``os.getppid()`` change (an orphan is adopted by init or a subreaper) within ``WATCH_S``
    and sends it SIGTERM. SIGTERM unwinds the worker as the command line's own handler does (its
    ngspice killed, its private folders removed); a worker still there ``UNWIND_S`` later exits.
    Not on Windows, where a parent's id never changes: there nothing watches."""
    import signal
    import threading

    from generator.run.engines import parent_death_signal

    parent = os.getppid()
    set_signal = parent_death_signal(signal.SIGTERM)
    if set_signal is not None:
        set_signal()
    try:
        os.kill(creator, 0)
    except ProcessLookupError:  # it died before the kernel was told (or the watch began)
        os.kill(os.getpid(), signal.SIGTERM)
    except OSError:
        pass
    if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
        signal.signal(signal.SIGTERM, _unwind)  # a spawned worker: SIGTERM must unwind, not kill outright
    if os.name == "posix":
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True, name="hemospice-parent-watch").start()


def _unwind(signum, frame):
    raise SystemExit(128 + signum)


def _watch_parent(parent: int) -> None:
    import signal
    import time

    while os.getppid() == parent:
        time.sleep(WATCH_S)
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(UNWIND_S)
    os._exit(128 + signal.SIGTERM)


def _stop(pool: ProcessPoolExecutor) -> None:
    """Ctrl-C or a signal: stop now, not when the running chunks end (their ngspice too)."""
    workers = list(getattr(pool, "_processes", {}).values())
    for proc in workers:  # SIGTERM: a worker unwinds and kills its ngspice
        proc.terminate()
    for proc in workers:
        proc.join(timeout=0.5)
        if proc.is_alive():
            proc.kill()
    pool.shutdown(wait=False, cancel_futures=True)


class DaskExecutor:
    """Dask distributed. ``scheduler``: the address of a running scheduler (``dask scheduler``,
    workers started with ``dask worker ADDRESS``); None starts a local cluster of ``jobs``
    single-threaded worker processes for the run. Each chunk is one task; a task whose worker
    is lost is rescheduled by the scheduler (up to distributed's ``allowed-failures``)."""

    name = "dask"

    def __init__(self, scheduler: str | None = None, jobs: int = 2, connect_timeout_s: float = 30.0):
        self.scheduler = scheduler
        self.connect_timeout_s = connect_timeout_s
        self.jobs = check_jobs(jobs)
        if scheduler is not None and not re.fullmatch(r"(tcp|tls)://[A-Za-z0-9_.\-\[\]:]+:([0-9]{1,5})", str(scheduler)) \
                or (scheduler is not None and not 0 < int(str(scheduler).rsplit(":", 1)[1]) < 65536):
            raise InputError([Problem("option --scheduler", "not a scheduler address", value=str(scheduler),
                                      allowed="tcp://HOST:PORT, PORT 1-65535 (what 'dask scheduler' prints)")])

    def run(self, func, chunks, on_done) -> None:
        try:
            from distributed import Client, LocalCluster, as_completed as dask_completed
        except ImportError:
            raise HemospiceError("the Dask engine needs the 'distributed' package: pip install 'hemospice[studies]'") \
                from None
        cluster = None
        try:
            if self.scheduler is None:
                cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                       dashboard_address=None)
                client = Client(cluster)
            else:
                client = Client(self.scheduler, timeout=self.connect_timeout_s)
        except (OSError, TimeoutError, ValueError) as exc:
            raise HemospiceError(f"cannot reach the Dask scheduler {self.scheduler}: {exc}") from None
        try:
            futures = [client.submit(func, chunk, key=f"hemospice-chunk-{i}-{id(chunks)}", pure=False)
                       for i, chunk in enumerate(chunks)]
            index = {f.key: i for i, f in enumerate(futures)}
            for f in dask_completed(futures):
                on_done(index[f.key], f.result())
        finally:
            client.close()
            if cluster is not None:
                cluster.close()


@contextmanager
def kept(ex: Executor | None):
    """``ex`` for a block of many short ``run`` calls (a calibration's Jacobians): a local Dask
    cluster is started once for the block, not once a call; any other executor as it is."""
    if not isinstance(ex, DaskExecutor) or ex.scheduler is not None:
        yield ex
        return
    try:
        from distributed import LocalCluster
    except ImportError:
        raise HemospiceError("the Dask engine needs the 'distributed' package: pip install 'hemospice[studies]'") \
            from None
    cluster = LocalCluster(n_workers=ex.jobs, threads_per_worker=1, processes=True, dashboard_address=None)
    try:
        yield DaskExecutor(cluster.scheduler_address, ex.jobs, ex.connect_timeout_s)
    finally:
        cluster.close()


def executor(engine: str | None = None, jobs: int = 1, scheduler: str | None = None) -> Executor:
    """The executor of a command line: ``--engine local|dask``, ``--scheduler ADDRESS`` (Dask)."""
    if scheduler is not None and engine == "local":
        raise InputError([Problem("option --scheduler", "a scheduler address is for the Dask engine, not --engine local",
                                  value=str(scheduler))])
    if scheduler is not None or engine == "dask":
        return DaskExecutor(scheduler, jobs)
    if engine not in (None, "local"):
        raise InputError([Problem("option --engine", "unknown engine", value=str(engine), allowed="local, dask")])
    return LocalExecutor(jobs)


def map_items(ex: Executor, func: Callable[[Any], Any], items: Sequence[Any]) -> list:
    """``[func(x) for x in items]``, each item a task of ``ex``, the results in the items' order."""
    out: list = [None] * len(items)

    def keep(i: int, result) -> None:
        out[i] = result

    ex.run(func, list(items), keep)
    return out


def progress_line(done: int, failed: int, total: int, elapsed_s: float, unsteady: int | None = None,
                  implausible: int | None = None) -> str:
    """done / failed / remaining and the time left at the rate so far; ``unsteady`` and ``implausible``
    (counted apart from ``failed``, as the study's summary line counts them): those that ran without a
    periodic steady state, and those that are no circulation."""
    rate = done / elapsed_s if elapsed_s > 0 and done else 0.0
    left = (total - done) / rate if rate else float("nan")
    eta = f"{left:.0f} s left" if left == left else "time left unknown"
    width = 30
    bar = "#" * int(width * done / max(total, 1))
    counts = f"{failed} failed" + (f", {unsteady} unsteady" if unsteady is not None else "") + (
        f", {implausible} no circulation" if implausible is not None else "")
    return f"\r[{bar:<{width}}] {done}/{total} done, {counts}, {total - done} remaining, {eta}"


def show(line: str, enabled: bool = True) -> None:
    if enabled:
        print(line, end="", file=sys.stderr, flush=True)
