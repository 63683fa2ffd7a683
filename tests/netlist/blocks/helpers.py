"""What the block tests share: a build context, and the data files read by hand (csv, not the loader)."""

from __future__ import annotations

import csv
from pathlib import Path

from conftest import ROOT
from generator.model import units
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist.blocks import Context

DATA = ROOT / "data"


def context(model: Model, ic: dict | None = None, beats: int = 2) -> Context:
    return Context(model, Experiment(beats), units.convention(model.convention), ic or {}, model.period_s)


def rows(path: Path, key: str) -> dict[str, dict[str, str]]:
    with open(path, newline="") as f:
        return {r[key]: r for r in csv.DictReader(f)}


def by_name(elements) -> dict:
    return {e.name: e for e in elements}
