"""The shape of an svZeroDSolver configuration, before any block is read: a JSON object whose ``vessels``,
``boundary_conditions`` (and ``junctions``, if any) are lists of objects. Shared by the deck import
(``svzerod.load``) and the tree import (``svzerod_model``, which also takes a dict)."""

from __future__ import annotations

import json

from generator.errors import Problem


def problems(config, source: str) -> list[Problem]:
    """What ``svzerod.load`` checks of a file, for a dict given too, and every entry of its lists an object."""
    if not isinstance(config, dict):
        return [Problem(f"svZeroDSolver configuration {source}", "not a JSON object (a dict)",
                        value=type(config).__name__, allowed="a JSON object with 'vessels' and 'boundary_conditions' lists")]
    out = [Problem(f"svZeroDSolver configuration {source}", f"no list of {key}", value=type(config.get(key)).__name__,
                   allowed="a JSON object with 'vessels' and 'boundary_conditions' lists (and 'junctions', if any)")
           for key in ("vessels", "boundary_conditions", "junctions")
           if not isinstance(config.get(key, []), list) or key not in config and key != "junctions"]
    for key in ("vessels", "boundary_conditions", "junctions"):
        items = config.get(key, [])
        out += [Problem(f"svZeroDSolver configuration {source}, {key}[{i}]", "not a JSON object",
                        value=json.dumps(item)[:40], allowed="an object of svZeroDSolver's format")
                for i, item in enumerate(items if isinstance(items, list) else []) if not isinstance(item, dict)]
    return out
