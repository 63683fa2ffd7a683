"""The physiological model's targets: what it is held to, and how a summary is read against it.

Targets (data/physiological/targets.csv): each a band [low, high] with its citation, and the
value a fit aims at (``fit_value``, inside the band); ``VALUES`` reads each from a summary.json.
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

TARGETS_FILE = resources.PHYSIOLOGICAL_DIR / "targets.csv"
TARGET_COLUMNS = BAND_COLUMNS


def load_targets(path: Path | str = TARGETS_FILE) -> list[Band]:
    """The model's target bands, each a target of ``VALUES``."""
    return load_bands(path, VALUES)


def _root_difference(site: str, key: str):
    """A site's systolic or mean pressure minus the aortic root's."""
    return lambda s: s["tree_pressure_mmhg"][site][key] - s["tree_pressure_mmhg"][ROOT_SITE][key]


def impedance_band(s: dict) -> tuple[list[float], list[float]]:
    """Modulus and phase of the aortic input impedance at the harmonics within FLAT_BAND_HZ."""
    z = s["aortic_input_impedance"]
    keep = [i for i, f in enumerate(z["frequency_hz"]) if FLAT_BAND_HZ[0] <= f <= FLAT_BAND_HZ[1]]
    return [z["modulus_mmhg_s_per_ml"][i] for i in keep], [z["phase_deg"][i] for i in keep]


def _modulus_spread(s: dict) -> float:
    """The largest relative departure of |Z| from its mean over FLAT_BAND_HZ."""
    m, _ = impedance_band(s)
    mean = sum(m) / len(m)
    return max(abs(x / mean - 1) for x in m)


ROOT_SITE = "ascending_aorta"
FLAT_BAND_HZ = (5.0, 12.0)  # the impedance's modulus flat and its phase near zero here (issue 19)
VALUES = {  # target -> its value in a summary (summary.json)
    "aorta_systolic_mmhg": lambda s: s["aorta_systolic_mmhg"],
    "aorta_diastolic_mmhg": lambda s: s["aorta_diastolic_mmhg"],
    "aortic_root_systolic_mmhg": lambda s: s["aortic_root_systolic_mmhg"],
    "aortic_root_diastolic_mmhg": lambda s: s["aortic_root_diastolic_mmhg"],
    "aortic_root_mean_mmhg": lambda s: s["aortic_root_mean_mmhg"],
    "lv_max_mmhg": lambda s: s["lv_max_mmhg"],
    "lv_min_mmhg": lambda s: s["lv_min_mmhg"],
    "rv_max_mmhg": lambda s: s["rv_max_mmhg"],
    "rv_min_mmhg": lambda s: s["rv_min_mmhg"],
    "cardiac_output_ml_s": lambda s: s["cardiac_output_ml_s"],
    "heart_rate_measured_hz": lambda s: 1.0 / s["measured_period_s"],
    "characteristic_impedance_mmhg_s_per_ml": lambda s: s["aortic_input_impedance"]["zc_mmhg_s_per_ml"],
    "input_resistance_mmhg_s_per_ml": lambda s: s["aortic_input_impedance"]["z0_mmhg_s_per_ml"],
    "impedance_modulus_spread_5_12_hz": _modulus_spread,
    "impedance_max_abs_phase_5_12_hz_deg": lambda s: max(abs(x) for x in impedance_band(s)[1]),
    "pwv_cf_m_s": lambda s: s.get("pwv_cf_m_s"),
    "pwv_arch_m_s": lambda s: s["regional_pwv"]["arch"]["pwv_m_s"],
    "pwv_thoracic_m_s": lambda s: s["regional_pwv"]["thoracic"]["pwv_m_s"],
    "pwv_abdominal_m_s": lambda s: s["regional_pwv"]["abdominal"]["pwv_m_s"],
    "pwv_leg_m_s": lambda s: s["regional_pwv"]["leg"]["pwv_m_s"],
    "pwv_arm_m_s": lambda s: s["regional_pwv"]["arm"]["pwv_m_s"],
    "amplification_radial_systolic_mmhg": lambda s: s["amplification_mmhg"]["radial"]["systolic_mmhg"],
    "amplification_radial_mean_mmhg": lambda s: s["amplification_mmhg"]["radial"]["mean_mmhg"],
    "brachial_minus_root_systolic_mmhg": _root_difference("brachial", "systolic_mmhg"),
    "radial_minus_root_mean_mmhg": _root_difference("radial", "mean_mmhg"),
    "femoral_minus_root_systolic_mmhg": _root_difference("common_femoral", "systolic_mmhg"),
    "ankle_minus_root_mean_mmhg": lambda s: min(_root_difference(k, "mean_mmhg")(s) for k in
                                                ("posterior_tibial", "anterior_tibial")),
    "ankle_brachial_index": lambda s: s["ankle_brachial_index"],
    "common_carotid_mean_flow_ml_s": lambda s: s["artery_flow_ml_s"]["common_carotid"]["mean_ml_s"],
    "common_carotid_min_flow_ml_s": lambda s: s["artery_flow_ml_s"]["common_carotid"]["min_ml_s"],
    "brachial_mean_flow_ml_s": lambda s: s["artery_flow_ml_s"]["brachial"]["mean_ml_s"],
    "common_femoral_mean_flow_ml_s": lambda s: s["artery_flow_ml_s"]["common_femoral"]["mean_ml_s"],
    "lv_ejection_fraction": lambda s: s.get("lv_ejection_fraction"),
    "lv_edv_ml": lambda s: s.get("lv_edv_ml"),
    "rv_edv_ml": lambda s: s.get("rv_edv_ml"),
    "rv_ejection_fraction": lambda s: (None if s.get("rv_edv_ml") is None else
                                       (s["rv_edv_ml"] - s["rv_esv_ml"]) / s["rv_edv_ml"]),
    "rv_minus_lv_edv_ml": lambda s: None if s.get("rv_edv_ml") is None else s["rv_edv_ml"] - s["lv_edv_ml"],
    "peak_aortic_flow_ml_s": lambda s: s["peak_aortic_flow_ml_s"],
    "ejection_time_s": lambda s: s["ejection_time_s"],
    "right_atrium_mean_mmhg": lambda s: s["mean_pressure_mmhg"]["right_atrium"],
    "left_atrium_mean_mmhg": lambda s: s["mean_pressure_mmhg"]["left_atrium"],
    "pulmonary_artery_mean_mmhg": lambda s: s["mean_pressure_mmhg"]["pulmonary_artery"],
    "aortic_root_peaks": lambda s: float(s["aortic_root_peaks"]),
    "incisura_depth_mmhg": lambda s: s["incisura"]["depth_mmhg"] or 0.0,
}


def value(summary: dict, name: str) -> float | None:
    v = VALUES[name](summary)
    return None if v is None else float(v)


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
