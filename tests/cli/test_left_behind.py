"""SIGKILL leaves nothing for good: a killed command's local workers die with it, and the folders it
could not remove (its results folder's ``.run-*`` staging, its ``hemospice-*`` work folders in the
temporary directory) are removed by the next run; a live run's folders are not."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import ROOT
from generator.io import scratch
from simulators import require_ngspice

pytestmark = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads processes from /proc (Linux)")

COHORT = """name = "kill test"
model = "paper"
subjects = 40
seed = 7
chunk_subjects = 2
[[parameter]]
path = "heart_rate_hz"
distribution = "uniform"
low = 1.0
high = 1.4
source = "assumed, for a test"
"""


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry))
    return out


def _running(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"  # a zombie has ended (nobody may reap it in a container)


def _wait_for(condition, timeout_s: float, proc=None, step_s: float = 0.02):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline and (proc is None or proc.poll() is None):
        found = condition()
        if found:
            return found
        time.sleep(step_s)
    return None


def _cli(*args, tmp):
    env = dict(os.environ, TMPDIR=str(tmp), PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "generator", *map(str, args)], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


@pytest.mark.simulator
def test_killed_cohort_workers_die_with_it(tmp_path):
    require_ngspice()
    (tmp_path / "c.toml").write_text(COHORT)
    proc = _cli("cohort", tmp_path / "c.toml", "--jobs", "2", "--no-figures", "--results", tmp_path / "out",
                tmp=tmp_path)
    workers = _wait_for(lambda: [c for c in _children(proc.pid) if _children(c)] and _children(proc.pid), 60, proc)
    assert workers and len(workers) >= 2, f"no worker ran ngspice before the cohort ended: {proc.stderr.read()}"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    grandchildren = [g for w in workers for g in _children(w)]  # the workers' ngspice runs
    gone = _wait_for(lambda: not any(_running(p) for p in workers + grandchildren), 5)
    left = [p for p in workers + grandchildren if _running(p)]
    for p in left:  # this test's own processes: never leave them running
        os.kill(p, signal.SIGKILL)
    assert gone and not left, f"still running 5 s after the cohort was killed: {left}"


def _claimed(folder: Path) -> bool:
    """Whether a private folder's owner file is whole: its three lines (first line, host, pid) written."""
    try:
        return len((folder / scratch.OWNER_FILE).read_text().splitlines()) >= 3
    except OSError:
        return False


@pytest.mark.simulator
def test_the_next_run_removes_what_a_killed_simulate_left(tmp_path):
    require_ngspice()
    tmp, out = tmp_path / "tmp", tmp_path / "results"
    tmp.mkdir()
    # killed while ngspice runs: its work folder stays in the temporary directory
    proc = _cli("simulate", "--results", out, tmp=tmp)
    assert _wait_for(lambda: any(_children(c) for c in _children(proc.pid)) or
                     [c for c in _children(proc.pid) if "ngspice" in Path(f"/proc/{c}/cmdline").read_text()], 60, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    work = [p for p in tmp.iterdir() if p.name.startswith("hemospice-")]
    assert work and all((p / scratch.OWNER_FILE).is_file() for p in work)
    # killed while it saves: its staging folder stays in the results folder. Killed once its owner file is written
    # (scratch._claim: mkdtemp, then the owner file): a folder killed before that has no owner file, which by design
    # (generator/io/scratch.py) no run ever removes; seen at the 5 ms poll, the kill fell in that window once
    proc = _cli("simulate", "--results", out, tmp=tmp)
    staged = _wait_for(lambda: [p for p in out.glob(".run-*") if _claimed(p)] if out.is_dir() else None, 120, proc, 0.005)
    assert staged, f"simulate ended before its staging folder was seen: {proc.stderr.read()}"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert all(p.is_dir() for p in staged)
    # a live run's folders, and a folder of that name that is not ours
    with scratch.private_folder(out, ".run-") as live_stage, scratch.private_folder(tmp, "hemospice-") as live_work:
        (out / ".run-not-ours").mkdir()
        for f in work + staged + [live_stage, live_work]:
            t = time.time() - 3600  # beyond the grace period
            if (f / scratch.OWNER_FILE).exists():
                os.utime(f / scratch.OWNER_FILE, (t, t))
        proc = _cli("simulate", "--no-figures", "--results", out, tmp=tmp)
        assert proc.wait(timeout=300) == 0, proc.stderr.read()
        assert not [p for p in work + staged if p.exists()]  # the killed runs' folders: gone
        assert live_stage.is_dir() and live_work.is_dir() and (out / ".run-not-ours").is_dir()
    assert (out / "summary.json").is_file()


def test_a_child_started_with_the_parent_death_signal_dies_with_its_parent(tmp_path):
    """The mechanism behind ngspice's and the report's Dask processes (engines.parent_death_signal)."""
    from generator.run import engines

    if engines.parent_death_signal(signal.SIGTERM) is None:
        pytest.skip("Linux only")
    parent = subprocess.Popen([sys.executable, "-c",
                               "import signal, subprocess, sys, time\n"
                               "from generator.run.engines import parent_death_signal\n"
                               "c = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(600)'],"
                               " preexec_fn=parent_death_signal(signal.SIGTERM))\n"
                               "print(c.pid, flush=True)\ntime.sleep(600)\n"],
                              cwd=ROOT, env=dict(os.environ, PYTHONPATH=str(ROOT)), stdout=subprocess.PIPE, text=True)
    child = int(parent.stdout.readline())
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    gone = _wait_for(lambda: not _running(child), 5)
    if not gone:
        os.kill(child, signal.SIGKILL)
    assert gone
