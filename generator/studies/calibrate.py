"""Calibration of what the paper leaves open, to the paper's targets.

Fitted (never a Table 1 value, nor the paper's heart and arteriole capacitors):
    lv_start, lv_peak      LV source beat: value at t=0 and maximum (mmHg); the
                           beat's shape is kept (affine rescaling of its points)
    rv_start, rv_peak      the same for the RV source
    systole_fraction       the fraction of the period both beats take to contract and relax
                           (from t=0 to the first point after the peak within a quarter of the
                           pulse of the start value); times are warped linearly on either side
    stressed_volume        ml, the closed loop's stored volume
    capillaries_r          Pa s/ml
    capillaries_c          ml/Pa; the two vein segments share the rest of the systemic
                           venous compliance (kept at 100 x the systemic arterial one,
                           the paper's ratio 0.01, split 5:3 as in the literature estimate)
    veins_r_scale          multiplies both vein resistances
    pulm_r_scale           multiplies the three pulmonary resistances

Targets (data/paper_targets.csv, from the paper's sections 2.1 and 3) and the
tolerances that weight them: ascending aorta 120 / 68 mmHg (2), LV 120 / 11 (1),
RV 29 / 7 (1), output 100 ml/s (2 %).

Method: scipy.optimize.least_squares (trust region, finite differences) on the
residuals weight x (simulated - target) / tolerance (``FIT_WEIGHT``), plus a weak pull of each parameter
toward its literature start, ``REGULARISATION`` x log(value / start), which
makes the under-determined fit unique. Each residual evaluation is one periodic
steady state of the default model (paper convention, default valves).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from pathlib import Path

import numpy as np

from generator.io import reading
from generator.io.csvschema import MAX_FILE_BYTES
from generator.io.files import atomic_write_text, number
from generator.model import units
from generator.model.data import DataSet, load, load_targets
from generator.model.heart import systole_fraction, warp_systole
from generator.model.model import Model
from generator.model.options import Options
from generator.run import executor as executors

FITTED_TARGETS = ("aorta_systolic_mmhg", "aorta_diastolic_mmhg", "lv_max_mmhg", "lv_min_mmhg", "rv_max_mmhg",
                  "rv_min_mmhg", "cardiac_output_ml_s")  # of data/paper_targets.csv


def targets() -> list[tuple[str, float, float]]:
    """(summary key, target, tolerance) of the fitted targets, from data/paper_targets.csv."""
    by_name = {t.name: t for t in load_targets()}
    return [(n, by_name[n].value, by_name[n].allowed()) for n in FITTED_TARGETS]
# Fit weight of each target relative to 1 / tolerance. The aortic diastolic target is out of
# reach of this circuit (docs/reconstruction.md 5); at full weight it pulls every other target to
# the edge of its tolerance, so it counts half. The pass/fail tolerances above are unchanged.
FIT_WEIGHT = {"aorta_diastolic_mmhg": 0.5}
PARAMETERS = ("lv_start", "lv_peak", "rv_start", "rv_peak", "systole_fraction", "stressed_volume", "capillaries_r",
              "capillaries_c", "veins_r_scale", "pulm_r_scale")
BOUNDS = {"lv_start": (-40, 40), "lv_peak": (60, 200), "rv_start": (-20, 20), "rv_peak": (10, 60),
          "systole_fraction": (0.35, 0.60),  # contraction + relaxation, 0.29-0.49 s at 1.219 Hz
          "stressed_volume": (200, 5000), "capillaries_r": (1, 100),
          "capillaries_c": (1e-3, 0.05),  # capillaries are stiff: a small share of the venous compliance
          "veins_r_scale": (0.1, 10), "pulm_r_scale": (0.1, 10)}
REGULARISATION = 0.05
# Relative finite-difference step: well above the residual noise left by the steady-state
# tolerance (0.1 mmHg), which a 1e-3 step would drown in.
DIFF_STEP = 3e-2
VENOUS_SPLIT = (5 / 8, 3 / 8)  # veins_1, veins_2 shares of the non-capillary venous compliance
PROVENANCE = "calibrated to the paper's targets (aorta 120/68, LV 120/11, RV 29/7, 100 ml/s) by `hemospice calibrate`"
# what every calibration's sentence in a source cell says (the paper's and the physiological model's)
CALIBRATED = ("calibrated to the paper's targets", "calibrated to the physiological targets")


def with_provenance(source: str, note: str) -> str:
    """``source`` with every earlier calibration's sentence (a ``; ``-separated clause that says
    CALIBRATED) replaced by ``note``: a second ``calibrate --write`` leaves one sentence, not two."""
    kept = [c for c in source.split("; ") if c and not any(m in c for m in CALIBRATED)]
    return "; ".join(kept + [note])


def current(ds: DataSet) -> dict[str, float]:
    """The parameter values the data hold now."""
    lv, rv = ds.beats["left"], ds.beats["right"]
    b = ds.blocks
    return {"lv_start": lv.pressure_mmhg[0], "lv_peak": max(lv.pressure_mmhg),
            "rv_start": rv.pressure_mmhg[0], "rv_peak": max(rv.pressure_mmhg),
            "systole_fraction": systole_fraction(lv),
            "stressed_volume": ds.parameters["stressed_volume"].value,
            "capillaries_r": units.resistance_si_to_pa_s_per_ml(b["capillaries"].r_pa_s_per_m3),
            "capillaries_c": units.compliance_si_to_ml_per_pa(b["capillaries"].c_m3_per_pa),
            "veins_r_scale": 1.0, "pulm_r_scale": 1.0}


def _rescale(beat, start: float, peak: float, systole: float):
    """The same shape: pressures mapped affinely to [start, peak], times warped so that
    systole ends at ``systole`` (linear on [0, systole] and on [systole, 1])."""
    p = np.array(beat.pressure_mmhg)
    p0, pmax = p[0], p.max()
    shape = (p - p0) / (pmax - p0)
    new = tuple(float(number(start + (peak - start) * s)) for s in shape)
    warped = warp_systole(beat, systole, systole_fraction(beat))
    times = tuple(float(number(t)) for t in warped.t_fraction)
    return dataclasses.replace(beat, pressure_mmhg=new, t_fraction=times)


def apply(ds: DataSet, theta: dict[str, float]) -> DataSet:
    """A copy of ``ds`` with the parameters set (relative scales apply to ``ds``'s values)."""
    b = dict(ds.blocks)
    venous_total = sum(b[n].c_m3_per_pa for n in ("capillaries", "veins_1", "veins_2"))
    cap_c = units.compliance_ml_per_pa_to_si(theta["capillaries_c"])
    rest = venous_total - cap_c
    b["capillaries"] = dataclasses.replace(
        b["capillaries"], r_pa_s_per_m3=units.resistance_pa_s_per_ml_to_si(theta["capillaries_r"]), c_m3_per_pa=cap_c)
    for name, share in zip(("veins_1", "veins_2"), VENOUS_SPLIT):
        b[name] = dataclasses.replace(b[name], r_pa_s_per_m3=b[name].r_pa_s_per_m3 * theta["veins_r_scale"],
                                      c_m3_per_pa=rest * share)
    for name in ("pulm_arteries", "pulm_capillaries", "pulm_veins"):
        b[name] = dataclasses.replace(b[name], r_pa_s_per_m3=b[name].r_pa_s_per_m3 * theta["pulm_r_scale"])
    params = dict(ds.parameters)
    params["stressed_volume"] = dataclasses.replace(params["stressed_volume"], value=theta["stressed_volume"])
    beats = {"left": _rescale(ds.beats["left"], theta["lv_start"], theta["lv_peak"], theta["systole_fraction"]),
             "right": _rescale(ds.beats["right"], theta["rv_start"], theta["rv_peak"], theta["systole_fraction"])}
    return dataclasses.replace(ds, blocks=b, parameters=params, beats=beats)


def evaluate(ds: DataSet, options: Options = Options()) -> dict:
    """Steady-state metrics of a data set (no files published)."""
    from generator.simulation.solution import simulate

    return simulate(Model(ds, options)).summary


@dataclasses.dataclass(frozen=True)
class PaperResiduals:
    """The paper fit's residuals of scaled parameters ``z``: a module-level value (picklable),
    so that the Jacobian's columns can run in worker processes or on a Dask cluster."""

    ds: DataSet
    x0: tuple[float, ...]
    scale: tuple[float, ...]
    goals: tuple[tuple[str, float, float], ...]

    def __call__(self, z: np.ndarray) -> np.ndarray:
        theta = dict(zip(PARAMETERS, z * np.array(self.scale)))
        m = evaluate(apply(self.ds, theta))
        r = [FIT_WEIGHT.get(key, 1.0) * (m[key] - target) / tol for key, target, tol in self.goals]
        reg = [REGULARISATION * math.log(max(abs(z[i] * self.scale[i]), 1e-9) / max(abs(self.x0[i]), 1e-9))
               if not PARAMETERS[i].endswith(("start", "peak", "fraction")) else 0.0 for i in range(len(z))]
        return np.array(r + reg)


def _progress(log, every: int):
    """least_squares' callback: the cost every ``every`` iterations (in this process; the
    residual functions themselves run wherever the executor sends them)."""
    count = [0]

    def callback(intermediate_result) -> None:
        count[0] += 1
        if count[0] % every == 1:
            log(f"  iteration {count[0]}: cost {float(intermediate_result.cost):.4g}")
    return callback


def workers(ex):
    """A map-like callable for least_squares' ``workers``: the finite-difference Jacobian's
    columns as tasks of ``ex`` (``generator.run.executor``), in order; None runs them here."""
    if ex is None:
        return None
    return lambda f, points: executors.map_items(ex, f, list(points))


def fit(ds: DataSet, max_evaluations: int = 400, log=print, ex=None) -> tuple[dict[str, float], dict]:
    """Least squares from the data's values; the Jacobian's columns on the executor ``ex``
    (the same numbers as serially: the same points, each evaluated alone)."""
    from scipy.optimize import least_squares

    start = current(ds)
    x0 = np.array([start[p] for p in PARAMETERS])
    scale = np.array([max(abs(start[p]), 1.0) if p.endswith(("start", "peak")) else abs(start[p])
                      for p in PARAMETERS])
    lo = np.array([BOUNDS[p][0] for p in PARAMETERS]) / scale
    hi = np.array([BOUNDS[p][1] for p in PARAMETERS]) / scale
    residuals = PaperResiduals(ds, tuple(x0.tolist()), tuple(scale.tolist()), tuple(targets()))
    with executors.kept(ex) as ex:
        sol = least_squares(residuals, x0 / scale, bounds=(lo, hi), diff_step=DIFF_STEP, x_scale=1.0,
                            max_nfev=max_evaluations, workers=workers(ex), callback=_progress(log, 10))
    theta = dict(zip(PARAMETERS, (sol.x * scale).tolist()))
    return theta, evaluate(apply(ds, theta))


def write(ds: DataSet, theta: dict[str, float], data_dir: Path) -> list[Path]:
    """Write the fitted values into the data files, with their provenance."""
    new = apply(ds, theta)
    written = []
    # blocks.csv: update the fitted rows
    path = data_dir / "blocks.csv"
    rows = list(csv.DictReader(io.StringIO(reading.read_text(path, MAX_FILE_BYTES))))
    fitted = {"capillaries": "R and C", "veins_1": "R (and C by the venous ratio)",
              "veins_2": "R (and C by the venous ratio)", "pulm_arteries": "R", "pulm_capillaries": "R",
              "pulm_veins": "R"}
    for row in rows:
        name = row["block"]
        if name in fitted:
            blk = new.blocks[name]
            row["r_pa_s_per_ml"] = number(float(number(units.resistance_si_to_pa_s_per_ml(blk.r_pa_s_per_m3))))
            row["c_ml_per_pa"] = number(float(number(units.compliance_si_to_ml_per_pa(blk.c_m3_per_pa))))
            row["source"] = with_provenance(row["source"], f"{fitted[name]} {PROVENANCE}")
    written.append(_write_csv(path, rows))
    # model.csv: stressed volume
    path = data_dir / "model.csv"
    rows = list(csv.DictReader(io.StringIO(reading.read_text(path, MAX_FILE_BYTES))))
    for row in rows:
        if row["parameter"] == "stressed_volume":
            row["value"] = number(round(theta["stressed_volume"], 3))
            row["source"] = PROVENANCE
    written.append(_write_csv(path, rows))
    # ventricle_sources.csv: rescaled beats
    path = data_dir / "ventricle_sources.csv"
    rows = list(csv.DictReader(io.StringIO(reading.read_text(path, MAX_FILE_BYTES))))
    index = {"left": 0, "right": 0}
    for row in rows:
        chamber = row["chamber"]
        row["pressure_mmhg"] = number(new.beats[chamber].pressure_mmhg[index[chamber]])
        row["t_fraction"] = number(new.beats[chamber].t_fraction[index[chamber]])
        index[chamber] += 1
        row["source"] = with_provenance(row["source"], f"scale {PROVENANCE}")
    written.append(_write_csv(path, rows))
    return written


def _write_csv(path: Path, rows: list[dict]) -> Path:
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    atomic_write_text(path, out.getvalue())
    return path


def report(m: dict) -> str:
    lines = [f"{'target':<24}{'simulated':>11}{'paper':>9}{'tolerance':>11}"]
    for key, target, tol in targets():
        ok = "ok" if abs(m[key] - target) <= tol else "OUTSIDE"
        lines.append(f"{key:<24}{m[key]:>11.2f}{target:>9.1f}{'±' + format(tol, 'g'):>11}  {ok}")
    return "\n".join(lines)


def main(data_dir: Path, write_files: bool, log=print, ex=None) -> int:
    ds = load(data_dir)
    log("start:\n" + report(evaluate(ds)))
    theta, m = fit(ds, log=log, ex=ex)
    log("fitted parameters: " + ", ".join(f"{k} = {v:.6g}" for k, v in theta.items()))
    log("result:\n" + report(m))
    if write_files:
        for p in write(ds, theta, Path(data_dir)):
            log(f"wrote {p}")
    return 0


# --- the physiological model: generator/studies/physio_fit.py ---------------------------------

def main_physiological(data_dir: Path, write_files: bool, log=print, ex=None) -> int:
    from generator.studies import physio_fit

    return physio_fit.main(data_dir, write_files, log=log, ex=ex)


#: ``hemospice calibrate --model <name>``: the calibration of each variant
CALIBRATIONS = {"paper": main, "physiological": main_physiological}
