"""svZeroDSolver's valves and heart chambers as SPICE elements (the import's closed loops, ``formats.svzerod_loop``).

Each block sits between an inlet and an outlet node of the open-loop network (``open_tree``); values are SI
(Pa, m^3, Pa s/m^3, Pa s^2/m^3, Pa/m^3) and the deck is in the consistent convention (1 V = 1 mmHg). Equations
as svZeroDSolver solves them (its ``src/model/*.cpp`` at the commit of tests/data/svzerod_cases/SOURCE.md):

* ``ValveTanh`` (ValveTanh.cpp): Q_in = Q_out = (P_in - P_out) / R, R = Rmin + (Rmax - Rmin)/2 (1 + tanh(k (P_out -
  P_in))): smooth, a B current source of the two pressures.
* ``PiecewiseValve`` (PiecewiseValve.cpp): the same with R = Rmin when P_out < P_in, else Rmax (u(), a step).
* ``ChamberElastanceInductor`` (ChamberElastanceInductor.cpp): P_in = E(t) (V - Vrest(t)), P_in - P_out = L dQ_out/dt,
  dV/dt = Q_in - Q_out; E = Emin + (Emax - Emin) a(t), Vrest = Vrs + (1 - a(t)) (Vrd - Vrs).
* ``LinearElastanceChamber`` (LinearElastanceChamber.cpp): E = Epass + Emax a(t), Vrest constant, no L (P_out = P_in).
* ``ChamberElastanceInductorExponential`` (ChamberElastanceInductorExponential.cpp): P_in = a(t) Emax (V - Vaso) +
  (1 - a(t)) Kxp (exp(Kxv (V - Vaso)) - 1); L and V as ChamberElastanceInductor's.

The activation a(t) (ActivationFunction.cpp) is periodic over the cardiac cycle T: ``half_cosine``,
``piecewise_cosine``, ``two_hill`` (normalised to a peak of 1 on svZeroDSolver's grid of 1e-5 s),
``wrapping_cosine`` and ``fourier`` (its 25 coefficients given as the parameters cos0, sin0, ...; normalised to
[0, 1] on svZeroDSolver's grid of 10000 points a cycle).

Deck of a chamber X: a 0 V meter from the inlet to X_p; a B voltage source X_p -> ground with the elastance law of
v(X_vol); the L (or a 0 V meter) from X_p to the outlet; the volume X_vol (ml) on a 1 F capacitor charged by a B
current source of the meters' flow difference (its IC the initial volume). hemospice's own heart valves are
diode models of models/diodes.lib (SD41, 120NQ045; ``netlist.blocks.valve``): a different model; these are svZeroDSolver's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from generator.io.files import number
from generator.model import units
from generator.netlist.circuit import GROUND, Element

VALVES = ("ValveTanh", "PiecewiseValve")  # smooth; a step
CHAMBERS = ("ChamberElastanceInductor", "LinearElastanceChamber", "ChamberElastanceInductorExponential")
ACTIVATIONS = {"half_cosine": ("t_active", "t_twitch"),
               "piecewise_cosine": ("contract_start", "relax_start", "contract_duration", "relax_duration"),
               "two_hill": ("t_shift", "tau_1", "tau_2", "m1", "m2"), "wrapping_cosine": ("Tsa", "tpwave"),
               "fourier": ()}  # fourier: svZeroDSolver's own coefficients (formats/svzerod_fourier.csv)
TWO_HILL_DT = 1e-5  # svZeroDSolver's grid for the two-hill normalisation (TwoHillActivation)


@dataclass(frozen=True)
class Valve:
    """A valve between ``inlet`` and ``outlet`` (SI): ``kind`` one of VALVES; ``steepness`` in 1/Pa (ValveTanh)."""

    name: str
    kind: str
    inlet: str
    outlet: str
    rmin: float
    rmax: float
    steepness: float = 0.0


@dataclass(frozen=True)
class Activation:
    """svZeroDSolver's activation function a(t) of one cardiac cycle ``period_s`` (its parameters in s or 1)."""

    kind: str
    period_s: float
    params: tuple[tuple[str, float], ...]

    def value(self, key: str) -> float:
        return dict(self.params)[key]


@dataclass(frozen=True)
class Chamber:
    """A time-varying elastance chamber (SI): P = E (V - Vrest) + (1 - a(t)) kxp (exp(kxv (V - Vrest)) - 1),
    E = e_min + e_gain a(t), Vrest = v_s + (1 - a(t)) (v_d - v_s), ``inductance`` at its outlet (0: none),
    ``volume0`` its initial volume; kxp = 0 but in ChamberElastanceInductorExponential."""

    name: str
    kind: str
    inlet: str
    outlet: str
    activation: Activation
    e_min: float
    e_gain: float
    v_d: float
    v_s: float
    inductance: float = 0.0
    volume0: float = 0.0
    kxp: float = 0.0  # Pa
    kxv: float = 0.0  # 1/m^3


def _phase(shift: float, period: float) -> str:
    """(time - shift) modulo the period, in [0, period) (C's fmod for time >= shift)."""
    x = f"(time-{number(shift)})" if shift else "time"
    return f"({x}-{number(period)}*floor({x}/{number(period)}))"


def two_hill_norm(a: Activation) -> float:
    """1 / the largest two-hill value over one cycle on svZeroDSolver's grid (TwoHillActivation)."""
    t = np.arange(0.0, a.period_s, TWO_HILL_DT)
    g1 = (t / a.value("tau_1")) ** a.value("m1")
    g2 = (t / a.value("tau_2")) ** a.value("m2")
    return 1.0 / float(np.max(g1 / (1 + g1) / (1 + g2)))


def _half_cosine_expr(a: Activation) -> str:  # 0 before t_active, a raised cosine over t_twitch, then 0
    v = a.value
    tc = f"min(max({_phase(0.0, a.period_s)}-{number(v('t_active'))},0),{number(v('t_twitch'))})"
    return f"(0.5-0.5*cos({number(2 * math.pi / v('t_twitch'))}*{tc}))"


def _piecewise_cosine_expr(a: Activation) -> str:  # contraction from contract_start, else relaxation from relax_start
    T, v = a.period_s, a.value
    c1, c2 = _phase(v("contract_start"), T), _phase(v("relax_start"), T)
    in1 = f"(1-u({number(v('contract_start'))}-time))*u({number(v('contract_duration'))}-{c1})"
    in2 = f"(1-u({number(v('relax_start'))}-time))*u({number(v('relax_duration'))}-{c2})"
    rise = f"0.5*(1-cos({number(math.pi / v('contract_duration'))}*{c1}))"
    fall = f"0.5*(1+cos({number(math.pi / v('relax_duration'))}*{c2}))"
    return f"({in1}*{rise}+(1-{in1})*{in2}*{fall})"


def _two_hill_expr(a: Activation) -> str:
    v, ts = a.value, _phase(a.value("t_shift"), a.period_s)
    g1 = f"pow({ts}/{number(v('tau_1'))},{number(v('m1'))})"
    g2 = f"pow({ts}/{number(v('tau_2'))},{number(v('m2'))})"
    return f"({number(two_hill_norm(a))}*{g1}/(1+{g1})/(1+{g2}))"


def _half_cosine(a: Activation, t: np.ndarray) -> np.ndarray:
    tc = np.maximum(np.fmod(t, a.period_s) - a.value("t_active"), 0.0)
    return np.where(tc <= a.value("t_twitch"), 0.5 - 0.5 * np.cos(2 * math.pi * tc / a.value("t_twitch")), 0.0)


def _piecewise_cosine(a: Activation, t: np.ndarray) -> np.ndarray:
    T, v = a.period_s, a.value
    c1, c2 = np.fmod(t - v("contract_start"), T), np.fmod(t - v("relax_start"), T)
    rise = (c1 >= 0) & (c1 < v("contract_duration"))
    fall = (c2 >= 0) & (c2 < v("relax_duration"))
    return np.where(rise, 0.5 * (1 - np.cos(math.pi * c1 / v("contract_duration"))),
                    np.where(fall, 0.5 * (1 + np.cos(math.pi * c2 / v("relax_duration"))), 0.0))


def _two_hill(a: Activation, t: np.ndarray) -> np.ndarray:
    T, v = a.period_s, a.value
    ts = np.fmod(np.fmod(t, T) - v("t_shift"), T)
    ts = np.where(ts >= 0, ts, ts + T)
    g1, g2 = (ts / v("tau_1")) ** v("m1"), (ts / v("tau_2")) ** v("m2")
    return two_hill_norm(a) * g1 / (1 + g1) / (1 + g2)


def _wrapping_cosine_expr(a: Activation) -> str:  # a raised cosine of width Tsa T ending at T/tpwave, wrapped
    T = a.period_s
    tsa, tp, t = T * a.value("Tsa"), T / a.value("tpwave"), _phase(0.0, a.period_s)
    first = f"(1-u({t}-{number(tp)}))*0.5*(1-cos({number(2 * math.pi / tsa)}*({t}-{number(tp - tsa)})))"
    second = f"(1-u({number(T - tsa + tp)}-{t}))*0.5*(1-cos({number(2 * math.pi / tsa)}*({t}-{number(tp + T - tsa)})))"
    return f"({first}+{second})"


def _wrapping_cosine(a: Activation, t: np.ndarray) -> np.ndarray:
    T = a.period_s
    tsa, tp, tc = T * a.value("Tsa"), T / a.value("tpwave"), np.fmod(t, T)
    return np.where(tc <= tp, 0.5 * (1 - np.cos(2 * math.pi * (tc - tp + tsa) / tsa)),
                    np.where((tc >= T - tsa + tp) & (tc < T), 0.5 * (1 - np.cos(2 * math.pi * (tc - tp - (T - tsa)) / tsa)), 0.0))


FOURIER_GRID = 10000  # svZeroDSolver's grid for the Fourier normalisation (FourierActivation)


def _fourier_raw(a: Activation, t) -> np.ndarray:
    w, v = 2 * math.pi / a.period_s, dict(a.params)
    modes = range(sum(1 for k in v if k.startswith("cos")))
    return sum(v[f"cos{k}"] * np.cos(w * k * t) - v[f"sin{k}"] * np.sin(w * k * t) for k in modes)


def fourier_range(a: Activation) -> tuple[float, float]:
    """(min, max - min) of the raw series over one cycle on svZeroDSolver's grid."""
    raw = _fourier_raw(a, np.arange(FOURIER_GRID) * a.period_s / FOURIER_GRID)
    low, span = float(np.min(raw)), float(np.max(raw) - np.min(raw))
    return low, span if span > 0 else 1.0


def _fourier_expr(a: Activation) -> str:  # the series of the Fourier coefficients (``params`` cos0, sin0, ...), normalised
    w, v, t = 2 * math.pi / a.period_s, dict(a.params), _phase(0.0, a.period_s)
    terms = "".join(f"+{number(v[f'cos{k}'])}*cos({number(w * k)}*{t})-{number(v[f'sin{k}'])}*sin({number(w * k)}*{t})"
                    for k in range(sum(1 for key in v if key.startswith("cos"))))
    low, span = fourier_range(a)
    return f"(({terms.replace('+-', '-').replace('--', '+')})-({number(low)}))/{number(span)}"


def _fourier(a: Activation, t: np.ndarray) -> np.ndarray:
    low, span = fourier_range(a)
    return (_fourier_raw(a, np.fmod(t, a.period_s)) - low) / span


EXPRESSIONS = {"half_cosine": _half_cosine_expr, "piecewise_cosine": _piecewise_cosine_expr, "two_hill": _two_hill_expr,
               "wrapping_cosine": _wrapping_cosine_expr, "fourier": _fourier_expr}
VALUES = {"half_cosine": _half_cosine, "piecewise_cosine": _piecewise_cosine, "two_hill": _two_hill,
          "wrapping_cosine": _wrapping_cosine, "fourier": _fourier}


def activation_expr(a: Activation) -> str:
    """a(t) as a B-source expression of ``time`` (no comparisons: min, max, u() and floor)."""
    return EXPRESSIONS[a.kind](a)


def activation_values(a: Activation, time_s) -> np.ndarray:
    """a(t) computed here as svZeroDSolver does (ActivationFunction.cpp), for the tests of the expressions."""
    return VALUES[a.kind](a, np.asarray(time_s, dtype=float))


def valve_elements(b: Valve, conv: units.Convention) -> list[Element]:
    """A 0 V meter (the valve's flow, i(V_valve_X)) and a B current source of the two pressures."""
    mid = f"{b.name}_valve"
    va, vb = f"v({mid})", f"v({b.outlet})"
    gmin, gmax = 1 / conv.ohm(b.rmin), 1 / conv.ohm(b.rmax)
    if b.kind in VALVES[:1]:  # ValveTanh
        k_v = b.steepness / conv.volt(1.0)  # per volt
        r = (f"({number(conv.ohm(b.rmin))}+{number(0.5 * (conv.ohm(b.rmax) - conv.ohm(b.rmin)))}"
             f"*(1+tanh({number(k_v)}*({vb}-{va}))))")
        expr = f"I=({va}-{vb})/{r}"
    else:  # PiecewiseValve: Rmin when P_out < P_in
        expr = f"I=({va}-{vb})*({number(gmax)}+{number(gmin - gmax)}*u({va}-{vb}))"
    return [Element(f"V_valve_{b.name}", (b.inlet, mid), value=0.0), Element(f"B_valve_{b.name}", (mid, b.outlet), expr=expr)]


def chamber_elements(c: Chamber, conv: units.Convention) -> list[Element]:
    """The chamber's meter, pressure source, outlet L (or meter) and volume integrator (v(X_vol) in ml)."""
    p, vol = f"{c.name}_p", f"{c.name}_vol"
    act = activation_expr(c.activation)
    ml = units.M3_PER_ML
    e0, e1 = conv.volt(c.e_min * ml), conv.volt(c.e_gain * ml)  # V per ml
    vrest = f"({number(c.v_s / ml)}+(1-{act})*{number((c.v_d - c.v_s) / ml)})" if c.v_d != c.v_s else number(c.v_s / ml)
    out_meter = f"L_chamber_{c.name}" if c.inductance > 0 else f"V_chamber_{c.name}_out"
    law = f"({number(e0)}+{number(e1)}*{act})*(v({vol})-{vrest})"
    if c.kxp > 0:  # the exponential passive law, weighted by 1 - a(t)
        law += f"+(1-{act})*{number(conv.volt(c.kxp))}*(exp({number(c.kxv * ml)}*(v({vol})-{vrest}))-1)"
    out = [Element(f"V_chamber_{c.name}_in", (c.inlet, p), value=0.0),
           Element(f"B_chamber_{c.name}", (p, GROUND), expr=f"V={law}"),
           Element(out_meter, (p, c.outlet), conv.henry(c.inductance)) if c.inductance > 0
           else Element(out_meter, (p, c.outlet), value=0.0),
           Element(f"C_chamber_{c.name}_vol", (vol, GROUND), 1.0, ic=c.volume0 / ml),
           Element(f"B_chamber_{c.name}_vol", (GROUND, vol),
                   expr=f"I={number(conv.flow_ml_s(1.0))}*(i(V_chamber_{c.name}_in)-i({out_meter}))")]
    return out


def flows(block: Valve | Chamber) -> tuple[str, str]:
    """The SPICE sources whose currents are the block's inflow and outflow."""
    if isinstance(block, Valve):
        return f"V_valve_{block.name}", f"V_valve_{block.name}"
    return f"V_chamber_{block.name}_in", (f"L_chamber_{block.name}" if block.inductance > 0 else f"V_chamber_{block.name}_out")
