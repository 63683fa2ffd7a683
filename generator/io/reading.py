"""Reading an input file safely: the one way every file the tool reads (data tables, TOML files,
results folders) is opened.

A file is read only if it is a **regular file** of at most a stated size:
- its kind is judged by ``os.stat`` before it is opened, so a FIFO, a device (``/dev/zero``), a
  folder or a socket is refused without being opened (opening a FIFO waits for a writer for ever);
- it is then opened with ``O_NONBLOCK`` (a FIFO swapped in between opens at once instead of
  waiting) and judged again by ``fstat`` of what was opened, which must be the file first judged;
- it is read up to its cap and one byte more: a file that grows past its cap is refused, never
  read whole.
**Symbolic links** are followed only to a regular file (a link to a data file is a fair way to
share one; a link to a device, a FIFO, a folder or nothing is refused like its target).

JSON documents (``load_json``) are refused beyond ``MAX_JSON_DEPTH`` levels of nesting before they
are parsed (Python's parser recurses once a level and crashed with RecursionError), and a
non-finite number (``NaN``, ``Infinity``, ``1e999``) is refused with its key path.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from pathlib import Path

from generator.errors import HemospiceError

MAX_JSON_DEPTH = 32  # summary.json nests 4 deep (model changes inside a table); 32 leaves room, not a crash


class NotReadable(HemospiceError):
    """A file that is missing or no regular file within its cap; ``reason`` says which, without the path."""

    def __init__(self, path: Path | str, reason: str):
        self.path, self.reason = str(path), reason
        super().__init__(f"cannot read {path}: {reason}")

    def __reduce__(self):
        return (NotReadable, (self.path, self.reason))


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "not a regular file (a FIFO, a named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "not a regular file (a device)"
    if stat.S_ISSOCK(mode):
        return "not a regular file (a socket)"
    return "not a regular file"


def _missing(path: Path) -> str:
    return "a symbolic link to nothing" if os.path.islink(path) else "missing"


def read_bytes(path: Path | str, max_bytes: int) -> bytes:
    """The content of ``path`` if it is a regular file (or a link to one) of at most ``max_bytes``
    bytes; otherwise ``NotReadable`` saying why (missing, a folder, a FIFO, a device, too large)."""
    return b"".join(chunks(path, max_bytes))


def chunks(path: Path | str, max_bytes: int, size: int = 1 << 20):
    """``read_bytes`` a piece at a time (a hash of a large file without holding it whole)."""
    path = Path(path)
    try:
        before = os.stat(path)
    except FileNotFoundError:
        raise NotReadable(path, _missing(path)) from None
    except OSError as exc:
        raise NotReadable(path, exc.strerror or str(exc)) from None
    if not stat.S_ISREG(before.st_mode):
        raise NotReadable(path, _kind(before.st_mode))
    if before.st_size > max_bytes:
        raise NotReadable(path, f"file larger than {max_bytes} bytes")
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        raise NotReadable(path, _missing(path)) from None
    except OSError as exc:
        raise NotReadable(path, exc.strerror or str(exc)) from None
    try:
        now = os.fstat(fd)
        if not stat.S_ISREG(now.st_mode) or (now.st_dev, now.st_ino) != (before.st_dev, before.st_ino):
            raise NotReadable(path, _kind(now.st_mode) if not stat.S_ISREG(now.st_mode)
                              else "replaced by another file while it was opened")
        total = 0
        while True:
            try:
                chunk = os.read(fd, min(size, max_bytes + 1 - total))
            except OSError as exc:
                raise NotReadable(path, exc.strerror or str(exc)) from None
            if not chunk:
                return
            total += len(chunk)
            if total > max_bytes:  # it grew while it was read
                raise NotReadable(path, f"file larger than {max_bytes} bytes")
            yield chunk
    finally:
        os.close(fd)


def read_text(path: Path | str, max_bytes: int, encoding: str = "utf-8") -> str:
    """``read_bytes`` decoded; text that is not ``encoding`` is ``NotReadable`` too."""
    data = read_bytes(path, max_bytes)
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as exc:
        raise NotReadable(path, f"not UTF-8 text (byte {exc.start})") from None


_STRING = re.compile(r'"(?:[^"\\]|\\.)*"', re.DOTALL)


def json_depth(text: str) -> int:
    """The deepest nesting of arrays and objects in a JSON text (brackets inside strings not counted);
    linear in the text, with no recursion."""
    depth = deepest = 0
    for bracket in re.findall(r"[\[\]{}]", _STRING.sub("", text)):
        depth += 1 if bracket in "[{" else -1
        deepest = max(deepest, depth)
    return deepest


def load_json(text: str, file: str, max_depth: int = MAX_JSON_DEPTH):
    """Parse a JSON document: nesting beyond ``max_depth`` and non-finite numbers refused by name."""
    if json_depth(text) > max_depth:
        raise HemospiceError(f"{file} is nested deeper than {max_depth} levels (MAX_JSON_DEPTH in "
                             "generator/io/reading.py): not a file hemospice wrote")
    try:
        value = json.loads(text)
    except RecursionError:  # the count above is the guard; this only if the parser's own limit is lower
        raise HemospiceError(f"{file} is nested deeper than the JSON parser can read") from None
    except ValueError as exc:
        raise HemospiceError(f"{file} is not valid JSON ({exc})") from None
    bad = next(non_finite(value), None)
    if bad is not None:
        key, number = bad
        raise HemospiceError(f"{file}: '{key}' is not a finite number (value '{number}'): "
                             "not a value hemospice writes")
    return value


def non_finite(node, prefix: str = ""):
    """(key path, value) of every NaN or infinite number in a parsed JSON value."""
    if isinstance(node, dict):
        for key, value in node.items():
            yield from non_finite(value, f"{prefix}.{key}" if prefix else str(key))
    elif isinstance(node, list):
        for i, value in enumerate(node):
            yield from non_finite(value, f"{prefix}.{i}" if prefix else str(i))
    elif isinstance(node, float) and not math.isfinite(node):
        yield prefix, node
