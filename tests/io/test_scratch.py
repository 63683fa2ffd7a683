"""Private work folders (generator/io/scratch.py): one that a killed run left is removed by the next
run; a live run's folder, a hand-made one, a link or a foreign owner file never are."""

import os
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT
from generator.io import scratch

HOLD = ("import sys, time\nfrom generator.io.scratch import private_folder\n"
        "with private_folder(sys.argv[1], sys.argv[2]) as f:\n    print(f, flush=True)\n    time.sleep(600)\n")


def _held(parent, prefix=".run-"):
    """A process that holds a private folder; returns (process, folder)."""
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(parent), prefix], cwd=ROOT, stdout=subprocess.PIPE,
                            text=True, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    return proc, proc.stdout.readline().strip()


def _age(folder, seconds=3600):
    t = time.time() - seconds
    os.utime(os.path.join(folder, scratch.OWNER_FILE), (t, t))


def test_a_killed_runs_folder_is_removed_and_a_live_ones_kept(tmp_path):
    killed, left = _held(tmp_path)
    live, kept = _held(tmp_path)
    try:
        killed.send_signal(signal.SIGKILL)
        killed.wait()
        assert os.path.isdir(left)  # SIGKILL: nothing could clean up
        _age(left)
        _age(kept)
        with scratch.private_folder(tmp_path, ".run-") as mine:
            assert not os.path.exists(left)  # provably ours and abandoned: gone
            assert os.path.isdir(kept) and live.poll() is None  # its owner alive, its lock held: kept
            assert (mine / scratch.OWNER_FILE).read_text().startswith(scratch.OWNER_LINE)
        assert not mine.exists()
    finally:
        live.kill()
        live.wait()


def test_only_provably_abandoned_folders_are_removed(tmp_path):
    killed, young = _held(tmp_path)
    killed.send_signal(signal.SIGKILL)
    killed.wait()  # abandoned, but within the grace period
    hand = tmp_path / ".run-mine"  # a folder of the same name, without an owner file
    hand.mkdir()
    (hand / "notes.txt").write_text("keep")
    foreign = tmp_path / ".run-foreign"  # an owner file that is not ours
    foreign.mkdir()
    (foreign / scratch.OWNER_FILE).write_text("someone else's\nhost x\npid 999999\n")
    other_host = tmp_path / ".run-elsewhere"  # ours, but of another host: its pid means nothing here
    other_host.mkdir()
    (other_host / scratch.OWNER_FILE).write_text(f"{scratch.OWNER_LINE}\nhost not-{os.uname().nodename}\npid 999999\n")
    target = tmp_path / "elsewhere"
    target.mkdir()
    (target / scratch.OWNER_FILE).write_text(f"{scratch.OWNER_LINE}\nhost {os.uname().nodename}\npid 999999\n")
    (tmp_path / ".run-link").symlink_to(target)  # a link to an abandoned-looking folder
    for f in (foreign, other_host, target):
        _age(f)
    assert scratch.remove_abandoned(tmp_path, ".run-") == []
    assert all(p.exists() for p in (hand / "notes.txt", foreign, other_host, target, tmp_path / ".run-link"))
    assert os.path.isdir(young)
    assert scratch.remove_abandoned(tmp_path, ".run-", grace_s=0) == [tmp_path / os.path.basename(young)]


def test_the_owner_is_this_host_and_process_while_the_block_runs(tmp_path):
    with scratch.private_folder(tmp_path, "hemospice-") as f:
        lines = (f / scratch.OWNER_FILE).read_text().splitlines()
        assert lines == [scratch.OWNER_LINE, f"host {os.uname().nodename}", f"pid {os.getpid()}"]
        _age(f)
        assert scratch.remove_abandoned(tmp_path, "hemospice-", grace_s=0) == []  # our own, alive
    assert list(tmp_path.iterdir()) == []


def test_a_folder_that_cannot_be_made_is_our_error(tmp_path):
    (tmp_path / "file").write_text("x")
    from generator.errors import HemospiceError

    with pytest.raises(HemospiceError, match=r"cannot write to the temporary directory .*file/sub"):
        with scratch.private_folder(tmp_path / "file" / "sub", what="temporary directory"):
            pass


def test_a_killed_writers_temporary_file_is_removed_by_the_next_write(tmp_path):
    from generator.io import files

    gone = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead = int(gone.stdout)
    host = scratch.owner_tag().split("-", 1)[1]
    left = tmp_path / f".deck.cir.{dead}-{host}abcd1234.tmp"  # a write killed between mkstemp and rename
    live = tmp_path / f".deck.cir.{scratch.owner_tag()}efgh5678.tmp"  # this process's: alive
    other = tmp_path / f".deck.cir.{dead}-00000000.abcd1234.tmp"  # another host's
    old = tmp_path / ".deck.cir.k2j3h4g5.tmp"  # untagged: not provably ours
    young = tmp_path / f".deck.cir.{dead}-{host}young123.tmp"
    for f in (left, live, other, old, young):
        f.write_text("half")
    for f in (left, live, other, old):
        t = time.time() - 3600
        os.utime(f, (t, t))
    files.atomic_write_text(tmp_path / "deck.cir", "* hemospice\n")
    assert not left.exists()
    assert all(f.exists() for f in (live, other, old, young))
    assert (tmp_path / "deck.cir").read_text() == "* hemospice\n"
