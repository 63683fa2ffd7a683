"""Calibration of the physiological model: data/physiological/targets.csv and the flow shares.

    hemospice calibrate --model physiological [--write] [--jobs N]

What is fitted (``KNOBS``), each within bounds: the stressed volume; the beds' common resistance and
compliance scales; both ventricles' Ees and Emin, and common scales of their contraction and
relaxation times and of the relaxation's steepness (Mynard's tau1, tau2, m2); the pulmonary
resistances; the regional wave speeds of the elements (wave_speeds.csv sets Young's modulus from
them; the targets are the simulated foot-to-foot speeds, which run a little faster). The flow
shares are not least-squares residuals: before the fit, ``match_shares`` scales each group's bed
resistances by its simulated over its reference share (a bed's flow goes as its conductance),
which converges in a few runs; the trunk beds, which have no reference, take what the others leave.

The fit: scipy.optimize.least_squares (trust region, finite differences) on, for every target of
targets.csv but the ones that are counts or checks (``NOT_FITTED``), its distance from the inner 80 %
of its band plus a fifth of its distance from its fit value, both over the half-band, the impedance's flatness as one residual per harmonic in 5-12 Hz
(phase / 15 degrees, modulus / mean - 1 over 0.2), the dicrotic rise where it is short of
``DICROTIC_RISE_MMHG_S`` (the incisura is a check; this is its smooth stand-in), and a weak pull of
each knob toward its start (``REGULARISATION`` x log(value / start)) that makes the under-determined
fit unique. Each evaluation is one periodic steady state. ``write`` puts the values into the data
files with the provenance ``PROVENANCE``; every target is reported, met or not (docs/physiology.md).
"""

from __future__ import annotations

import csv
import dataclasses
import io
import math
from pathlib import Path

import numpy as np

from generator.errors import HemospiceError
from generator.io import reading
from generator.io.csvschema import MAX_FILE_BYTES
from generator.io.files import atomic_write_text, number
from generator.model import units
from generator.model.data import DataSet, row_wave_speed, load
from generator.model.model import Model
from generator.model.options import Options
from generator.run import executor as executors
from generator.studies.calibrate import DIFF_STEP, _progress, _write_csv, with_provenance, workers

PROVENANCE = ("calibrated to the physiological targets (data/physiological/targets.csv, "
              "data/physiological/flow_groups.csv) by `hemospice calibrate --model physiological`")
# regions whose wave speed is one knob: the rows of wave_speeds.csv they set
SPEED_ROWS = {
    "speed_arch": ("asc_aorta",),
    "speed_thoracic": ("thoracic_aorta",),
    "speed_abdominal": ("abdominal_aorta_1", "abdominal_aorta_2"),
    "speed_iliac": ("r_common_iliac",),
    "speed_leg": ("r_femoral", "r_profundis", "r_ant_tibial_prox", "r_ant_tibial", "r_post_tibial", "r_peroneal"),
    "speed_arm": ("r_brachial", "l_brachial", "r_radial", "r_ulnar", "l_radial", "l_ulnar"),
}
PULMONARY = ("pulm_arteries", "pulm_capillaries", "pulm_veins")
# knob: (low, high) bounds; the speeds' bounds are the measured bands they are fitted within
# (targets.csv sources); the relative knobs start at 1
BOUNDS = {
    "stressed_volume": (300.0, 4000.0), "bed_resistance_scale": (0.3, 3.0), "bed_compliance_scale": (0.2, 5.0),
    "lv_ees": (0.5, 6.0), "lv_emin": (0.02, 0.3), "rv_ees": (0.1, 3.0), "rv_emin": (0.01, 0.2),
    "contraction_scale": (0.7, 1.5), "relaxation_scale": (0.7, 1.5), "relaxation_steepness": (0.5, 3.0),
    "pulm_r_scale": (0.3, 3.0),
    "speed_arch": (3.0, 6.5), "speed_thoracic": (3.5, 7.5), "speed_abdominal": (4.0, 8.5), "speed_iliac": (5.0, 11.0),
    "speed_leg": (5.0, 12.0), "speed_arm": (6.0, 14.0),
}
KNOBS = tuple(BOUNDS)
RELATIVE = ("contraction_scale", "relaxation_scale", "relaxation_steepness", "pulm_r_scale")
BAND_MARGIN = 0.1  # a target's residual grows once it leaves the inner 80 % of its band
FIT_VALUE_WEIGHT = 0.2  # and, weakly, with its distance from the fit value (which makes the fit unique)
FAILED_TARGET = 10.0  # the residual of a target the run could not compute (no PWV foot found, say)
NOT_FITTED = ("heart_rate_measured_hz", "aortic_root_peaks", "incisura_depth_mmhg",
              "impedance_modulus_spread_5_12_hz", "impedance_max_abs_phase_5_12_hz_deg")
# the incisura is a check (a notch of 0.1 mmHg or not); the fit sees it through the dicrotic rise, the
# steepest rise of the root pressure after the end of ejection, pulled up to DICROTIC_RISE_MMHG_S
DICROTIC_RISE_MMHG_S = 50.0
FLAT_PHASE_DEG = 15.0
FLAT_MODULUS = 0.2
REGULARISATION = 0.05
SHARE_ROUNDS = 2
FAILED_RESIDUAL = 10.0


def _speed_of(ds: DataSet):
    return row_wave_speed(ds.density_kg_m3, ds.viscosity_pa_s, ds.parameters["heart_rate"].value, ds.inertance)


def _row(ds: DataSet, name: str):
    return next(v.properties for v in ds.vessels if v.properties.vessel == name)


def current(ds: DataSet) -> dict[str, float]:
    """The knobs' values in ``ds`` (the relative ones: 1)."""
    e, p, mmhg = ds.elastance, ds.parameters, units.elastance_si_to_mmhg_per_ml
    speed = _speed_of(ds)
    out = {"stressed_volume": p["stressed_volume"].value, "bed_resistance_scale": p["bed_resistance_scale"].value,
           "bed_compliance_scale": p["bed_compliance_scale"].value,
           "lv_ees": mmhg(e["left"].ees_pa_per_m3), "lv_emin": mmhg(e["left"].emin_pa_per_m3),
           "rv_ees": mmhg(e["right"].ees_pa_per_m3), "rv_emin": mmhg(e["right"].emin_pa_per_m3)}
    for knob, rows in SPEED_ROWS.items():
        out[knob] = speed(_row(ds, rows[0]))
    out.update({k: 1.0 for k in RELATIVE})
    return out


def apply(ds: DataSet, theta: dict[str, float]) -> DataSet:
    """``ds`` with the knobs set (relative knobs act on ``ds``'s own values)."""
    params = dict(ds.parameters)
    for name in ("stressed_volume", "bed_resistance_scale", "bed_compliance_scale"):
        params[name] = dataclasses.replace(params[name], value=float(theta[name]))
    si = units.elastance_mmhg_per_ml_to_si
    elastance = {c: dataclasses.replace(e, ees_pa_per_m3=si(theta[f"{c[0]}v_ees"]), emin_pa_per_m3=si(theta[f"{c[0]}v_emin"]),
                                        tau1_s=e.tau1_s * theta["contraction_scale"],
                                        tau2_s=e.tau2_s * theta["relaxation_scale"], m2=e.m2 * theta["relaxation_steepness"])
                 for c, e in ds.elastance.items()}
    blocks = dict(ds.blocks)
    for name in PULMONARY:
        blocks[name] = dataclasses.replace(blocks[name], r_pa_s_per_m3=blocks[name].r_pa_s_per_m3 * theta["pulm_r_scale"])
    speed = _speed_of(ds)
    moduli = {}
    for knob, rows in SPEED_ROWS.items():
        for name in rows:
            row = _row(ds, name)
            moduli[name] = row.modulus_pa * (theta[knob] / speed(row)) ** 2
    vessels = tuple(dataclasses.replace(v, properties=dataclasses.replace(v.properties, modulus_pa=moduli[v.properties.vessel]))
                    if v.properties.vessel in moduli else v for v in ds.vessels)
    return dataclasses.replace(ds, parameters=params, elastance=elastance, blocks=blocks, vessels=vessels)


def evaluate(ds: DataSet) -> dict:
    """The steady-state summary of a physiological data set (nothing written)."""
    from generator.simulation.solution import simulate

    return simulate(Model(ds, Options(convention="consistent"))).summary


def residuals(summary: dict, bands) -> list[float]:
    """(simulated - fit value) / half band of every fitted target, then the impedance's flatness
    over 5-12 Hz harmonic by harmonic, and the dicrotic rise where it falls short."""
    from generator.studies import physiological_targets as physiology

    out = []
    for b in bands:
        if b.name in NOT_FITTED:
            continue
        v = physiology.value(summary, b.name)
        half = (b.high - b.low) / 2
        if v is None:
            out.append(FAILED_TARGET)
            continue
        # outside the band's inner part: the distance to it; inside, only a weak pull to the fit value
        inner = (b.low + BAND_MARGIN * 2 * half, b.high - BAND_MARGIN * 2 * half)
        out.append((v - min(max(v, inner[0]), inner[1])) / half + FIT_VALUE_WEIGHT * (v - b.fit_value) / half)
    modulus, phase = physiology.impedance_band(summary)
    mean = sum(modulus) / len(modulus)
    out += [p / FLAT_PHASE_DEG for p in phase] + [(m / mean - 1) / FLAT_MODULUS for m in modulus]
    rise = summary.get("dicrotic_rise_mmhg_s")
    out.append(0.0 if rise is None else min(0.0, rise - DICROTIC_RISE_MMHG_S) / DICROTIC_RISE_MMHG_S)
    return out


@dataclasses.dataclass(frozen=True)
class Residuals:
    """The fit's residuals of relative knobs ``z`` (picklable: the Jacobian's columns may run in
    worker processes or on a Dask cluster)."""

    ds: DataSet
    x0: tuple[float, ...]
    bands: tuple
    size: int

    def theta(self, z: np.ndarray) -> dict[str, float]:
        return dict(zip(KNOBS, (np.asarray(z) * np.array(self.x0)).tolist()))

    def __call__(self, z: np.ndarray) -> np.ndarray:
        try:
            r = residuals(evaluate(apply(self.ds, self.theta(z))), self.bands)
        except HemospiceError:  # a failed point is a large residual, not a failed fit
            r = [FAILED_RESIDUAL] * self.size
        reg = [REGULARISATION * math.log(max(float(x), 1e-9)) for x in z]
        return np.array(list(r) + reg)


def match_shares(ds: DataSet, summary: dict) -> DataSet:
    """One fixed-point step of the flow shares: each group's beds' resistances times its simulated
    over its reference share (data/physiological/flow_groups.csv)."""
    factor = {}
    for g in ds.flow_groups:
        ratio = summary["flow_share_percent"][g.name] / g.reference_share_percent
        for member in g.members:
            factor[member] = ratio
    beds = tuple(dataclasses.replace(b, r1_pa_s_per_m3=b.r1_pa_s_per_m3 * factor[b.name],
                                     r2_pa_s_per_m3=b.r2_pa_s_per_m3 * factor[b.name]) if b.name in factor else b
                 for b in ds.beds)
    return dataclasses.replace(ds, beds=beds)


MAX_EVALUATIONS = 30  # least_squares' steps a round (each with a Jacobian of len(KNOBS) runs)


def fit(ds: DataSet, bands, rounds: int = SHARE_ROUNDS, max_evaluations: int = MAX_EVALUATIONS, log=print, ex=None):
    """Shares matched, then the least-squares fit, ``rounds`` times; returns the fitted data set
    (knobs applied, bed resistances matched), its knobs and its summary."""
    from scipy.optimize import least_squares

    with executors.kept(ex) as ex:
        for r in range(rounds):
            for _ in range(2):
                ds = match_shares(ds, evaluate(ds))
            start = current(ds)
            x0 = np.array([start[k] for k in KNOBS])
            lo = np.array([BOUNDS[k][0] for k in KNOBS]) / x0
            hi = np.array([BOUNDS[k][1] for k in KNOBS]) / x0
            size = len(residuals(evaluate(ds), bands))
            res = Residuals(ds, tuple(x0.tolist()), tuple(bands), size)
            sol = least_squares(res, np.ones(len(x0)), bounds=(np.minimum(lo, 1 - 1e-9), np.maximum(hi, 1 + 1e-9)),
                                diff_step=DIFF_STEP, max_nfev=max_evaluations, workers=workers(ex),
                                callback=_progress(log, 5))
            ds = apply(ds, res.theta(sol.x))
            log(f"round {r + 1}: cost {float(sol.cost):.4g} after {sol.nfev} evaluations")
    return ds, evaluate(ds)


# --- writing the fitted data set into data/physiological/ -------------------------------------

def _rows(path: Path) -> list[dict]:
    return list(csv.DictReader(io.StringIO(reading.read_text(path, MAX_FILE_BYTES))))


def _fitted(source: str, what: str = "") -> str:
    """``source`` with this calibration's sentence in place of any earlier one (``calibrate.with_provenance``)."""
    return with_provenance(source, f"{what} {PROVENANCE}".strip())


def write(fitted: DataSet, folder: Path) -> list[Path]:
    """The fitted data set's knobs and bed resistances into the files of ``folder``."""
    written = []
    theta = current(fitted)
    rows = _rows(folder / "model.csv")
    for row in rows:
        if row["parameter"] in ("stressed_volume", "bed_resistance_scale", "bed_compliance_scale"):
            row["value"] = number(round(theta[row["parameter"]], 6))
            row["source"] = _fitted(row["source"])
    written.append(_write_csv(folder / "model.csv", rows))
    rows = _rows(folder / "elastance.csv")
    el = fitted.elastance
    for row in rows:
        e = el[row["chamber"]]
        values = {"Ees": units.elastance_si_to_mmhg_per_ml(e.ees_pa_per_m3),
                  "Emin": units.elastance_si_to_mmhg_per_ml(e.emin_pa_per_m3),
                  "tau1": e.tau1_s * fitted.parameters["heart_rate"].value,
                  "tau2": e.tau2_s * fitted.parameters["heart_rate"].value, "m2": e.m2}
        if row["parameter"] in values:
            row["value"] = number(round(values[row["parameter"]], 6))
            row["source"] = _fitted(row["source"])
    written.append(_write_csv(folder / "elastance.csv", rows))
    rows = _rows(folder / "blocks.csv")
    for row in rows:
        if row["block"] in PULMONARY:
            row["r_pa_s_per_ml"] = number(float(number(units.resistance_si_to_pa_s_per_ml(
                fitted.blocks[row["block"]].r_pa_s_per_m3))))
            row["source"] = _fitted(row["source"])
    written.append(_write_csv(folder / "blocks.csv", rows))
    rows = _rows(folder / "wave_speeds.csv")
    speed_knob = {name: knob for knob, names in SPEED_ROWS.items() for name in names}
    for row in rows:
        if row["vessel"] in speed_knob:
            row["wave_speed_m_s"] = number(round(theta[speed_knob[row["vessel"]]], 4))
            row["source"] = _fitted(row["source"])
    written.append(_write_csv(folder / "wave_speeds.csv", rows))
    rows = _rows(folder / "beds.csv")
    beds = {b.name: b for b in fitted.beds}
    for row in rows:
        b = beds[row["bed"]]
        r1 = number(float(number(units.resistance_si_to_pa_s_per_ml(b.r1_pa_s_per_m3))))
        r2 = number(float(number(units.resistance_si_to_pa_s_per_ml(b.r2_pa_s_per_m3))))
        if (r1, r2) != (number(float(row["r1_pa_s_per_ml"])), number(float(row["r2_pa_s_per_ml"]))):
            row["r1_pa_s_per_ml"], row["r2_pa_s_per_ml"] = r1, r2  # matched to its share: C stays 0.227 s / R2
            row["c_ml_per_pa"] = number(float(number(units.compliance_si_to_ml_per_pa(b.c_m3_per_pa))))
            row["source"] = _fitted(row["source"], "R1 and R2") + " (matched to the reference share)"
    written.append(_write_csv(folder / "beds.csv", rows))
    return written


def main(data_dir: Path, write_files: bool, log=print, ex=None, max_evaluations: int = MAX_EVALUATIONS,
         rounds: int = SHARE_ROUNDS) -> int:
    from generator.studies import physiological_targets as physiology

    folder = Path(data_dir) / "physiological"
    ds = load(data_dir, overlay=folder)
    bands = physiology.load_targets(folder / "targets.csv")
    log("start: " + ", ".join(f"{k} = {v:.4g}" for k, v in current(ds).items()))
    fitted, summary = fit(ds, bands, log=log, ex=ex, max_evaluations=max_evaluations, rounds=rounds)
    log("fitted: " + ", ".join(f"{k} = {v:.6g}" for k, v in current(fitted).items()))
    for b, v, ok in physiology.rows(summary, bands):
        log(f"  {b.name:<42}{'-' if v is None else format(v, '.4g'):>10}  [{b.low:g}, {b.high:g}]  {'ok' if ok else 'OUTSIDE'}")
    for name, sim, ref, ok in physiology.share_rows(summary, fitted.flow_groups):
        log(f"  share {name:<36}{sim:>10.2f}  ref {ref:g}  {'ok' if ok else 'OUTSIDE'}")
    if write_files:
        for p in write(fitted, folder):
            log(f"wrote {p}")
    return 0
