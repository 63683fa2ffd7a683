"""Private work folders that a killed run cannot leave behind for good.

``private_folder(parent, prefix)`` makes a folder ``parent/<prefix>XXXX`` (``tempfile.mkdtemp``)
with an owner file inside, ``.hemospice-owner``: its first line ``OWNER_LINE``, then this host's
name and this process's id, written while this process holds an exclusive ``flock`` on it. The
lock lasts as long as the folder's block, and the kernel drops it when the process dies, however
it dies (``kill -9`` too). The block's end removes the folder, as ``TemporaryDirectory`` does.

A run killed with SIGKILL cannot remove its folder; the next ``private_folder`` in the same parent
with the same prefix removes it (``remove_abandoned``), but only a folder that is provably ours
and abandoned: a real folder (not a link) whose owner file is a plain file with our first line,
written on this host, by a process that is no longer alive (``os.kill(pid, 0)``), whose lock
nobody holds (``flock`` with ``LOCK_NB`` succeeds), and older than ``GRACE_S``. A folder of a run
that is still going (its lock held), of another host, without an owner file (a hand-made folder,
or one of a hemospice before this module) or with a foreign one is never touched.

POSIX only (``fcntl``, imported here only): where ``fcntl`` is missing nothing is ever removed.
"""

from __future__ import annotations

import os
import shutil
import socket
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from generator.errors import HemospiceError

OWNER_FILE = ".hemospice-owner"
OWNER_LINE = "hemospice private work folder; removed by the next run once its owner process is gone"
GRACE_S = 60.0  # an abandoned folder younger than this is left for a later run


@contextmanager
def private_folder(parent: Path | str | None = None, prefix: str = "hemospice-", what: str = "folder"):
    """A private folder in ``parent`` (None: the temporary directory), locked by this process while
    the block runs and removed after it; abandoned ones of earlier runs removed first."""
    parent = Path(parent if parent is not None else tempfile.gettempdir())
    try:
        parent.mkdir(parents=True, exist_ok=True)
        remove_abandoned(parent, prefix)
        folder = Path(tempfile.mkdtemp(prefix=prefix, dir=parent))
    except OSError as exc:
        raise HemospiceError(f"cannot write to the {what} {parent}: {exc.strerror or exc}") from None
    try:
        fd = _claim(folder)
    except OSError as exc:
        shutil.rmtree(folder, ignore_errors=True)
        raise HemospiceError(f"cannot write to the {what} {parent}: {exc.strerror or exc}") from None
    try:
        yield folder
    finally:
        shutil.rmtree(folder, ignore_errors=True)
        if fd is not None:
            os.close(fd)  # the lock ends with the folder gone


def _claim(folder: Path) -> int | None:
    """Lock the owner file, then write it: a complete owner file always has its lock taken."""
    try:
        import fcntl
    except ImportError:  # not POSIX: the folder works, nothing will ever sweep it
        return None
    fd = os.open(folder / OWNER_FILE, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0), 0o600)
    fcntl.flock(fd, fcntl.LOCK_EX)
    os.write(fd, f"{OWNER_LINE}\nhost {socket.gethostname()}\npid {os.getpid()}\n".encode())
    return fd


def remove_abandoned(parent: Path, prefix: str, grace_s: float | None = None) -> list[Path]:
    """Remove the folders ``parent/<prefix>*`` that are provably ours and abandoned (module
    docstring); returns them. Anything else, and anything that cannot be read, is left."""
    try:
        import fcntl
    except ImportError:
        return []
    grace_s = GRACE_S if grace_s is None else grace_s
    removed = []
    try:
        entries = [e for e in os.scandir(parent) if e.name.startswith(prefix)]
    except OSError:
        return []
    for entry in entries:
        try:
            if not entry.is_dir(follow_symlinks=False):
                continue
            owner = Path(entry.path) / OWNER_FILE
            fd = os.open(owner, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0))
        except OSError:
            continue
        try:
            if _abandoned(fd, grace_s, fcntl):
                shutil.rmtree(entry.path, ignore_errors=True)
                removed.append(Path(entry.path))
        except OSError:
            pass
        finally:
            os.close(fd)
    return removed


def _abandoned(fd: int, grace_s: float, fcntl) -> bool:
    import stat

    st = os.fstat(fd)
    if not stat.S_ISREG(st.st_mode) or st.st_size > 4096 or time.time() - st.st_mtime < grace_s:
        return False
    lines = os.read(fd, 4096).decode("utf-8", "replace").splitlines()
    if len(lines) < 3 or lines[0] != OWNER_LINE or lines[1] != f"host {socket.gethostname()}" \
            or not lines[2].startswith("pid ") or not lines[2][4:].isdigit():
        return False
    if _alive(int(lines[2][4:])):
        return False
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # held: its run is still going (a child of it, say)
    except OSError:
        return False
    return True


def _host_tag() -> str:
    import hashlib

    return hashlib.sha256(socket.gethostname().encode()).hexdigest()[:8]


def owner_tag() -> str:
    """``<pid>-<host>.``: what a temporary file's name says of its writer (``files.atomic_write_bytes``)."""
    return f"{os.getpid()}-{_host_tag()}."


def abandoned_tag(rest: str) -> bool:
    """Whether a name that goes on with ``owner_tag`` names a process of this host that is gone."""
    tag = rest.split(".", 1)[0]
    pid, _, host = tag.partition("-")
    return pid.isdigit() and host == _host_tag() and not _alive(int(pid))


def _alive(pid: int) -> bool:
    if pid <= 0:
        return True  # not a process of ours: never claim it is gone
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # alive, another user's
    return True
