"""Reading a results folder back (``summarise``, ``plot``): the set is verified against its
MANIFEST.txt before anything of it is used, and the manifest is never rewritten over files the
reader did not write.

- ``verify``: every file the manifest lists must be there, a regular file (``generator.io.reading``:
  no FIFO, device, folder or socket is opened; a link only to a regular file) within its cap
  (``MAX_BYTES``, ``set_format.MAX_READ_BYTES``, which ``Solution.save`` keeps too: summary.json 5 MB,
  waveforms.csv 200 MB, provenance.json 5 MB, any other 1 GB), with the SHA-256 the manifest gives;
  ``summary.json``, ``waveforms.csv`` and ``deck.cir`` (``REQUIRED``) must be listed; the manifest's head
  must be the one the run wrote for summary.json and provenance.json (``check_head``).
  Its answer holds the bytes of the two files it checked that are parsed: the caller parses those,
  not the file read a second time.
- ``ResultsSet.summary``: summary.json parsed with at most ``reading.MAX_JSON_DEPTH`` levels of
  nesting and no NaN or infinite number (each named by its key path).
- ``add_figures``: the figures ``plot`` draws are published with a manifest that lists them beside the
  other files by the hashes ``verify`` found (the folder verified again just before): a file changed
  after the run is never vouched for.
"""

from __future__ import annotations

import hashlib
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from generator.errors import HemospiceError
from generator.io import reading
from generator.io.files import move_in, staged_files, staging
from generator.results import sites
from generator.results.waveforms import Waveforms
from generator.model import provenance, variants
from generator.simulation import set_format
from generator.simulation.publish import DIODE_LIBRARY
from generator.simulation.solution import MANIFEST, PROVENANCE, RESULT_FILES

FILE_LIST = "files (SHA-256):\n"
REQUIRED = ("summary.json", "waveforms.csv", "deck.cir")
MAX_MANIFEST_BYTES = 64_000
# the caps the writer keeps too (Solution.save refuses a larger file before writing): one constant for both
MAX_BYTES = set_format.MAX_READ_BYTES
PARSED = frozenset(MAX_BYTES)
MAX_OTHER_BYTES = set_format.MAX_OTHER_READ_BYTES
AGAIN = "run 'hemospice simulate' again"


@dataclass(frozen=True)
class Manifest:
    path: Path
    head: str  # the lines before the file list, kept as the run wrote them
    listed: dict[str, str]  # file name -> SHA-256

    def text(self, listed: dict[str, str]) -> str:
        return self.head + FILE_LIST + "".join(f"{listed[n]}  {n}\n" for n in sorted(listed))


def read_manifest(folder: Path) -> Manifest:
    """The manifest of a results folder: a file list of known names, each with a SHA-256."""
    path = folder / MANIFEST
    try:
        text = reading.read_text(path, MAX_MANIFEST_BYTES)
    except reading.NotReadable as exc:
        if exc.reason == "missing":
            raise HemospiceError(f"{folder} holds no {MANIFEST}: not a results set written by 'hemospice simulate' "
                                 "(or one from before hemospice 0.2 wrote manifests); run 'hemospice simulate' "
                                 "again") from None
        raise HemospiceError(f"cannot read {path}: {exc.reason}; {AGAIN}") from None
    if FILE_LIST not in text:
        raise HemospiceError(f"{path} is not a hemospice manifest (no line 'files (SHA-256):'); {AGAIN}")
    head, body = text.split(FILE_LIST, 1)
    listed: dict[str, str] = {}
    for number, line in enumerate(body.splitlines(), head.count("\n") + 2):
        match = re.fullmatch(r"([0-9a-f]{64})  ([a-z_]+\.[a-z]+)", line)
        if not match or match[2] not in RESULT_FILES or match[2] == MANIFEST or match[2] in listed:
            raise HemospiceError(f"{path}, line {number}: not a file of a hemospice results set with its SHA-256 "
                                 f"(value {line[:120]!r}); {AGAIN}")
        listed[match[2]] = match[1]
    return Manifest(path, head, listed)


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def verify(folder: Path | str, required: tuple[str, ...] = REQUIRED,
           skip: frozenset[str] = frozenset()) -> tuple[Manifest, dict[str, bytes]]:
    """(manifest, the verified content of summary.json and waveforms.csv): every file the manifest
    lists but those in ``skip`` (the caller replaces them) is checked, the others hashed a piece at a
    time; refused, naming the file, if one is missing, unreadable (not a regular file, too large) or
    changed after the run."""
    folder = Path(folder)
    manifest = read_manifest(folder)
    for name in required:
        if name not in manifest.listed:
            raise HemospiceError(f"{manifest.path} does not list {name}: not a complete results set; {AGAIN}")
    contents = {}
    for name, digest in sorted(manifest.listed.items()):
        if name in skip:
            continue
        path = folder / name
        digest_now, pieces = hashlib.sha256(), []
        try:
            for chunk in reading.chunks(path, MAX_BYTES.get(name, MAX_OTHER_BYTES)):
                digest_now.update(chunk)
                if name in PARSED:  # kept: parsed as verified, never read a second time
                    pieces.append(chunk)
        except reading.NotReadable as exc:
            if exc.reason == "missing":
                raise HemospiceError(f"{path} is missing: the results set lacks a file its {MANIFEST} lists; "
                                     f"{AGAIN}") from None
            raise HemospiceError(f"cannot read {path}: {exc.reason}; {AGAIN}") from None
        if digest_now.hexdigest() != digest:
            raise HemospiceError(f"{path} was changed after the run that wrote it (its SHA-256 is not the one in "
                                 f"{manifest.path}): {AGAIN}")
        if name in PARSED:
            contents[name] = b"".join(pieces)
    check_head(manifest, contents)
    return manifest, contents


def _json(contents: dict[str, bytes], path: Path) -> dict:
    try:
        document = reading.load_json(contents[path.name].decode("utf-8"), str(path))
    except UnicodeDecodeError as exc:
        raise HemospiceError(f"{path} is not UTF-8 text (byte {exc.start}); {AGAIN}") from None
    if not isinstance(document, dict):
        raise HemospiceError(f"{path} is not a hemospice {path.stem} (not a JSON object); {AGAIN}")
    return document


def check_head(manifest: Manifest, contents: dict[str, bytes]) -> None:
    """MANIFEST.txt's head must be the one the run wrote for summary.json and provenance.json: a set
    whose head has a fingerprint line lists provenance.json, whose digest is that line's, and every
    other line is rebuilt from the two (``set_format.manifest_head``). A set from before provenance.json
    (no fingerprint line, no provenance.json) is read as it is: its head, beyond the first line, may
    only hold lines rebuilt from summary.json (the model's name and changes as summary.json records them)."""
    folder, head = manifest.path.parent, manifest.head
    line = re.search(r"^fingerprint: (.*)$", head, re.MULTILINE)
    if line is None and PROVENANCE not in manifest.listed:
        if head.count("\n") > 1:
            summary = _json(contents, folder / "summary.json")
            _compare(manifest, head.splitlines(True)[0], summary, summary.get("model", variants.PAPER.name),
                     summary.get("model_changes", []), None, subset=True)
        return
    if line is None or PROVENANCE not in manifest.listed:
        raise HemospiceError(f"{manifest.path} " + (f"lists {PROVENANCE} but its head has no line 'fingerprint: "
                             "...'" if line is None else f"names a fingerprint ({line[1][:40]!r}) but does not "
                             f"list {PROVENANCE}") + f": not the manifest the run wrote; {AGAIN}")
    fp = _json(contents, folder / PROVENANCE)
    digest = provenance.digest(fp)
    if line[0] != f"fingerprint: {digest} ({PROVENANCE})":
        raise HemospiceError(f"{folder / PROVENANCE} is not the fingerprint {manifest.path} names (its digest is "
                             f"{digest}, the manifest's line says {line[1][:40]!r}): the set mixes two runs; {AGAIN}")
    model, code = fp.get("model"), fp.get("code")
    if not isinstance(model, dict) or not isinstance(code, dict):
        raise HemospiceError(f"{folder / PROVENANCE} lacks 'model' or 'code', of what made the set; {AGAIN}")
    _compare(manifest, f"hemospice {code.get('hemospice')} results set\n", _json(contents, folder / "summary.json"),
             model.get("variant"), model.get("changes"), digest)
    _check_library(manifest, fp)


def _check_library(manifest: Manifest, fp: dict) -> None:
    """The diode library provenance.json names (``provenance.DIODE_ROLE``; a set from before it did: none)
    is the one the set holds: MANIFEST.txt lists diodes.lib with the same SHA-256."""
    data = fp.get("data")
    library = data.get(provenance.DIODE_ROLE) if isinstance(data, dict) else None
    if library is None:
        return
    path = manifest.path.parent / DIODE_LIBRARY
    sha = library.get("sha256") if isinstance(library, dict) else None
    if DIODE_LIBRARY not in manifest.listed:
        raise HemospiceError(f"{manifest.path} does not list {DIODE_LIBRARY}, the diode library {PROVENANCE} names "
                             f"(the deck includes it): not the set the run wrote; {AGAIN}")
    if manifest.listed[DIODE_LIBRARY] != sha:
        raise HemospiceError(f"{path} is not the diode library the run used (its SHA-256 in {manifest.path.name} "
                             f"is not the one {PROVENANCE} names, {str(sha)[:16]}...): {AGAIN}")


def _compare(manifest: Manifest, first: str, summary: dict, variant, changes, digest: str | None,
             subset: bool = False) -> None:
    words = first.split()
    try:
        expected = set_format.manifest_head(summary, words[1] if len(words) > 1 else "", variant, list(changes),
                                            digest)
    except (KeyError, TypeError) as exc:
        raise HemospiceError(f"{manifest.path.parent / 'summary.json'} or {PROVENANCE} lacks what {manifest.path} "
                             f"says of the model ({type(exc).__name__}: {str(exc)[:80]}); {AGAIN}") from None
    lines, wanted = manifest.head.splitlines(True), expected.splitlines(True)
    wrong = ([x for x in lines[1:] if x not in wanted] if subset
             else [x for x, y in zip(lines, wanted) if x != y] or lines[len(wanted):] or wanted[len(lines):])
    if wrong:
        raise HemospiceError(f"{manifest.path}: its head line {wrong[0].strip()[:120]!r} does not agree with "
                             f"summary.json and {PROVENANCE} (the run wrote "
                             f"{next((y for y in wanted if y not in lines), wanted[0]).strip()[:120]!r}); {AGAIN}")


@dataclass(frozen=True)
class ResultsSet:
    """A verified results set: its folder, manifest and the content of the files it lists."""

    folder: Path
    manifest: Manifest
    contents: dict[str, bytes]

    def text(self, name: str) -> str:
        try:
            return self.contents[name].decode("utf-8")
        except UnicodeDecodeError as exc:  # only if a manifest was forged to match
            raise HemospiceError(f"{self.folder / name} is not UTF-8 text (byte {exc.start}); {AGAIN}") from None

    def summary(self) -> dict:
        path = self.folder / "summary.json"
        summary = reading.load_json(self.text("summary.json"), str(path))
        if not isinstance(summary, dict):
            raise HemospiceError(f"{path} is not a hemospice summary (not a JSON object)")
        return summary

    def model_options(self) -> dict:
        """What summary.json records of the model (``model``, ``convention``, ``valve_set``, ``compartments``,
        ``compartments_for``), each of its type or refused by its key: the options ``plot`` builds the model of."""
        summary, path = self.summary(), self.folder / "summary.json"
        kinds = {"model": str, "convention": str, "valve_set": str, "compartments": int, "compartments_for": dict}
        options = {}
        for key, kind in kinds.items():
            if key not in summary:
                if key == "model":  # written since the physiological model: earlier sets are the paper's
                    continue
                raise HemospiceError(f"{path} lacks '{key}', of the model it was made with; {AGAIN}")
            value = summary[key]
            pairs = value.items() if isinstance(value, dict) else ()
            if (not isinstance(value, kind) or isinstance(value, bool)
                    or any(not isinstance(v, str) or not isinstance(n, int) or isinstance(n, bool) for v, n in pairs)):
                raise HemospiceError(f"{path}: '{key}' is not the model's {key} (value {str(value)[:80]!r}); {AGAIN}")
            options[key] = value
        return options

    def waveforms(self, layout=None) -> Waveforms:
        """waveforms.csv as written; with the ``layout`` of the set's model, under the internal names a
        figure reads (``sites.internal``: a file of named sites mapped back, one of every node as it is)."""
        path = self.folder / "waveforms.csv"
        try:
            w = Waveforms.from_csv(self.text("waveforms.csv"))
            return w if layout is None else sites.internal(w, layout)
        except (ValueError, IndexError) as exc:
            raise HemospiceError(f"{path} is not a complete hemospice waveform file ({exc}); {AGAIN}") from None
        except HemospiceError as exc:
            raise HemospiceError(f"{path}: {exc}; {AGAIN}") from None


OTHER_SETS = (("comparison.csv", "a comparison (comparison.csv, summary_base.json, summary_scenario.json)"),
              ("sweep.csv", "a sweep (sweep.csv)"), ("cohort.parquet", "a cohort (cohort.parquet)"))


def load(folder: Path | str, redrawn: frozenset[str] = frozenset()) -> ResultsSet:
    """The verified results set in ``folder`` (``verify``); the figures in ``redrawn`` (``plot``
    draws them again) are not read: ``add_figures`` replaces them."""
    folder = Path(folder)
    if not os.path.lexists(folder / "summary.json") and not os.path.lexists(folder / MANIFEST):
        kind = next((k for name, k in OTHER_SETS if os.path.lexists(folder / name)), None)
        raise HemospiceError(f"no {folder / 'summary.json'}: " + (f"{folder} is {kind}, not one run's results "
                             "(summarise and plot read what 'hemospice simulate' writes)" if kind else
                             "run 'hemospice simulate' first"))
    return ResultsSet(folder, *verify(folder, skip=frozenset(redrawn) - set(REQUIRED)))


def add_figures(rs: ResultsSet, draw: Callable[[Path], object]) -> list[str]:
    """``draw(stage)`` writes figures into a staging folder; they are published into the set's
    folder with a manifest listing them beside the files ``verify`` vouched for (by those hashes).
    Every listed file that was not drawn (a figure ``load`` skipped included) is verified again
    before anything moves: a file changed since is refused."""
    with staging(rs.folder, "results folder") as stage:
        draw(stage)
        drawn = {f.name: f.read_bytes() for f in staged_files(stage)}  # the stage's owner file is not drawn
        own = set(REQUIRED) | {"ngspice.log", MANIFEST, DIODE_LIBRARY}
        if set(drawn) - RESULT_FILES or set(drawn) & own:
            raise RuntimeError(f"figures may not be named {sorted(set(drawn) - RESULT_FILES | set(drawn) & own)}")
        manifest, _ = verify(rs.folder, skip=frozenset(drawn))
        if manifest != rs.manifest:
            raise HemospiceError(f"{manifest.path} changed while the figures were drawn; {AGAIN}")
        listed = {**rs.manifest.listed, **{name: sha256(data) for name, data in drawn.items()}}
        (stage / MANIFEST).write_text(rs.manifest.text(listed))
        move_in(stage, rs.folder, last=MANIFEST)
    return sorted(drawn)
