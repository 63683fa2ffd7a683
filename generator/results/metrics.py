"""Metrics of one steady beat, and results/summary.json (schema: docs/summary-schema.md).

Per vessel (at its pressure node, ``Layout.vessel_node``): systolic = max,
diastolic = min, mean = time average, pulse = systolic - diastolic, mean flow =
time average of its first compartment's inductor current.

Heart: LV/RV max and min; per valve the forward volume (integral of positive
flow), the regurgitant volume (integral of negative flow, as a positive number)
and their ratio, the regurgitant fraction; net cardiac output = mean aortic
valve flow; stroke volume = net aortic volume per beat.

Dicrotic wave: the ascending-aortic pressure has two peaks when, within the
beat, it has at least two local maxima whose prominence is at least
``PEAK_PROMINENCE_MMHG``.

What a physiologist reads (``physiology_metrics``; docs/summary-schema.md):
    EDV, ESV, EF       largest and smallest left-ventricular volume, (EDV - ESV) / EDV; only
                       where the ventricle knows its absolute volume (elastance ventricles),
                       null for the paper model's stressed volume
    peak aortic flow   largest aortic valve flow; ejection time: how long the aortic valve flow
                       stays above EJECTION_FRACTION_OF_PEAK of its peak
    cf-PWV             carotid-femoral pulse wave velocity, foot to foot: the foot of a wave is
                       where the tangent at its steepest rise meets the level of the minimum
                       before it (intersecting tangents); path length = the difference of the
                       two sites' distances from the aortic valve along the tree
    amplification      systolic (and mean) pressure at the radial, brachial and anterior tibial
                       sites minus the ascending aorta's
    incisura           the dicrotic notch: a local minimum of the aortic root pressure with a
                       prominence of at least INCISURA_PROMINENCE_MMHG within INCISURA_WINDOW_S
                       of the end of ejection
    flow shares        each bed's mean flow and each group of data/flow_groups.csv as % of the output
    input impedance    (physiological model) the aortic root pressure over the aortic valve flow by
                       harmonic of the beat (``input_impedance``): modulus and phase, Z0 = mean
                       pressure / mean flow, Zc = the mean modulus of harmonics ZC_HARMONICS, and the
                       first frequency where the phase crosses zero from below
"""

from __future__ import annotations

import json
import math

import numpy as np

from generator._version import __version__
from generator.model import data, units
from generator.results.waveforms import Waveforms

PEAK_PROMINENCE_MMHG = 0.5
EJECTION_FRACTION_OF_PEAK = 0.01
SHARE_BAND = 0.20  # a flow share is compared with its reference within 20 % (relative; issue 12's band)
INCISURA_PROMINENCE_MMHG = 0.1
INCISURA_WINDOW_S = (-0.03, 0.08)  # around the end of ejection
IMPEDANCE_HARMONICS = 12  # reported: up to 14.6 Hz at 1.219 Hz, past the 5-12 Hz of the flatness check
ZC_HARMONICS = (4, 10)  # characteristic impedance: mean modulus of these harmonics (Murgo et al. 1980 average above ~4 Hz)
PWV_SITES = ("r_common_carotid", "r_common_iliac")  # carotid bifurcation; the femoral artery at the groin
AMPLIFICATION_SITES = {"radial": "r_radial", "brachial": "r_brachial", "ankle": "r_ant_tibial"}
AORTA = "asc_aorta"  # Table 1's root vessel; the aorta's metrics are read at a tree's root (root_vessel)
# Named sites of the physiological model (docs/physiology.md "Pressures along the tree"): the node
# whose pressure stands for each; a vessel's outlet unless a node is named
TREE_SITES = {"ascending_aorta": "aortic_root", "common_carotid": "r_common_carotid", "brachial": "r_brachial",
              "radial": "r_radial", "abdominal_aorta": "abdominal_aorta_2", "common_femoral": "r_common_iliac",
              "popliteal": "r_femoral", "posterior_tibial": "r_post_tibial", "anterior_tibial": "r_ant_tibial"}
ANKLE_SITES = ("r_post_tibial", "r_ant_tibial", "l_post_tibial", "l_ant_tibial")
ARM_SITES = ("r_brachial", "l_brachial")
# regional aortic wave speed, foot to foot: (from, to) sites along the aorta
REGIONAL_PWV = {"arch": ("aortic_root", "asc_aorta"), "thoracic": ("asc_aorta", "thoracic_aorta"),
                "abdominal": ("thoracic_aorta", "abdominal_aorta_2"),
                "leg": ("r_common_iliac", "r_ant_tibial"),  # groin to ankle (femoral-dorsalis pedis)
                "arm": ("r_brachial", "r_radial")}  # elbow to wrist (brachial-radial)
# named arteries' flows (the vessels whose inflow is that artery's flow; several add up)
ARTERY_FLOWS = {"common_carotid": ("r_common_carotid",), "internal_carotid": ("r_int_carotid",),
                "vertebral": ("r_vertebral_bed",),
                "external_carotid": ("r_ext_carotid",), "brachial": ("r_brachial",), "radial": ("r_radial",),
                "renal": ("r_renal",), "common_femoral": ("r_femoral", "r_profundis"),
                "superficial_femoral": ("r_femoral",), "profunda": ("r_profundis",),
                "popliteal": ("r_ant_tibial_prox", "r_post_tibial", "r_peroneal"),
                "thoracic_aorta": ("thoracic_aorta",), "infrarenal_aorta": ("abdominal_aorta_2",)}
VALVES = data.VALVES  # one list (generator/model/data.py)


def root_vessel(layout) -> str:
    """The vessel the aortic valve feeds: the one whose outlet is nearest the valve (every other vessel's
    outlet is farther by its own length); Table 1's ascending aorta, a user tree's root by any name
    (docs/trees.md)."""
    return min(layout.outlet_distance_m, key=layout.outlet_distance_m.get)


def _integral(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.trapezoid(y, t))


def _mean(y: np.ndarray, t: np.ndarray) -> float:
    return _integral(y, t) / float(t[-1] - t[0])


def peaks(y: np.ndarray, prominence: float = PEAK_PROMINENCE_MMHG) -> list[int]:
    """Indices of local maxima whose prominence (height above the higher of the two
    lowest points separating it from higher ground on either side) is >= prominence."""
    return [i for i, _ in prominent_maxima(y, prominence)]


def prominent_maxima(y: np.ndarray, prominence: float) -> list[tuple[int, float]]:
    """(index, prominence) of every local maximum with at least ``prominence``: the answer of
    ``scipy.signal.find_peaks(y, prominence=...)`` (a plateau's middle sample, its left one of
    two), which tests/results/test_metrics.py checks on the golden beats and on random signals.
    Written here because importing scipy.signal costs 0.75 s, twice the whole run of the
    paper model (docs/benchmark.md)."""
    x = np.asarray(y, dtype=float)
    n = len(x)
    out = []
    i = 1
    while i < n - 1:
        if x[i - 1] < x[i]:
            ahead = i + 1
            while ahead < n - 1 and x[ahead] == x[i]:
                ahead += 1
            if x[ahead] < x[i]:
                peak = (i + ahead - 1) // 2
                higher_left = np.nonzero(x[:peak] > x[peak])[0]
                higher_right = np.nonzero(x[peak + 1:] > x[peak])[0]
                lo = higher_left[-1] + 1 if len(higher_left) else 0
                hi = peak + 1 + higher_right[0] if len(higher_right) else n
                p = float(x[peak] - max(x[lo: peak + 1].min(), x[peak: hi].min()))
                if p >= prominence:
                    out.append((peak, p))
            i = ahead
        else:
            i += 1
    return out


def beat_metrics(w: Waveforms, layout, heart_rate_hz: float) -> dict:
    """Metrics of the beat held by ``w`` (one period, both ends included)."""
    t = w.time_s
    vessels = {}
    for vessel, node in layout.vessel_node.items():
        p = w.pressure(node)
        entry = {"node": node, "systolic_mmhg": float(p.max()), "diastolic_mmhg": float(p.min()),
                 "mean_mmhg": _mean(p, t), "pulse_mmhg": float(p.max() - p.min())}
        if vessel in layout.vessel_flow:
            q = w.flow(layout.vessel_flow[vessel])
            entry["mean_flow_ml_s"] = _mean(q, t)
            if layout.variant.tree_metrics:
                entry.update(min_flow_ml_s=float(q.min()), max_flow_ml_s=float(q.max()))
        vessels[vessel] = entry
    valves = {}
    for valve in VALVES:
        q = w.flow(layout.valve_meter[valve])
        fwd = _integral(np.clip(q, 0, None), t)
        back = -_integral(np.clip(q, None, 0), t)
        valves[valve] = {"forward_volume_ml": fwd, "regurgitant_volume_ml": back,
                         "net_volume_ml": fwd - back,
                         "regurgitant_fraction": back / fwd if fwd > 0 else math.inf}
    lv, rv = w.pressure("left_ventricle"), w.pressure("right_ventricle")
    aorta = w.pressure(layout.vessel_node[root_vessel(layout)])
    n_peaks = len(peaks(aorta))
    period = float(t[-1] - t[0])
    co = valves["aortic"]["net_volume_ml"] / period
    beds = {v: vessels[v]["mean_flow_ml_s"] for v in layout.terminal_vessels}
    summary = {
        "heart_rate_hz": heart_rate_hz,
        "aorta_systolic_mmhg": float(aorta.max()), "aorta_diastolic_mmhg": float(aorta.min()),
        "aorta_mean_mmhg": _mean(aorta, t), "aorta_peaks": n_peaks, "aorta_two_peaks": n_peaks >= 2,
        "lv_max_mmhg": float(lv.max()), "lv_min_mmhg": float(lv.min()),
        "rv_max_mmhg": float(rv.max()), "rv_min_mmhg": float(rv.min()),
        "cardiac_output_ml_s": co, "stroke_volume_ml": valves["aortic"]["net_volume_ml"],
        "right_cardiac_output_ml_s": valves["pulmonary"]["net_volume_ml"] / period,
        "valves": valves, "vessels": vessels, "terminal_bed_flow_ml_s": beds,
        "lv_volume_range_ml": float(np.ptp(w["volume:left_ventricle"])),
        "rv_volume_range_ml": float(np.ptp(w["volume:right_ventricle"])),
        "model": layout.model,
    }
    summary.update(physiology_metrics(w, layout, summary))
    summary["mean_pressure_mmhg"] = {name: _mean(w.pressure(name), t) for name in ("right_atrium", "left_atrium")}
    summary["mean_pressure_mmhg"]["pulmonary_artery"] = _mean(w.pressure("pulm_root"), t)
    return summary


def fourier_coefficients(t: np.ndarray, y: np.ndarray, harmonics: int) -> np.ndarray:
    """c_k = (1/T) integral of y(t) exp(-2 pi j k t / T) dt over one period, k = 0..harmonics, by the
    trapezoidal rule on the simulator's own time points (no resampling onto a grid)."""
    t0 = t - t[0]
    period = float(t0[-1])
    k = np.arange(harmonics + 1)[:, None]
    return np.trapezoid(y[None, :] * np.exp(-2j * np.pi * k * t0[None, :] / period), t0, axis=1) / period


def input_impedance(t: np.ndarray, pressure_mmhg: np.ndarray, flow_ml_s: np.ndarray,
                    harmonics: int = IMPEDANCE_HARMONICS) -> dict:
    """Input impedance Z_k = P_k / Q_k of one beat (mmHg s/ml) by harmonic k = 1..harmonics; Z0 is
    mean pressure / mean flow (zero pressure downstream: the total peripheral resistance seen from
    that site); Zc the mean modulus of harmonics ZC_HARMONICS; the phase's first zero crossing from
    below (interpolated linearly between harmonics), None when it stays negative or starts positive."""
    p, q = fourier_coefficients(t, pressure_mmhg, harmonics), fourier_coefficients(t, flow_ml_s, harmonics)
    z = p[1:] / q[1:]
    period = float(t[-1] - t[0])
    freq = np.arange(1, harmonics + 1) / period
    phase = np.degrees(np.angle(z))
    crossing = None
    for i in range(len(phase) - 1):
        if phase[i] < 0 <= phase[i + 1]:
            crossing = float(freq[i] + (freq[i + 1] - freq[i]) * -phase[i] / (phase[i + 1] - phase[i]))
            break
    lo, hi = ZC_HARMONICS
    return {"harmonic": list(range(1, harmonics + 1)), "frequency_hz": freq.tolist(),
            "modulus_mmhg_s_per_ml": np.abs(z).tolist(), "phase_deg": phase.tolist(),
            "z0_mmhg_s_per_ml": float((p[0] / q[0]).real), "zc_mmhg_s_per_ml": float(np.abs(z[lo - 1:hi]).mean()),
            "zc_harmonics": [lo, hi], "phase_zero_crossing_hz": crossing}


def foot_time_s(t: np.ndarray, p: np.ndarray, period_s: float) -> float:
    """Foot of the pressure wave of a periodic beat by intersecting tangents (module docstring);
    the beat is laid twice end to end so that a foot near the start of the beat is found."""
    tt = np.concatenate([t, t[1:] + period_s])
    pp = np.concatenate([p, p[1:]])
    dp = np.gradient(pp, tt)
    start = len(t) // 2
    i = start + int(np.argmax(dp[start: start + len(t)]))
    before = (tt >= tt[i] - 0.5 * period_s) & (tt <= tt[i])
    floor = float(pp[before].min())
    foot = tt[i] - (pp[i] - floor) / dp[i]
    return float(foot % period_s)


def physiology_metrics(w: Waveforms, layout, summary: dict) -> dict:
    """EDV, ESV, EF, ejection, cf-PWV, amplification, incisura, flow shares (module docstring)."""
    t = w.time_s
    period = float(t[-1] - t[0])
    out: dict = {}
    v = w["volume:left_ventricle"]
    if layout.ventricle_v0_ml:
        edv, esv = float(v.max()), float(v.min())
        out.update(lv_edv_ml=edv, lv_esv_ml=esv, lv_ejection_fraction=(edv - esv) / edv)
        rv = w["volume:right_ventricle"]
        out.update(rv_edv_ml=float(rv.max()), rv_esv_ml=float(rv.min()))
    else:
        out.update(lv_edv_ml=None, lv_esv_ml=None, lv_ejection_fraction=None, rv_edv_ml=None, rv_esv_ml=None)
    q = w.flow(layout.valve_meter["aortic"])
    peak = float(q.max())
    ejecting = q > EJECTION_FRACTION_OF_PEAK * peak
    i_peak = int(np.argmax(q))
    lo = i_peak
    while lo > 0 and ejecting[lo - 1]:
        lo -= 1
    hi = i_peak
    while hi < len(q) - 1 and ejecting[hi + 1]:
        hi += 1
    out.update(peak_aortic_flow_ml_s=peak, ejection_time_s=float(t[hi] - t[lo]))
    # carotid-femoral pulse wave velocity, foot to foot
    a, b = PWV_SITES
    if a in layout.vessel_node and b in layout.vessel_node:
        t0 = t - t[0]
        feet = [foot_time_s(t0, w.pressure(layout.vessel_node[s]), period) for s in PWV_SITES]
        delay = (feet[1] - feet[0]) % period
        distance = layout.outlet_distance_m[b] - layout.outlet_distance_m[a]
        out.update(pwv_cf_m_s=distance / delay if delay > 0 else None, pwv_cf_path_m=distance,
                   pwv_cf_delay_s=delay, pwv_cf_sites=list(PWV_SITES))
    # systolic amplification toward the periphery
    vessels = summary["vessels"]
    aorta = vessels[root_vessel(layout)]
    out["amplification_mmhg"] = {
        name: {"site": site, "systolic_mmhg": vessels[site]["systolic_mmhg"] - aorta["systolic_mmhg"],
               "mean_mmhg": vessels[site]["mean_mmhg"] - aorta["mean_mmhg"]}
        for name, site in AMPLIFICATION_SITES.items() if site in vessels}
    # the incisura: a notch in the aortic root pressure at the end of ejection
    root = w.pressure("aortic_root")
    t_end = t[hi]
    window = (t >= t_end + INCISURA_WINDOW_S[0]) & (t <= t_end + INCISURA_WINDOW_S[1])
    idx = np.nonzero(window)[0]
    notch = {"time_s": None, "pressure_mmhg": None, "depth_mmhg": None}  # null: no notch
    if len(idx) > 2:
        found = prominent_maxima(-root[idx], INCISURA_PROMINENCE_MMHG)
        if found:
            k, depth = max(found, key=lambda f: f[1])
            notch = {"time_s": float(t[idx[k]] - t[0]), "pressure_mmhg": float(root[idx[k]]),
                     "depth_mmhg": depth}
    out["incisura"] = notch
    out["aortic_root_peaks"] = len(peaks(root))
    out.update(aortic_root_systolic_mmhg=float(root.max()), aortic_root_diastolic_mmhg=float(root.min()),
               aortic_root_mean_mmhg=_mean(root, t), aortic_root_pulse_mmhg=float(root.max() - root.min()))
    if layout.variant.tree_metrics:
        out.update(tree_metrics(w, layout, root, q))
        # the steepest rise of the root pressure from the end of ejection to the window's end: positive
        # where the dicrotic wave lifts the pressure after the notch (a smooth measure for the fit)
        after = idx[t[idx] >= t_end]
        out["dicrotic_rise_mmhg_s"] = (float(np.max(np.gradient(root[after], t[after]))) if len(after) > 2 else None)
    # flows into the beds as shares of the output
    co = summary["cardiac_output_ml_s"]
    if layout.bed_meter:
        beds = {bed: _mean(w.flow(meter), t) for bed, meter in layout.bed_meter.items()}
        by_member = dict(beds)
        terminals = set(layout.terminal_vessels)
        by_member.update({layout.bed_attach[bed]: f for bed, f in beds.items() if layout.bed_attach[bed] in terminals})
    else:
        beds = dict(summary["terminal_bed_flow_ml_s"])
        by_member = dict(beds)
    out["bed_flow_ml_s"] = beds
    out["bed_flow_share_percent"] = {bed: 100 * f / co for bed, f in beds.items()}
    out["flow_share_percent"] = {g: 100 * sum(by_member.get(m, 0.0) for m in members) / co
                                 for g, members in layout.flow_groups.items()}
    missing = not_in_this_tree(layout)
    if missing:  # Table 1's tree lacks none: its summary has no such key
        out["not_in_this_tree"] = missing
    return out


def not_in_this_tree(layout) -> dict[str, str]:
    """The metrics a tree of other vessels (docs/trees.md) cannot give: metric key -> 'not in this tree: '
    and the named sites it lacks; empty for Table 1's tree (the summary then has no such key)."""
    have = set(layout.vessel_node) | set(layout.bed_meter) | {"aortic_root"}
    need: dict[str, tuple[str, ...]] = {"pwv_cf_m_s": PWV_SITES,
                                        **{f"amplification_mmhg.{k}": (s,) for k, s in AMPLIFICATION_SITES.items()}}
    if layout.variant.tree_metrics:
        need.update({f"tree_pressure_mmhg.{k}": (s,) for k, s in TREE_SITES.items()})
        need.update({f"regional_pwv.{k}": pair for k, pair in REGIONAL_PWV.items()})
        need.update({f"artery_flow_ml_s.{k}": sites for k, sites in ARTERY_FLOWS.items()})
        if not (have & set(ANKLE_SITES) and have & set(ARM_SITES)):
            need["ankle_brachial_index"] = tuple(s for s in ANKLE_SITES + ARM_SITES if s not in have)
    out = {}
    for metric, sites in need.items():
        lacking = [s for s in sites if s not in have]
        if lacking:
            out[metric] = "not in this tree: " + ", ".join(lacking)
    return out


def _site_node(layout, site: str) -> str:
    return layout.vessel_node.get(site, site)


def tree_metrics(w: Waveforms, layout, root: np.ndarray, aortic_flow: np.ndarray) -> dict:
    """The physiological model's view along the tree: the aortic input impedance, pressures at the
    named sites, regional aortic wave speeds, the ankle-brachial index and named arteries' flows."""
    t = w.time_s
    period = float(t[-1] - t[0])
    t0 = t - t[0]
    out: dict = {"aortic_input_impedance": input_impedance(t, root, aortic_flow)}
    sites = {}
    for name, site in TREE_SITES.items():
        if site != "aortic_root" and site not in layout.vessel_node:
            continue  # a tree of other vessels (--data)
        p = w.pressure(_site_node(layout, site))
        sites[name] = {"site": site, "systolic_mmhg": float(p.max()), "diastolic_mmhg": float(p.min()),
                       "mean_mmhg": _mean(p, t), "pulse_mmhg": float(p.max() - p.min())}
    out["tree_pressure_mmhg"] = sites
    regional = {}
    for region, (a, b) in REGIONAL_PWV.items():
        if not all(x == "aortic_root" or x in layout.vessel_node for x in (a, b)):
            continue
        feet = [foot_time_s(t0, w.pressure(_site_node(layout, s)), period) for s in (a, b)]
        delay = (feet[1] - feet[0]) % period
        if not 0 < delay < period / 2:  # the downstream foot found before the upstream one: no delay to measure
            delay = None
        path = layout.outlet_distance_m.get(b, 0.0) - layout.outlet_distance_m.get(a, 0.0)
        regional[region] = {"from": a, "to": b, "path_m": path, "delay_s": delay,
                            "pwv_m_s": path / delay if delay else None}
    out["regional_pwv"] = regional
    ankle = [float(w.pressure(_site_node(layout, s)).max()) for s in ANKLE_SITES if s in layout.vessel_node]
    arm = [float(w.pressure(_site_node(layout, s)).max()) for s in ARM_SITES if s in layout.vessel_node]
    out["ankle_brachial_index"] = max(ankle) / max(arm) if ankle and arm else None
    flows = {}
    meters = {**layout.vessel_flow, **layout.bed_meter}  # a vessel's inflow, or a bed's
    for name, vessels in ARTERY_FLOWS.items():
        if all(v in meters for v in vessels):
            q = sum(w.flow(meters[v]) for v in vessels)
            flows[name] = {"vessels": list(vessels), "mean_ml_s": _mean(q, t), "min_ml_s": float(q.min()),
                           "max_ml_s": float(q.max())}
    out["artery_flow_ml_s"] = flows
    return out


def capacitance_totals(circuit, layout) -> dict:
    """Total capacitance per group (uF) and the paper's two ratios."""
    caps = {e.name: e.value for e in circuit.elements() if e.kind == "C"}
    total: dict[str, float] = {}
    for name, group in layout.capacitor_group.items():
        total[group] = total.get(group, 0.0) + units.farad_to_microfarad(caps[name])
    arterial, venous = total.get("systemic_arterial", 0.0), total.get("systemic_venous", 0.0)
    pulmonary = total.get("pulmonary", 0.0)
    return {"by_group_uf": dict(sorted(total.items())),
            "systemic_arterial_over_venous": arterial / venous if venous else math.inf,
            "pulmonary_over_systemic": pulmonary / (arterial + venous) if arterial + venous else math.inf}


def _rounded(x):
    """Fixed precision for a deterministic summary (9 significant digits)."""
    if isinstance(x, float):
        return float(f"{x:.9g}") if math.isfinite(x) else str(x)
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_rounded(v) for v in x]
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.floating):
        return _rounded(float(x))
    return x


def summary_json(summary: dict) -> str:
    return json.dumps(_rounded({"hemospice_version": __version__, **summary}), indent=2, sort_keys=True) + "\n"
