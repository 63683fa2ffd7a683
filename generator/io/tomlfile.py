"""Reading a TOML input file (scenarios, cohorts, sensitivity studies): one place that turns
every way of not being one into a clear InputError, before any of it is parsed."""

from __future__ import annotations

import tomllib
from pathlib import Path

from generator.errors import InputError, Problem
from generator.io import reading

MAX_BYTES = 1_000_000


def read(path: Path | str, what: str, max_bytes: int = MAX_BYTES) -> tuple[str, dict]:
    """(text, parsed) of a TOML file; ``what`` names it in messages ("scenario", "cohort")."""
    path = Path(path)
    file = str(path)
    if path.exists() and not path.is_dir() and (not path.is_file() or path.stat().st_size > max_bytes):
        raise InputError([Problem(file, f"not a {what} file (a regular file of at most {max_bytes} bytes)")])
    try:
        text = reading.read_bytes(path, max_bytes).decode("utf-8-sig")  # a byte-order mark (Windows editors) is not content
        return text, tomllib.loads(text)
    except reading.NotReadable as exc:  # read only if a regular file: a FIFO swapped in is refused, not waited on
        raise InputError([Problem(file, _unreadable(exc.reason, what, max_bytes))]) from None
    except UnicodeDecodeError:
        raise InputError([Problem(file, "not UTF-8 text")]) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError([Problem(file, f"not valid TOML: {exc}")]) from None


def _unreadable(reason: str, what: str, max_bytes: int) -> str:
    if reason == "missing":
        return f"no such {what} file"
    if reason == "a folder":
        return f"a folder, not a {what} file"
    if reason.startswith(("not a regular file", "file larger", "a symbolic link")):
        return f"not a {what} file (a regular file of at most {max_bytes} bytes): {reason}"
    return f"cannot read the {what}: {reason}"
