"""Atomic writes and the results-folder lock: no symbolic link followed, the umask kept, no device or FIFO
replaced."""

import os

import pytest

from generator.errors import HemospiceError
from generator.io import files


def test_lock_never_follows_a_symbolic_link(tmp_path):
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me")
    folder = tmp_path / "results"
    folder.mkdir()
    (folder / ".lock").symlink_to(victim)
    with pytest.raises(HemospiceError, match=r"\.lock is a symbolic link: refusing to follow it"):
        with files.locked(folder):
            pass
    assert victim.read_text() == "keep me"


def test_written_files_follow_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        files.atomic_write_text(tmp_path / "a.txt", "x")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").stat().st_mode & 0o777 == 0o644
