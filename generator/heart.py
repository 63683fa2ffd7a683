"""The heart: ventricle sources, ventricle compliance, valves.

Ventricle (reconstruction, docs/reconstruction.md section 2): the paper's "exact
model of ventricles pressure ... as the supply of power" is a PWL voltage source
P_act(t), and the ventricle's capacitor (LV 25 uF, RV 150 uF) is in series with it:

    inflow valve ──┬── outflow valve        P_v = P_act(t) + V_v / C_v
                   │ node "left_ventricle"  V_v = ventricular (stressed) volume
                  ═╪═ C_v                   dV_v/dt = Q_in - Q_out
                   │ node "..._source"
                  (~) V PWL P_act(t)        so a larger C_v fills with more blood
                   ⏚                        for the same atrial pressure: larger output

Valves: a 0 V source (the flow meter, current = valve flow, anode side) in series
with a diode or diode subcircuit from models/diodes.lib:

    upstream ──(V_flow_x 0 V)── x_in ──▶|── downstream
"""

from __future__ import annotations

import dataclasses

from .circuit import Element
from .data import Beat

SUBCIRCUIT_MODELS = ("D120NQ045", "QSCH5545")  # models/diodes.lib .subckt names


def pwl_points(beat: Beat, period_s: float, beats: int) -> tuple[tuple[float, float], ...]:
    """``beats`` repetitions of one beat, as explicit PWL points (no simulator repeat syntax)."""
    pts: list[tuple[float, float]] = []
    for k in range(beats):
        for i, (f, p) in enumerate(zip(beat.t_fraction, beat.pressure_mmhg)):
            if k > 0 and i == 0:
                continue  # the previous beat's t = 1 point is this one's t = 0
            pts.append(((k + f) * period_s, p))
    return tuple(pts)


def value_at(beat: Beat, fraction: float) -> float:
    """The beat's pressure at a fraction of the period (linear interpolation), in mmHg."""
    f = fraction % 1.0
    t, p = beat.t_fraction, beat.pressure_mmhg
    for i in range(len(t) - 1):
        if t[i] <= f <= t[i + 1]:
            w = (f - t[i]) / (t[i + 1] - t[i])
            return p[i] + w * (p[i + 1] - p[i])
    return p[-1]


def valve_elements(valve: str, model: str, upstream: str, downstream: str, series_ohm: float | None = None,
                   leak_ohm: float | None = None) -> list[Element]:
    """Flow meter and diode of one valve; the meter's current is the valve flow.

        upstream ──(V_flow_x)── x_in ──[R_x_stenosis]── x_valve ──▶|── downstream
                                  └──────────[R_x_leak]──────────────────┘
    ``series_ohm``: valve stenosis (an added series resistance); ``leak_ohm``: regurgitation
    (a leak across the closed valve)."""
    inner = f"{valve}_in"
    meter = Element(f"V_flow_{valve}", (upstream, inner), value=0.0)
    kind = "X" if model in SUBCIRCUIT_MODELS else "D"
    out = [meter]
    anode = inner
    if series_ohm:
        anode = f"{valve}_valve"
        out.append(Element(f"R_{valve}_stenosis", (inner, anode), series_ohm))
    out.append(Element(f"{kind}_{valve}", (anode, downstream), model=model))
    if leak_ohm:
        out.append(Element(f"R_{valve}_leak", (inner, downstream), leak_ohm))
    return out


def warp_systole(beat: Beat, systole: float, current: float) -> Beat:
    """The same beat with its times warped so that the point at t_fraction ``current`` (the
    end of contraction and relaxation) moves to ``systole``; linear on either side."""
    times = tuple(t * systole / current if t <= current else systole + (t - current) * (1 - systole) / (1 - current)
                  for t in beat.t_fraction)
    return dataclasses.replace(beat, t_fraction=times)


def systole_fraction(beat) -> float:
    """t_fraction of the first point after the peak within a quarter of the pulse of the start."""
    p = beat.pressure_mmhg
    i_peak = max(range(len(p)), key=lambda i: p[i])
    for t, v in zip(beat.t_fraction[i_peak:], p[i_peak:]):
        if v <= p[0] + 0.25 * (p[i_peak] - p[0]):
            return t
    return beat.t_fraction[-1]
