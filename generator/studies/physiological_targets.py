"""The physiological model's targets: what it is held to, and how a summary is read against it.

Targets (data/physiological/targets.csv): each a band [low, high] with its citation, and the
value a fit aims at (``fit_value``, inside the band); ``VALUES`` reads each from a summary.json
(``generator.results.target_values``, below the views that show them).
Flow shares of data/flow_groups.csv: each group within SHARE_BAND (relative) of its reference share.
Artery flows (data/physiological/artery_flows.csv): each mean within FLOW_BAND of the measured one.
The calibration (``physio_fit``) fits them; the report (``generator.reports.physiology``) shows them.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem, suggest
from generator.io.csvschema import Column, read_table, unique
from generator.model.tables.targets import BAND_COLUMNS, Band, load_bands  # noqa: F401 (the bands, read in the model layer)
from generator.results.metrics import SHARE_BAND
from generator.results.target_values import (  # noqa: F401 (how a summary is read against a target: named here too)
    FLAT_BAND_HZ, ROOT_SITE, VALUES, impedance_band, value)

TARGETS_FILE = resources.PHYSIOLOGICAL_DIR / "targets.csv"
TARGET_COLUMNS = BAND_COLUMNS


def load_targets(path: Path | str = TARGETS_FILE) -> list[Band]:
    """The model's target bands, each a target of ``VALUES``."""
    return load_bands(path, VALUES)


def share_rows(summary: dict, groups) -> list[tuple[str, float, float, bool]]:
    """(group, simulated share %, reference share %, within SHARE_BAND) for every flow group."""
    shares = summary["flow_share_percent"]
    return [(g.name, shares[g.name], g.reference_share_percent,
             abs(shares[g.name] - g.reference_share_percent) <= SHARE_BAND * g.reference_share_percent)
            for g in groups]


def rows(summary: dict, bands: list[Band]) -> list[tuple[Band, float | None, bool]]:
    return [(b, value(summary, b.name), b.met(value(summary, b.name))) for b in bands]


ARTERY_FLOW_FILE = resources.PHYSIOLOGICAL_DIR / "artery_flows.csv"
ARTERY_FLOW_COLUMNS = (Column("artery", "str"), Column("mean_ml_s", unit="ml/s", minimum=0),
                       Column("spread_ml_s", unit="ml/s", required=False, blank_ok=True, minimum=0),
                       Column("spread", "str", required=False, blank_ok=True),
                       Column("stays_forward", "str", required=False, blank_ok=True), Column("source", "str"))
FLOW_BAND = 0.30  # a named artery's mean flow is checked within 30 % of its measured mean (issue 19)


@dataclass(frozen=True)
class ArteryFlow:
    artery: str
    mean_ml_s: float
    spread_ml_s: float | None
    spread: str
    stays_forward: bool
    source: str


def load_artery_flows(path: Path | str = ARTERY_FLOW_FILE) -> list[ArteryFlow]:
    """Measured resting flows at named arteries (data/physiological/artery_flows.csv); the artery
    names are those of ``metrics.ARTERY_FLOWS``."""
    from generator.results.metrics import ARTERY_FLOWS

    problems: list[Problem] = []
    table = read_table(Path(path), ARTERY_FLOW_COLUMNS, problems)
    unique(table, "artery", problems)
    out = []
    for row in table.rows:
        n = int(row["_row"])
        if row["artery"] is not None and row["artery"] not in ARTERY_FLOWS:
            problems.append(Problem(table.path, f"unknown artery{suggest(str(row['artery']), ARTERY_FLOWS)}", n, "artery",
                                    str(row["artery"]), allowed=", ".join(ARTERY_FLOWS)))
            continue
        if row.get("stays_forward") not in (None, "yes"):
            problems.append(Problem(table.path, "stays_forward is 'yes' or blank (not measured)", n, "stays_forward",
                                    str(row["stays_forward"]), allowed="yes, or blank"))
            continue
        if any(row[c] is None for c in ("artery", "mean_ml_s", "source")):
            continue
        out.append(ArteryFlow(str(row["artery"]), float(row["mean_ml_s"]), row.get("spread_ml_s"),
                              str(row.get("spread") or ""), row.get("stays_forward") == "yes", str(row["source"])))
    if problems:
        raise InputError(problems)
    return out


def artery_flow_rows(summary: dict, refs: list[ArteryFlow]) -> list[tuple[ArteryFlow, dict | None, bool, bool]]:
    """(reference, simulated entry or None, mean within FLOW_BAND, no reversal where it stays forward)."""
    out = []
    for r in refs:
        sim = summary.get("artery_flow_ml_s", {}).get(r.artery)
        if sim is None:
            out.append((r, None, False, False))
            continue
        within = abs(sim["mean_ml_s"] - r.mean_ml_s) <= FLOW_BAND * r.mean_ml_s
        forward = sim["min_ml_s"] >= 0 if r.stays_forward else True
        out.append((r, sim, within, forward))
    return out
