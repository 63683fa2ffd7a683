"""Reading a TOML input file (scenarios, cohorts, sensitivity studies): one place that turns
every way of not being one into a clear InputError, before any of it is parsed."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

from generator.errors import InputError, Problem
from generator.io import numbers, reading
from generator.io.ranges import count_range

MAX_BYTES = 1_000_000
# Arrays and inline tables inside one another: tomllib parses them by recursion (5 000 levels raised
# RecursionError); no input of ours needs more than 3 or 4. Checked on the text before it is parsed.
MAX_NESTING = 32
NESTING_LIMIT = "MAX_NESTING in generator/io/tomlfile.py"
# what the nesting scan sees: strings (their brackets are text) and comments are skipped whole
_TOKEN = re.compile(r'"""(?:[^\\]|\\.)*?"""|\'\'\'.*?\'\'\'|"(?:[^"\\\n]|\\.)*"|\'[^\'\n]*\'|#[^\n]*|[\[\]{}]|["\']',
                    re.S)


def nesting(text: str) -> tuple[int, int]:
    """(deepest nesting of [ ] and { } outside strings and comments, its line): one linear scan. A table
    header [a] or [[a]] counts as its brackets; an unterminated string ends the scan (tomllib says where)."""
    depth = deepest = where = 0
    for m in _TOKEN.finditer(text):
        token = m.group()
        if token in "[{":
            depth += 1
            if depth > deepest:
                deepest, where = depth, m.start()
        elif token in "]}":
            depth = max(depth - 1, 0)
        elif token in "\"'":
            break
    return deepest, text.count("\n", 0, where) + 1


def read(path: Path | str, what: str, max_bytes: int = MAX_BYTES) -> tuple[str, dict]:
    """(text, parsed) of a TOML file; ``what`` names it in messages ("scenario", "cohort")."""
    path = Path(path)
    file = str(path)
    if path.exists() and not path.is_dir() and (not path.is_file() or path.stat().st_size > max_bytes):
        raise InputError([Problem(file, f"not a {what} file (a regular file of at most {max_bytes} bytes)")])
    try:
        text = reading.read_bytes(path, max_bytes).decode("utf-8-sig")  # a byte-order mark (Windows editors) is not content
        depth, line = nesting(text)
        if depth > MAX_NESTING:
            raise InputError([Problem(file, "nested too deeply: arrays and inline tables inside one another",
                                      value=str(depth), line=line,
                                      allowed=f"{count_range(1, MAX_NESTING).text()} levels ({NESTING_LIMIT})")])
        return text, tomllib.loads(text)
    except reading.NotReadable as exc:  # read only if a regular file: a FIFO swapped in is refused, not waited on
        raise InputError([Problem(file, _unreadable(exc.reason, what, max_bytes))]) from None
    except UnicodeDecodeError:
        raise InputError([Problem(file, "not UTF-8 text")]) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError([Problem(file, f"not valid TOML: {exc}")]) from None
    except ValueError:  # tomllib's int() of a number of more digits than Python converts (4300)
        raise InputError([Problem(file, "not a number as people write them: an integer of more than "
                                  f"{numbers.MAX_DIGITS} digits")]) from None
    except RecursionError:  # a nesting the scan above did not see
        raise InputError([Problem(file, f"nested too deeply to be read as a {what}",
                                  allowed=f"{count_range(1, MAX_NESTING).text()} levels ({NESTING_LIMIT})")]) from None


def _unreadable(reason: str, what: str, max_bytes: int) -> str:
    if reason == "missing":
        return f"no such {what} file"
    if reason == "a folder":
        return f"a folder, not a {what} file"
    if reason.startswith(("not a regular file", "file larger", "a symbolic link")):
        return f"not a {what} file (a regular file of at most {max_bytes} bytes): {reason}"
    return f"cannot read the {what}: {reason}"
