"""A summary (summary.json) read by the name of a target: ``VALUES``, target -> its value, for the
targets of data/physiological/targets.csv and data/paper_targets.csv and the key numbers the views show
(``simulation.display.KEY_NUMBERS``: the notebook's table and the interactive page's). Here, below the
views and the studies (``studies.physiological_targets``: the bands, the fit), so both read one list.
"""

from __future__ import annotations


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
    "aorta_mean_mmhg": lambda s: s["aorta_mean_mmhg"],
    "aortic_root_systolic_mmhg": lambda s: s["aortic_root_systolic_mmhg"],
    "aortic_root_diastolic_mmhg": lambda s: s["aortic_root_diastolic_mmhg"],
    "aortic_root_mean_mmhg": lambda s: s["aortic_root_mean_mmhg"],
    "lv_max_mmhg": lambda s: s["lv_max_mmhg"],
    "lv_min_mmhg": lambda s: s["lv_min_mmhg"],
    "rv_max_mmhg": lambda s: s["rv_max_mmhg"],
    "rv_min_mmhg": lambda s: s["rv_min_mmhg"],
    "cardiac_output_ml_s": lambda s: s["cardiac_output_ml_s"],
    "stroke_volume_ml": lambda s: s["stroke_volume_ml"],
    "heart_rate_hz": lambda s: s["heart_rate_hz"],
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


def shown(summary: dict, name: str) -> float | None:
    """``value``, or None where the summary cannot give it (a metric this tree or model lacks, an older
    summary): what a view shows, never an error."""
    try:
        return value(summary, name)
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        return None
