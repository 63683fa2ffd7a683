"""Every summary a test writes is checked against the shipped JSON Schema (generator/schemas/summary.schema.json).

``conftest.py`` wraps ``generator.results.metrics.summary_json``, the one writer of summary.json,
summary_base.json and summary_scenario.json, for the whole session: each document it returns is
validated (jsonschema, draft 2020-12) and a failure is reported after the test that wrote it (a summary
written while a module's fixture is made: after that module's first test). After each test the repository's
``results/`` is checked too, when a set was written there since the test began (by a subprocess: ``make``,
an example): each summary.json whose MANIFEST.txt vouches for its bytes. A set a subprocess writes under a
test's ``tmp_path`` is not scanned: tests there forge and edit sets on purpose (tests/cli/test_tampered_results.py
hand-makes sets with valid manifests), so a file's presence does not say hemospice wrote it.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import stat
from pathlib import Path

from jsonschema import Draft202012Validator

from generator import resources

SCHEMA = json.loads(resources.SUMMARY_SCHEMA.read_text())
VALIDATOR = Draft202012Validator(SCHEMA)
MAX_DEPTH = 4  # results/summary.json, results/compare/<scenario>/..., a test's tmp_path/<set>/...
STATE = {"problems": []}  # what was wrong with the documents written since the last check


def problems(document) -> list[str]:
    """What is wrong with a summary, by key path (empty: it conforms)."""
    return [f"{'.'.join(map(str, e.absolute_path)) or '(top)'}: {e.message[:200]}"
            for e in sorted(VALIDATOR.iter_errors(document), key=lambda e: list(map(str, e.absolute_path)))]


def checking(writer):
    """``writer`` (metrics.summary_json) whose every document is validated as it is written."""
    def summary_json(summary: dict) -> str:
        text = writer(summary)
        found = problems(json.loads(text))
        if found:
            STATE["problems"].append(f"a summary of the {summary.get('model', '?')} model: " + "; ".join(found[:5]))
        return text
    return summary_json


def vouched_summaries(root: Path, since: float) -> list[Path]:
    """summary.json files under ``root`` written after ``since`` whose MANIFEST.txt lists their SHA-256."""
    out = []
    found = [p for depth in range(MAX_DEPTH) for p in root.glob("*/" * depth + "summary.json")] if root.is_dir() else []
    for path in found:
        try:  # only regular files: a test's FIFO or device (tests/cli/test_tampered_results.py) is never opened
            if not all(stat.S_ISREG(os.stat(p).st_mode) for p in (path, path.parent / "MANIFEST.txt")):
                continue
            if path.stat().st_mtime < since:
                continue
            manifest = (path.parent / "MANIFEST.txt").read_text()
            digest = hashlib.sha256(path.read_bytes()).hexdigest()
        except (OSError, UnicodeDecodeError):
            continue
        if re.search(rf"^{digest}  summary\.json$", manifest, re.MULTILINE):
            out.append(path)
    return out


def check_files(paths: list[Path]) -> list[str]:
    found = []
    for path in paths:
        wrong = problems(json.loads(path.read_text()))
        if wrong:
            found.append(f"{path}: " + "; ".join(wrong[:5]))
    return found
