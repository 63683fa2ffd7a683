"""Atomic file output (a file is either the old one or the complete new one), the one number
format of generated files, and the exclusive lock of a results folder."""

from __future__ import annotations

import os
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from generator.errors import HemospiceError
from generator.io import scratch
from generator.io.scratch import OWNER_FILE

STAGING_PREFIX = ".run-"


def atomic_write_bytes(path: Path | str, data: bytes) -> None:
    """Write ``data`` to a temporary file beside ``path``, then rename it into place."""
    path = Path(path)
    if path.is_symlink() or (path.exists() and not path.is_file()):
        # a device, a FIFO, a folder or a link there: writing would replace it (as root, /dev/null)
        raise HemospiceError(f"cannot write {path}: it exists and is not a plain file")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_abandoned_temporaries(path.parent)
        fd, tmp = tempfile.mkstemp(prefix=_temporary_prefix(path) + scratch.owner_tag(), suffix=".tmp", dir=path.parent)
    except OSError as exc:
        raise HemospiceError(f"cannot write {path}: {exc.strerror or exc}") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o666 & ~_umask())  # mkstemp makes 0600; a written file follows the umask
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise HemospiceError(f"cannot write {path}: {exc.strerror or exc}") from None
        raise


def _temporary_prefix(path: Path) -> str:
    return f".{path.name}."


_SWEPT: set[str] = set()  # folders whose abandoned temporary files this process has looked for


def remove_abandoned_temporaries(folder: Path) -> list[Path]:
    """The temporary files that writers killed between writing and renaming left in ``folder``
    (``.NAME.<pid>-<host>.XXXX.tmp``: this host, that process gone, older than ``scratch.GRACE_S``),
    removed, once a process and folder; returns them. Temporary files without our tag (of a
    hemospice before it), of a live process or of another host are left."""
    key = os.path.abspath(folder)
    if key in _SWEPT:
        return []
    _SWEPT.add(key)
    removed = []
    try:
        entries = [e for e in os.scandir(folder) if e.name.startswith(".") and e.name.endswith(".tmp")]
    except OSError:
        return []
    for e in entries:
        tag = e.name[:-len(".tmp")].rsplit(".", 2)  # [".NAME", "<pid>-<host>", "XXXX"]
        try:
            if len(tag) == 3 and e.is_file(follow_symlinks=False) and scratch.abandoned_tag(tag[1]) \
                    and time.time() - e.stat(follow_symlinks=False).st_mtime >= scratch.GRACE_S:
                os.unlink(e.path)
                removed.append(Path(e.path))
        except OSError:
            pass
    return removed


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def atomic_write_text(path: Path | str, text: str) -> None:
    atomic_write_bytes(path, text.encode("utf-8"))


def number(x: float) -> str:
    """The one number format of every generated file: 10 significant digits, no locale."""
    return f"{x:.10g}"


@contextmanager
def locked(folder: Path):
    """An exclusive advisory lock on ``folder/.lock`` while the block runs (POSIX ``flock``;
    ``fcntl`` is imported here only, so the package imports on any OS)."""
    import errno
    import fcntl

    folder.mkdir(parents=True, exist_ok=True)
    path = folder / ".lock"
    try:  # never truncate, never follow a symbolic link planted there
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o644)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise HemospiceError(f"{path} is a symbolic link: refusing to follow it (remove it)") from None
        raise HemospiceError(f"cannot lock {path}: {exc.strerror or exc}") from None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


@contextmanager
def staging(folder: Path | str, what: str = "folder"):
    """A private staging folder inside ``folder`` (``.run-*``), removed when the block ends; one
    that a killed run left there is removed by the next (``scratch.private_folder``)."""
    with scratch.private_folder(folder, STAGING_PREFIX, what) as stage:
        yield stage


def staged_files(stage: Path) -> list[Path]:
    """The files a staging folder holds for publishing (its owner file is not one)."""
    return sorted(f for f in Path(stage).iterdir() if f.is_file() and f.name != OWNER_FILE)


def move_in(stage: Path, folder: Path, stale: frozenset[str] = frozenset(), last: str | None = None) -> None:
    """Rename every file of ``stage`` into ``folder`` as one unit, under the folder's lock: every
    target is checked before anything moves; files named in ``stale`` that the stage does not hold
    are removed (an earlier set's leftovers); ``last`` is moved last."""
    folder = Path(folder)
    with locked(folder):
        new = [f.name for f in staged_files(stage)]
        for name in new:
            target = folder / name
            if target.is_symlink() or (target.exists() and not target.is_file()):
                raise HemospiceError(f"cannot publish into {folder}: {target} is not a plain file")
        for name in sorted(stale - set(new)):
            if (folder / name).is_file():
                (folder / name).unlink()
        for name in sorted(new, key=lambda n: n == last):
            os.replace(stage / name, folder / name)


def publish(folder: Path | str, files: dict[str, bytes], stale: frozenset[str] = frozenset()) -> None:
    """Write a set of files into ``folder`` as one unit (``staging``, then ``move_in``): a failure
    before the renames changes nothing; files named in ``stale`` that the set lacks are removed."""
    with staging(folder) as stage:
        for name, data in files.items():
            atomic_write_bytes(stage / name, data)
        move_in(stage, Path(folder), stale=stale)
