"""A cohort's (or a sensitivity study's) ``parts/`` folder: the chunks of subjects written as they
finish, each with the fingerprint of what made it, and the resume that reuses only what matches.

    parts/COHORT               the study's fingerprint (JSON): the base model's
                               (``generator.model.provenance``: code, data files, content, options), the
                               study file's SHA-256, the seed, the chunk size and the metrics
    parts/chunk-00000.parquet  one chunk's rows; its Parquet metadata holds the part's fingerprint:
                               the study's digest, the seed, its subjects, a SHA-256 of their drawn inputs
                               and one of its rows (``rows_sha256``: the timing columns left out)

A resume whose study fingerprint differs from the stamp's is refused (``InputError`` naming each
difference: "data file data/blocks.csv changed", "seed 8 vs 7"): its finished parts were made of
something else, and mixing them with new ones is what the stamp is there to prevent. A part whose own
fingerprint differs (copied from another run, cut short, from an earlier hemospice) is run again, and
the reason is kept (``Parts.recomputed``): the stamp vouches for the folder, a part that does not match
it is no part of this study. A part whose rows no longer hash to its ``rows_sha256`` was edited after
it was written: it is run again, and said so ("its rows were changed after they were written").
"""

from __future__ import annotations

import io
import json
from pathlib import Path

from generator.errors import HemospiceError, InputError, Problem
from generator.io.files import atomic_write_bytes, atomic_write_text
from generator.io import reading
from generator.model import provenance
from generator.model.model import Model

STAMP = "COHORT"
META_KEY = b"hemospice.fingerprint"
MAX_STAMP_BYTES = 1_000_000  # a stamp is a few kB (the study fingerprint)
TIMING_COLUMNS = ("wall_s",)  # differ between runs of the same subjects: no part of a part's content hash
CHANGED = "its rows were changed after they were written"


def study_fingerprint(base: Model, source_text: str, seed: int | None, chunk_subjects: int,
                      metrics: tuple[str, ...]) -> dict:
    """The fingerprint of a study: its base model's with the study file, seed, chunk size and metrics."""
    import hashlib

    fp = base.fingerprint(chunk_subjects=chunk_subjects, metrics=list(metrics))
    fp["cohort"] = {"file_sha256": hashlib.sha256(source_text.encode()).hexdigest(), "seed": seed}
    fp["digest"] = provenance.digest(fp)
    return fp


def part_fingerprint(study: dict, subjects: list[dict]) -> dict:
    """A part's fingerprint: the study's digest and seed, its subjects, a SHA-256 of their drawn inputs."""
    return {"study": study["digest"], "seed": study["cohort"]["seed"], "subjects": [s["subject"] for s in subjects],
            "draws_sha256": provenance.content_sha256([sorted(s.items()) for s in subjects])}


def rows_sha256(rows: list[dict]) -> str:
    """A SHA-256 of a part's rows as Parquet gives them back (canonical JSON, each row's columns sorted,
    the timing columns left out: the same subjects' rows, the same hash)."""
    return provenance.content_sha256([sorted((k, v) for k, v in r.items() if k not in TIMING_COLUMNS)
                                      for r in rows])


def part_differences(stored: dict | None, expected: dict) -> list[str]:
    """Why a part is not this study's (empty: it is)."""
    if not isinstance(stored, dict):
        return ["it carries no fingerprint (cut short, or written by an earlier hemospice)"]
    out = []
    if stored.get("seed") != expected["seed"]:
        out.append(f"seed {stored.get('seed')} vs {expected['seed']}")
    if stored.get("subjects") != expected["subjects"]:
        out.append(f"subjects {stored.get('subjects')} vs {expected['subjects']}")
    if stored.get("study") != expected["study"]:
        out.append("made by another study (its cohort file, data, options or code)")
    if not out and stored.get("draws_sha256") != expected["draws_sha256"]:
        out.append("its subjects' drawn parameters differ")
    return out


def parquet_bytes(rows: list[dict], fingerprint: dict | None = None) -> bytes:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist(rows)
    if fingerprint is not None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}),
                                               META_KEY: json.dumps(provenance.written(fingerprint),
                                                                     sort_keys=True).encode()})
    buf = io.BytesIO()
    pq.write_table(table, buf)
    return buf.getvalue()


def read_part(path: Path) -> tuple[list[dict], dict | None]:
    """A part's rows and its fingerprint (None where it has none)."""
    import pyarrow.parquet as pq

    table = pq.read_table(path)
    raw = (table.schema.metadata or {}).get(META_KEY)
    try:
        fp = reading.load_json(raw.decode("utf-8"), f"{path} (its metadata)") if raw is not None else None
    except (HemospiceError, UnicodeDecodeError):
        fp = None
    return table.to_pylist(), fp


class Parts:
    """The parts folder of one run: its stamp checked (or written), its matching parts read back."""

    def __init__(self, parts: Path, study: dict):
        self.parts, self.study, self.recomputed = parts, study, []
        stamp = parts / STAMP
        if stamp.exists() and not stamp.is_file():
            raise HemospiceError(f"{stamp} is not a file: remove it")
        if stamp.exists():
            self._check_stamp(stamp)
        atomic_write_text(stamp, provenance.text(study))

    def _check_stamp(self, stamp: Path) -> None:
        try:  # capped, a regular file only, nesting bounded: anything else is no stamp of ours
            stored = reading.load_json(reading.read_text(stamp, MAX_STAMP_BYTES), str(stamp))
        except HemospiceError:
            stored = None
        diffs = (provenance.differences(stored, self.study) if isinstance(stored, dict) else
                 ["its parts carry no fingerprint (written by an earlier hemospice)"])
        if diffs:
            raise InputError([Problem(str(stamp), f"{self.parts} holds chunks of another cohort file, data, options "
                                      f"or hemospice (then vs now: {'; '.join(diffs)}): resuming would mix them with this run's; "
                                      f"write this cohort elsewhere (--results) or remove {self.parts}")])

    def path(self, i: int) -> Path:
        return self.parts / f"chunk-{i:05d}.parquet"

    def reuse(self, i: int, subjects: list[dict]) -> list[dict] | None:
        """Chunk ``i``'s rows where its part is this study's (same fingerprint); else None, the part
        removed and the reason kept in ``recomputed``."""
        f = self.path(i)
        if not f.exists():
            return None
        if not f.is_file():
            raise HemospiceError(f"{f} is not a file: remove it")
        try:
            rows, stored = read_part(f)
        except Exception:  # a part cut short
            rows, stored = None, None
        diffs = ["it cannot be read (cut short)"] if rows is None else part_differences(
            stored, part_fingerprint(self.study, subjects))
        if rows is not None and not diffs and [r.get("subject") for r in rows] != [s["subject"] for s in subjects]:
            diffs = ["its rows are not its own subjects"]
        if not diffs and "rows_sha256" not in stored:
            diffs = ["it carries no hash of its rows (written by an earlier hemospice)"]
        if not diffs and stored["rows_sha256"] != rows_sha256(rows):
            self.recomputed.append(f"{f.name} run again: {CHANGED}")  # no then vs now: the same fingerprint
        elif not diffs:
            return rows
        else:
            self.recomputed.append(f"{f.name} run again (then vs now): {'; '.join(diffs)}")
        f.unlink()
        return None

    def write(self, i: int, subjects: list[dict], rows: list[dict]) -> None:
        """Chunk ``i``'s part: its rows, with its fingerprint and the hash of the rows as they read back."""
        import pyarrow as pa

        read_back = pa.Table.from_pylist(rows).to_pylist()
        fp = {**part_fingerprint(self.study, subjects), "rows_sha256": rows_sha256(read_back)}
        atomic_write_bytes(self.path(i), parquet_bytes(rows, fp))
