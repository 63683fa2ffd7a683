"""Golden waveforms: capture a steady beat, compare a fresh run with named tolerances.

Golden files (``tests/golden/``), one pair per unit convention, default model:
    <convention>_beat.csv      the last steady beat at SITES, POINTS samples, mmHg
    <convention>_metrics.json  the summary metrics of METRICS

They change only through ``make golden`` (``scripts/golden.py``), which prints what changed;
the folder is an argument (the library writes nothing into the repository by itself).
"""

from __future__ import annotations

import csv
import io
import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generator.io.files import atomic_write_text
from generator.model.data import DataSet
from generator.model.model import Model
from generator.model.options import Options
SITES = {"aorta": "asc_aorta_out", "left_ventricle": "left_ventricle", "right_ventricle": "right_ventricle",
         "l_common_carotid": "l_common_carotid_out", "r_femoral": "r_femoral_out", "right_atrium": "right_atrium"}
POINTS = 200
METRICS = ("aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg", "lv_max_mmhg", "lv_min_mmhg",
           "rv_max_mmhg", "rv_min_mmhg", "cardiac_output_ml_s", "stroke_volume_ml")
FRACTIONS = ("aortic", "mitral", "tricuspid", "pulmonary")  # regurgitant fractions
RMS_TOL_MMHG = 0.2
PEAK_TOL_MMHG = 0.5
METRIC_REL_TOL = 0.005
FRACTION_ABS_TOL = 0.001  # regurgitant fractions: 0.1 percentage point


@dataclass(frozen=True)
class Row:
    what: str
    measure: str
    golden: float
    fresh: float
    difference: float
    tolerance: float

    @property
    def ok(self) -> bool:
        return abs(self.difference) <= self.tolerance


def capture(ds: DataSet, convention: str) -> tuple[str, dict]:
    """The beat CSV text and metrics dict of a fresh steady run of the default model."""
    from generator.simulation.solution import simulate

    return from_run(simulate(Model(ds, Options(convention=convention))))


def from_run(sol) -> tuple[str, dict]:
    """The beat CSV text and metrics dict of a ``Solution``."""
    summary, beat, T = sol.summary, sol.beat, sol.period_s
    t = np.linspace(0.0, T, POINTS, endpoint=False)
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["t_s"] + [f"{s}_mmhg" for s in SITES])
    cols = [np.interp(t, beat.time_s, beat.pressure(node)) for node in SITES.values()]
    for i in range(POINTS):
        w.writerow([f"{t[i]:.6f}"] + [f"{c[i]:.4f}" for c in cols])
    metrics = {k: round(float(summary[k]), 4) for k in METRICS}
    metrics.update({f"{v}_regurgitant_fraction": round(float(summary["valves"][v]["regurgitant_fraction"]), 6)
                    for v in FRACTIONS})
    return out.getvalue(), metrics


def _read_beat(text: str) -> dict[str, np.ndarray]:
    rows = list(csv.reader(io.StringIO(text)))
    data = np.array([[float(x) for x in r] for r in rows[1:]])
    return {name: data[:, i] for i, name in enumerate(rows[0])}


def compare(golden_beat: str, golden_metrics: dict, fresh_beat: str, fresh_metrics: dict) -> list[Row]:
    g, f = _read_beat(golden_beat), _read_beat(fresh_beat)
    rows: list[Row] = []
    for site in SITES:
        col = f"{site}_mmhg"
        diff = f[col] - g[col]
        rows.append(Row(site, "RMS (mmHg)", 0.0, float(np.sqrt(np.mean(diff ** 2))),
                        float(np.sqrt(np.mean(diff ** 2))), RMS_TOL_MMHG))
        rows.append(Row(site, "max (mmHg)", float(g[col].max()), float(f[col].max()),
                        float(f[col].max() - g[col].max()), PEAK_TOL_MMHG))
        rows.append(Row(site, "min (mmHg)", float(g[col].min()), float(f[col].min()),
                        float(f[col].min() - g[col].min()), PEAK_TOL_MMHG))
    for key, value in golden_metrics.items():
        fresh = float(fresh_metrics.get(key, math.nan))
        tol = FRACTION_ABS_TOL if key.endswith("_fraction") else METRIC_REL_TOL * abs(value)
        rows.append(Row(key, "metric", float(value), fresh, fresh - float(value), tol))
    return rows


def table(rows: list[Row], only_failures: bool = True) -> str:
    shown = [r for r in rows if not r.ok] if only_failures else rows
    lines = [f"{'site / metric':<32}{'measure':<12}{'golden':>11}{'fresh':>11}{'difference':>12}{'tolerance':>11}"]
    for r in shown:
        lines.append(f"{r.what:<32}{r.measure:<12}{r.golden:>11.4g}{r.fresh:>11.4g}{r.difference:>12.4g}"
                     f"{r.tolerance:>11.3g}{'' if r.ok else '  OUTSIDE'}")
    return "\n".join(lines)


def paths(folder: Path, convention: str) -> tuple[Path, Path]:
    return Path(folder) / f"{convention}_beat.csv", Path(folder) / f"{convention}_metrics.json"


def load(folder: Path, convention: str) -> tuple[str, dict]:
    beat, metrics = paths(folder, convention)
    return beat.read_text(), json.loads(metrics.read_text())


def write(folder: Path, convention: str, beat_text: str, metrics: dict) -> None:
    beat, mpath = paths(folder, convention)
    atomic_write_text(beat, beat_text)
    atomic_write_text(mpath, metrics_text(metrics))


def metrics_text(metrics: dict) -> str:
    """The text of a golden metrics file (what ``write`` writes)."""
    return json.dumps(metrics, indent=2, sort_keys=True) + "\n"
