"""Reading a TOML input file (scenarios, cohorts, sensitivity studies): one place that turns
every way of not being one into a clear InputError, before any of it is parsed."""

from __future__ import annotations

import tomllib
from pathlib import Path

from generator.errors import InputError, Problem
from generator.io import numbers

MAX_BYTES = 1_000_000


def read(path: Path | str, what: str, max_bytes: int = MAX_BYTES) -> tuple[str, dict]:
    """(text, parsed) of a TOML file; ``what`` names it in messages ("scenario", "cohort")."""
    path = Path(path)
    file = str(path)
    if path.exists() and not path.is_dir() and (not path.is_file() or path.stat().st_size > max_bytes):
        raise InputError([Problem(file, f"not a {what} file (a regular file of at most {max_bytes} bytes)")])
    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (Windows editors) is not content
        return text, tomllib.loads(text)
    except FileNotFoundError:
        raise InputError([Problem(file, f"no such {what} file")]) from None
    except IsADirectoryError:
        raise InputError([Problem(file, f"a folder, not a {what} file")]) from None
    except OSError as exc:
        raise InputError([Problem(file, f"cannot read the {what}: {exc.strerror or exc}")]) from None
    except UnicodeDecodeError:
        raise InputError([Problem(file, "not UTF-8 text")]) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError([Problem(file, f"not valid TOML: {exc}")]) from None
    except ValueError:  # tomllib's int() of a number of more digits than Python converts (4300)
        raise InputError([Problem(file, "not a number as people write them: an integer of more than "
                                  f"{numbers.MAX_DIGITS} digits")]) from None
