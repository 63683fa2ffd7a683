"""What made a result: its fingerprint, in one place (``fingerprint``), and the one comparison of two
(``differences``) that a resume or a reuse names when it refuses or recomputes.

A fingerprint is a plain, JSON-ready dict with no time in it (same inputs, same fingerprint):

    code        the hemospice version and a SHA-256 over the package's own source files
    data        every data file the model read (the physiological overlay's included), by its name
                in the data folder and the SHA-256 of its bytes as ``data.load`` read them (a folder,
                such as the stored periodic states: over its files' names and bytes); and the diode
                library every deck includes (``DIODE_ROLE``: ``diodes.lib``, the shipped
                models/diodes.lib, a results set's copy beside its deck)
    model       the variant, the changes made to the loaded data (``Model.changes``) and a SHA-256 over
                the model's whole content as checked (the data records in SI, the valve changes): a
                model changed in the program (``with_*``) differs from the loaded one even where the
                change notes round their numbers
    options     the circuit options (convention, compartments, per-vessel compartments, valve set)
    run         how it was simulated or studied (backend, steps per beat, ...; a study adds its seed
                and subject draws): given by the caller, ``extra``

``digest`` is a short SHA-256 of the whole. The study layer adds its own keys (``cohort``: the cohort
file, the seed, each part's draws); ``differences`` compares any two such dicts by their keys.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
from pathlib import Path
from typing import Any, Mapping

from generator import resources
from generator._version import __version__

FINGERPRINT_FORMAT = 1  # the layout of the dict below; another layout is another format
DIODE_ROLE = "diode_library"  # fingerprint["data"]'s entry of models/diodes.lib (not a file of the data folder)


def sha256_of(path: Path | str) -> str:
    """The SHA-256 of a file's bytes, or of a folder: over its files' relative names and bytes (sorted)."""
    path = Path(path)
    h = hashlib.sha256()
    if path.is_dir():
        for f in sorted(p for p in path.rglob("*") if p.is_file()):
            h.update(f.relative_to(path).as_posix().encode() + b"\0" + sha256_of(f).encode() + b"\n")
        return h.hexdigest()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@functools.lru_cache(maxsize=1)
def code_sha256() -> str:
    """A SHA-256 over the package's Python source files (names and bytes): the code that ran."""
    h = hashlib.sha256()
    for f in sorted(resources.PACKAGE_DIR.rglob("*.py")):
        h.update(f.relative_to(resources.PACKAGE_DIR).as_posix().encode() + b"\0" + sha256_of(f).encode() + b"\n")
    return h.hexdigest()


def canonical(obj: Any) -> Any:
    """``obj`` as JSON-ready data, every float exact (JSON writes a float's shortest exact form):
    dataclasses by their fields (a ``files`` field of paths left out: where the files lie is no part
    of what they say; and their hashes, which the data part holds), mappings in their own order,
    sequences as lists."""
    if obj is None or isinstance(obj, (str, bool, int, float)):
        return obj
    if isinstance(obj, (list, tuple)):
        return [canonical(x) for x in obj]
    if isinstance(obj, Mapping):
        return [[canonical(k), canonical(v)] for k, v in obj.items()]
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: canonical(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if f.name not in ("files", "file_sha256")}
    if hasattr(obj, "tolist"):  # a numpy array or scalar
        return canonical(obj.tolist())
    return repr(obj)


def content_sha256(obj: Any) -> str:
    return hashlib.sha256(json.dumps(canonical(obj), separators=(",", ":")).encode()).hexdigest()


def _relative_name(path: str, data_dir: str | None) -> str:
    """A data file's name within its data folder (``blocks.csv``, ``physiological/beds.csv``), else its own name."""
    p = os.path.abspath(path)
    if data_dir is not None:
        root = os.path.abspath(data_dir)
        if os.path.commonpath([p, root]) == root:
            return Path(os.path.relpath(p, root)).as_posix()
    return Path(p).name


def data_files(files: Mapping[str, str], read: Mapping[str, str] | None = None) -> dict[str, dict[str, str]]:
    """Every file a data set read, by its role (``vessels``, ``blocks``, ...): its name in the data
    folder, its path as read (for messages) and its SHA-256: as it was read (``read``, by role:
    ``DataSet.file_sha256``), else of its content now."""
    root = str(Path(files["blocks"]).parent) if "blocks" in files else None
    if "blood" in files:  # blood.csv lies in the data folder itself (an overlay does not replace it)
        root = str(Path(files["blood"]).parent)
    read = read or {}
    out = {}
    for role in sorted(files):
        path = files[role]
        sha = read.get(role) or (sha256_of(path) if Path(path).exists() else "missing")
        out[role] = {"file": _relative_name(path, root), "path": str(path), "sha256": sha}
    return out


def diode_library() -> dict[str, str]:
    """The diode library's entry of a fingerprint: its name as a results set holds it (beside the deck), its
    path and the SHA-256 of its bytes (the same as the results set's MANIFEST.txt lists for its copy)."""
    path = resources.DIODE_LIBRARY
    return {"file": path.name, "path": str(path), "sha256": sha256_of(path)}


def fingerprint(model, **extra: Any) -> dict:
    """The fingerprint of ``model`` (a ``generator.model.Model``) and of how it is run (``extra``:
    JSON-ready values, such as backend and steps per beat). Deterministic: no time, no host."""
    o = model.options
    out = {
        "format": FINGERPRINT_FORMAT,
        "code": {"hemospice": __version__, "source_sha256": code_sha256()},
        "data": {**data_files(model.data.files, dict(model.data.file_sha256)), DIODE_ROLE: diode_library()},
        "model": {"variant": model.variant.name, "changes": list(model.changes),
                  "content_sha256": content_sha256((model.data, model.valve_series_r, model.valve_leak_r))},
        "options": {"convention": o.convention, "compartments": o.compartments,
                    "compartments_for": [list(p) for p in o.compartments_for], "valve_set": o.valve_set},
        "run": {k: json.loads(json.dumps(v, default=repr)) for k, v in sorted(extra.items())},
    }
    out["digest"] = digest(out)
    return out


def start_kind(start: Mapping[str, float] | None) -> str:
    """How a simulation starts, for its fingerprint: the stored periodic state (None), the mean-flow
    state (empty) or a given state (by a SHA-256 of its values)."""
    if start is None:
        return "stored periodic state"
    return "given state " + content_sha256(sorted(start.items()))[:16] if start else "mean-flow state"


def written(node: Any) -> Any:
    """A fingerprint as it is stored: the data files' paths left out (they name the checkout, not the
    content: the same inputs in another folder give the same bytes); messages name ``file``."""
    if isinstance(node, Mapping):
        return {k: written(v) for k, v in node.items() if k != "path"}
    if isinstance(node, (list, tuple)):
        return [written(x) for x in node]
    return node


def text(fp: Mapping) -> str:
    """A fingerprint as the text of provenance.json (sorted keys, no paths: the same fingerprint, the
    same bytes, wherever the data folder lies)."""
    return json.dumps(written(fp), indent=1, sort_keys=True) + "\n"


def shared(fps: list[Mapping | None]) -> dict:
    """Several fingerprints (a sweep's points; None: a point that never ran) as one JSON-ready dict:
    ``common``, the code and data files where every one has them alike, and each one's other keys."""
    have = [f for f in fps if f is not None]
    common = {k: v for k, v in (have[0].items() if have else ())
              if k in ("format", "code", "data") and all(f.get(k) == v for f in have)}
    return {"common": common,
            "each": [None if f is None else {k: v for k, v in f.items() if k not in common} for f in fps]}


def digest(fp: Mapping) -> str:
    """A short SHA-256 of a fingerprint (its ``digest`` and the data files' paths left out)."""
    return content_sha256(_comparable(fp))[:16]


def _comparable(node: Any) -> Any:
    if isinstance(node, Mapping):
        return {k: _comparable(v) for k, v in sorted(node.items()) if k not in ("digest", "path")}
    if isinstance(node, list):
        return [_comparable(x) for x in node]
    return node


def differences(stored: Mapping, current: Mapping) -> list[str]:
    """What differs between a stored fingerprint and the current one, in words, the stored value first
    ("data file data/blocks.csv changed", "seed 8 vs 7", "hemospice 0.1.0 vs 0.2.0"); empty when they match."""
    if not isinstance(stored, Mapping) or stored.get("format") != current.get("format"):
        return [f"fingerprint format {stored.get('format') if isinstance(stored, Mapping) else None!r} vs "
                f"{current.get('format')!r} (written by another hemospice)"]
    out: list[str] = []
    sd, cd = stored.get("data", {}), current.get("data", {})
    for role in sorted(set(sd) | set(cd)):
        s, c = sd.get(role), cd.get(role)
        name = _shown((c or s).get("path") or (c or s).get("file"))
        if s is None:
            out.append(f"data file {name} read now, not then")
        elif c is None:
            out.append(f"data file {name} read then, not now")
        elif s.get("file") != c.get("file"):
            out.append(f"data file for {role}: {s.get('file')} vs {c.get('file')}")
        elif s.get("sha256") != c.get("sha256"):
            out.append(f"data file {name} changed")
    sc, cc = stored.get("code", {}), current.get("code", {})
    if sc.get("hemospice") != cc.get("hemospice"):
        out.append(f"hemospice {sc.get('hemospice')} vs {cc.get('hemospice')}")
    elif sc.get("source_sha256") != cc.get("source_sha256"):
        out.append("hemospice's source code changed (same version)")
    sm, cm = stored.get("model", {}), current.get("model", {})
    if sm.get("variant") != cm.get("variant"):
        out.append(f"model {sm.get('variant')} vs {cm.get('variant')}")
    elif sm.get("changes") != cm.get("changes"):
        out.append(f"model changes {sm.get('changes')} vs {cm.get('changes')}")
    elif sm.get("content_sha256") != cm.get("content_sha256") and not any("data file" in d for d in out):
        out.append("the model's content (its data as checked) differs")  # not from its files: changed in the program
    for key in sorted(set(stored) | set(current)):
        if key in ("format", "code", "data", "model", "digest"):
            continue
        out += _leaf_differences(key, stored.get(key), current.get(key))
    return out


def _shown(path: str) -> str:
    """A path as a message names it: relative to the current folder where it lies within it (data/blocks.csv)."""
    p, here = os.path.abspath(path), os.getcwd()
    return os.path.relpath(p, here) if os.path.commonpath([p, here]) == here else str(path)


def _leaf_differences(where: str, s: Any, c: Any) -> list[str]:
    """``seed 8 vs 7``: each differing leaf by its key path (the stored value first)."""
    if where.endswith("file_sha256") and s != c:
        return ["cohort file changed" if where == "file_sha256" else f"{where.removesuffix('_sha256')} changed"]
    if isinstance(s, Mapping) and isinstance(c, Mapping):
        out = []
        for k in sorted(set(s) | set(c)):
            if k != "path":
                out += _leaf_differences(k if where in ("run", "options", "cohort") else f"{where}.{k}", s.get(k), c.get(k))
        return out
    if _comparable(s) == _comparable(c):
        return []
    show = [json.dumps(x) if not isinstance(x, (int, float)) or isinstance(x, bool) else repr(x) for x in (s, c)]
    if all(len(x) <= 40 for x in show):
        return [f"{where} {show[0]} vs {show[1]}"]
    return [f"{where} differs"]
