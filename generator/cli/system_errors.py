"""What the system refuses is not a bug: a closed or full standard output, and an ``OSError`` about a
path (README, "Exit codes"; docs/input-checks.md, "The system's refusals").

The rule at the command line's boundary (``cli.main``):

- standard output closed by its reader (``| head``, a ``BrokenPipeError`` writing it): the command stops
  quietly with ``Exit.OUTPUT_CLOSED`` (1), standard output redirected to ``os.devnull`` so that Python's
  last flush says nothing (https://docs.python.org/3/library/signal.html#note-on-sigpipe);
- any other ``OSError`` writing standard output (``> /dev/full``: no space, an I/O error): bad input, exit 2,
  "cannot write to standard output: <strerror>";
- an ``OSError`` whose errno says the file system refuses a path (``PATH_ERRNOS``: a name too long, not a
  folder, a loop of links, no permission, a read-only or full file system ...): bad input, exit 2, one line
  naming the path and the reason; without a path (a full disk while writing an open file) for
  ``SPACE_ERRNOS``: exit 2, "cannot write: <strerror>";
- every other ``OSError`` (a missing file, a bad file descriptor, an invalid argument ...) stays a bug, exit 3:
  those are what hemospice's own code gets wrong.
"""

from __future__ import annotations

import errno
import os

SPACE_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EIO})
PATH_ERRNOS = SPACE_ERRNOS | {errno.ENAMETOOLONG, errno.ENOTDIR, errno.EISDIR, errno.ELOOP, errno.EACCES,
                              errno.EPERM, errno.EROFS, errno.EMLINK, errno.ETXTBSY}


class StdoutFailed(Exception):
    """Writing standard output failed with ``error`` (never an OSError itself: no handler of the commands'
    own files takes it for one of theirs)."""

    def __init__(self, error: OSError):
        super().__init__(str(error))
        self.error = error


class GuardedStdout:
    """``stream`` (``sys.stdout``) whose ``write`` and ``flush`` raise ``StdoutFailed`` for an OSError."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise StdoutFailed(exc) from exc

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise StdoutFailed(exc) from exc

    def __getattr__(self, name: str):
        return getattr(self._stream, name)


def silence(stream) -> None:
    """Point ``stream``'s file descriptor at ``os.devnull``: what is left in its buffer goes nowhere."""
    try:
        fd = stream.fileno()
    except (OSError, ValueError, AttributeError):  # a captured or closed stream has none to redirect
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
    finally:
        os.close(devnull)


def stdout_message(error: OSError) -> str | None:
    """None for a closed standard output (a quiet stop); else the one line of a failed write."""
    if isinstance(error, BrokenPipeError):
        return None
    return f"cannot write to standard output: {error.strerror or error}"


def path_message(error: OSError) -> str | None:
    """The one line of an OSError that the system's refusal of a path explains (the module's rule); None
    when it is hemospice's own fault (a bug)."""
    if error.errno not in PATH_ERRNOS:
        return None
    reason = error.strerror or str(error)
    if error.filename is None:
        return f"cannot write: {reason}" if error.errno in SPACE_ERRNOS else None
    if error.filename2 is not None:
        return f"cannot use '{_name(error.filename)}' with '{_name(error.filename2)}': {reason}"
    return f"cannot use '{_name(error.filename)}': {reason}"


def _name(filename: object) -> str:
    return os.fsdecode(filename) if isinstance(filename, (str, bytes, os.PathLike)) else str(filename)
