"""Outputs never over inputs: where a command may write, checked before it does any work.

A command refuses (``HemospiceError``, exit 2, nothing written) to write a file or a results
folder over

1. an input of the run: a file the model reads (every data file of the loaded model, the files of
   its periodic-state folder), or the scenario, cohort or study file given; compared by device and
   inode, so another spelling, a symbolic or a hard link is caught too;
2. one of the repository's own files: an existing path inside the source checkout's folders
   ``SOURCE_FOLDERS`` (``generator/``, ``data/``, ``models/`` ...), or, installed, inside the
   package's folder. ``netlists/``, ``docs/`` and ``results/`` are not among them: they hold what
   the commands write (``make netlists``, ``make validation``), guarded by 3;
3. a file that is not an output of its kind: an existing file is written over only when its first
   line starts as the command's own output does (a netlist: ``* hemospice``; the element table:
   its header; a report: its title); an existing folder only when it is empty, or a hemospice
   results folder: it holds ``.lock`` (every results set is published under that lock), or only
   names that hemospice writes into results folders.

``overwrite=True`` (the commands' ``--overwrite``) is the request in so many words: it lifts 1-3;
a device, a FIFO or a link is still never replaced (``files.atomic_write_bytes``).

4. ``check_not_read_by_pattern``: never, ``--overwrite`` or not, a file into a folder whose files the
   model reads by their presence (``data.read_by_pattern``: a data folder's ``periodic_state/``, an
   overlay), when its name matches what is read there, nor a results folder that is such a folder. Rule 1
   guards the inputs that exist; a new file there would become an input of every later run (its
   ``*.csv`` read as a stored state: every command on the data folder refused it), which no request to
   write over something can mean; a file of another name (``x.cir``) is not read and not refused.
``check_writable`` makes sure a folder can be written before a long run, and leaves nothing.
Paths named here only: nothing in this module reads a model.
"""

from __future__ import annotations

import fnmatch
import os
import tempfile
from pathlib import Path
from typing import Iterable, Mapping

from generator import resources
from generator.errors import HemospiceError

SOURCE_FOLDERS = ("generator", "data", "models", "scenarios", "cohorts", "tests", "scripts", "examples")
NETLIST_MARK = "* hemospice"
ASK = "give another path, or --overwrite to write over it all the same"


def _identity(path: Path) -> tuple[int, int] | None:
    try:
        st = os.stat(path)
    except (OSError, ValueError):
        return None
    return st.st_dev, st.st_ino


def input_files(paths: Iterable[Path | str]) -> dict[tuple[int, int], str]:
    """Device and inode of each input (a folder: of each file in it) -> its path as given."""
    out: dict[tuple[int, int], str] = {}
    for p in paths:
        p = Path(p)
        for f in (sorted(p.iterdir()) if p.is_dir() else [p]):
            ident = _identity(f)
            if ident is not None:
                out[ident] = str(f)
    return out


def repository_part(path: Path) -> str | None:
    """The repository folder (``data/``) that ``path`` lies in, when it is one of hemospice's own
    (rule 2 of the module docstring); else None."""
    try:
        real = Path(path).resolve()
    except (OSError, RuntimeError):
        return None
    if resources.CHECKOUT is not None:
        try:
            top = real.relative_to(resources.CHECKOUT.resolve()).parts
        except ValueError:
            return None
        return f"{top[0]}/" if len(top) > 1 and top[0] in SOURCE_FOLDERS else None
    try:
        real.relative_to(resources.PACKAGE_DIR)
    except ValueError:
        return None
    return "the installed package"


def _over_input_or_source(path: Path, reads: dict[tuple[int, int], str]) -> str | None:
    ident = _identity(path)
    if ident is not None and ident in reads:
        return f"it is an input of this run ({reads[ident]})"
    part = repository_part(path)
    if part is not None and path.exists():
        return f"it is one of hemospice's own files ({part})"
    return None


def check_file(path: Path | str, mark: str, kind: str, reads: Iterable[Path | str] = (),
               overwrite: bool = False) -> None:
    """Refuse to write the file ``path`` over an input, a repository file, or an existing file whose
    first line does not start with ``mark`` (not a ``kind`` hemospice wrote)."""
    path = Path(path)
    if overwrite or not (path.exists() or path.is_symlink()):
        return
    why = _over_input_or_source(path, input_files(reads))
    if why is None and path.is_file() and not _first_line(path).startswith(mark):
        why = f"it exists and is not {kind} hemospice wrote (its first line does not start with {mark!r})"
    if why is not None:
        raise HemospiceError(f"refusing to write {path}: {why}; {ASK}")


def _same_place(a: Path, b: Path) -> bool:
    try:
        return a.resolve() == b.resolve() or (a.exists() and b.exists() and os.path.samefile(a, b))
    except (OSError, RuntimeError, ValueError):
        return False


def check_not_read_by_pattern(out: Path | str, folders: Mapping[Path, tuple[str, str]],
                              results_folder: bool = False) -> None:
    """Refuse (rule 4, ``--overwrite`` or not) to write the file ``out`` into one of ``folders`` (folder ->
    (the pattern of the names read there, what the folder is)) when its name matches, or the results
    folder ``out`` (``results_folder``) when it is one of them."""
    out = Path(out)
    place = out if results_folder else out.parent
    for folder, (pattern, what) in folders.items():
        if _same_place(place, Path(folder)) and (results_folder or fnmatch.fnmatchcase(out.name, pattern)):
            raise HemospiceError(f"refusing to write {'into ' if results_folder else ''}{out}: {folder} is {what}; "
                                 f"a file written there ({pattern}) would become an input of every later run on the "
                                 "data folder (--overwrite does not lift this); give another path")


def _first_line(path: Path) -> str:
    try:
        with open(path, "rb") as fh:
            return fh.readline(4096).decode("utf-8", "replace")
    except OSError:
        return ""


def check_folder(folder: Path | str, names: Iterable[str], reads: Iterable[Path | str] = (),
                 overwrite: bool = False) -> None:
    """Refuse to write a results set into ``folder`` over an input or a repository folder, or into
    an existing folder that is not empty and not a hemospice results folder (``names``: every name
    hemospice writes into results folders)."""
    folder = Path(folder)
    if (folder.exists() or folder.is_symlink()) and not folder.is_dir():  # --overwrite does not make it one
        raise HemospiceError(f"cannot write to the results folder {folder}: it exists and is not a folder")
    if overwrite or not folder.exists():
        return
    inputs = input_files(reads)
    why = _over_input_or_source(folder, inputs)
    held = sorted(str(f) for f in folder.iterdir() if _identity(f) in inputs)
    if why is None and held:
        why = f"it holds an input of this run ({', '.join(held)})"
    known = set(names)
    foreign = sorted(f.name for f in folder.iterdir() if f.name not in known and not _ours_hidden(f.name))
    if why is None and foreign and not (folder / ".lock").is_file():
        shown = ", ".join(foreign[:5]) + (f" and {len(foreign) - 5} more" if len(foreign) > 5 else "")
        why = f"it is not empty and not a hemospice results folder (it holds {shown})"
    if why is not None:
        raise HemospiceError(f"refusing to write into {folder}: {why}; {ASK}")


def _ours_hidden(name: str) -> bool:
    """The hidden names hemospice leaves in a results folder: its lock, staging folders, temporary files,
    the writability probe of a run killed within ``check_writable``."""
    return name == ".lock" or name.startswith((".run-", ".probe-")) or (name.startswith(".") and name.endswith(".tmp"))


def check_writable(folder: Path | str, what: str = "results folder") -> None:
    """Make sure ``folder`` can be written (made, a file created in it) before a long run; the
    folders made for the probe and the probe file are removed again."""
    folder = Path(folder)
    made = [d for d in (*reversed(folder.parents), folder) if not d.exists()]
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".probe-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise HemospiceError(f"cannot write to the {what} {folder}: {exc.strerror or exc} "
                             "(checked before anything ran)") from None
    finally:
        for d in reversed(made):
            try:
                d.rmdir()
            except OSError:
                pass
