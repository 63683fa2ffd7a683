"""svZeroDSolver's lumped closed-loop heart and its closed-loop outlet as SPICE elements (``formats.svzerod_closed``).

Values are SI (Pa, m^3, Pa s/m^3, Pa s^2/m^3, m^3/Pa, Pa/m^3) and the deck is in the consistent convention
(1 V = 1 mmHg); the chambers' volumes sit on 1 F capacitors (1 V = 1 ml), as ``open_heart``'s chambers do.
Equations as svZeroDSolver solves them (its ``src/model`` at the commit of tests/data/svzerod_cases/SOURCE.md):

* ``ClosedLoopRCR`` (ClosedLoopRCRBC.cpp): P_in - P_c = Rp Q_in, C dP_c/dt = Q_in - Q_out, P_c - P_out = Rd Q_out;
  its outlet (``closed_loop_outlet``) is the heart's inlet. Deck: meter, Rp, C, Rd, meter.
* ``ClosedLoopCoronaryLeft/Right`` (ClosedLoopCoronaryBC.cpp, ...LeftBC.cpp, ...RightBC.cpp): with P_a = P_in - Ra Q_in,
  Ca dP_a/dt = Q_in - Q_am, P_a - P_im = Ram Q_am, dV_im/dt = Q_am - Q_out, V_im = Cim (P_im - Pim(t)),
  P_im - P_out = Rv Q_out; Pim = iml P_LV (Left) or imr P_RV (Right) of the heart block; its outlet is the heart's
  inlet. Deck: meter, Ra, Ca, Ram, Cim to a B voltage source of Pim, Rv, meter.
* ``ClosedLoopHeartAndPulmonary`` (ClosedLoopHeartPulmonary.cpp; inlet = right atrium, outlet = aorta):
  P_RA = P_in = AA Emax_ra (V_RA - Vaso_ra) + (1 - AA) Kxp_ra (exp(Kxv_ra (V_RA - Vaso_ra)) - 1), the same for P_LA;
  P_RV = Erv(t) (V_RV - Vrv_u), P_LV = Elv(t) (V_LV - Vlv_u), Erv = Erv_s F(t), Elv = Elv_s F(t) with F the raw
  25-mode Fourier series of its elastance (not normalised); AA the wrapping cosine of Tsa and tpwave
  (``open_heart``'s ``wrapping_cosine``). Four valves (RA->RV, RV->pulmonary, LA->LV, LV->aorta), each
  L dQ/dt = P_up - P_down - s R Q, with s its state; the volumes dV_RA/dt = Q_in - s_RA Q_RA, dV_RV/dt = s_RA Q_RA -
  s_RV Q_RV, dV_LA/dt = s_RV Q_RV - s_LA Q_LA, dV_LV/dt = s_LA Q_LA - s_LV Q_LV; the pulmonary pressure Cp dP_pul/dt =
  s_RV Q_RV - (P_pul - P_LA)/Rpd (as written there, the left atrium fills with Q_RV: the Rpd flow leaves the loop)
  and the aorta Cpa dP_out/dt = s_LV Q_LV - Q_out. The state (get_valve_positions): s = 0 (closed) when P_up <= P_down
  and Q <= 0, else 1; svZeroDSolver re-evaluates it at every Newton iterate and sets a closed valve's Q to 0 after
  each step (post_solve). Deck of a valve: its L, then a B current source I = x (g_closed + (g - g_closed) open),
  x the pressure across that source (the sign of Q), open = 1 - (1 - u(P_up - P_down)) (1 - u(x)): svZeroDSolver's
  switch as a step of the same two signs; closed it leaks g_closed = CLOSED_FRACTION of its open conductance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from generator.io.files import number
from generator.model import units
from generator.netlist import open_heart
from generator.netlist.circuit import GROUND, Element

CLOSED_FRACTION = 1e-7  # a closed valve's conductance, of its open one (svZeroDSolver: exactly no flow)
HEART_PARAMETERS = ("Tsa", "tpwave", "Erv_s", "Elv_s", "iml", "imr", "Lra_v", "Rra_v", "Lrv_a", "Rrv_a", "Lla_v", "Rla_v",
                    "Llv_a", "Rlv_ao", "Vrv_u", "Vlv_u", "Rpd", "Cp", "Cpa", "Kxp_ra", "Kxv_ra", "Kxp_la", "Kxv_la",
                    "Emax_ra", "Emax_la", "Vaso_ra", "Vaso_la")
VARIABLES = ("V_RA", "Q_RA", "P_RV", "V_RV", "Q_RV", "P_pul", "P_LA", "V_LA", "Q_LA", "P_LV", "V_LV", "Q_LV")
# (valve, upstream chamber, downstream node, its L and R parameters)
VALVES = (("tricuspid", "ra", "rv", "Lra_v", "Rra_v"), ("pulmonary", "rv", "pul", "Lrv_a", "Rrv_a"),
          ("mitral", "la", "lv", "Lla_v", "Rla_v"), ("aortic", "lv", "ao", "Llv_a", "Rlv_ao"))
FLOWS = {"ra": "Q_RA", "rv": "Q_RV", "la": "Q_LA", "lv": "Q_LV"}


@dataclass(frozen=True)
class Heart:
    """ClosedLoopHeartAndPulmonary between ``inlet`` (right atrium) and ``outlet`` (aorta): ``params`` by svZeroDSolver's
    names (SI), ``fourier`` its elastance modes (cos0, sin0, ...), ``initial`` its internal variables' start (SI)."""

    name: str
    inlet: str
    outlet: str
    period_s: float
    params: tuple[tuple[str, float], ...]
    fourier: tuple[tuple[str, float], ...]
    initial: tuple[tuple[str, float], ...] = ()

    def value(self, key: str) -> float:
        return dict(self.params)[key]

    def start(self, key: str) -> float:
        return dict(self.initial).get(key, 0.0)


@dataclass(frozen=True)
class ClosedLoopRCR:
    """svZeroDSolver's ClosedLoopRCR (SI): Rp, C, Rd from ``inlet`` to ``outlet``; ``pc0`` its C's start."""

    name: str
    inlet: str
    outlet: str
    rp: float
    c: float
    rd: float
    pc0: float = 0.0


@dataclass(frozen=True)
class ClosedLoopCoronary:
    """svZeroDSolver's ClosedLoopCoronaryLeft/Right (SI): Ra, Ca, Ram, Cim, Rv from ``inlet`` to ``outlet`` (the heart's
    inlet); Cim's far side at P_im = ``im`` (iml or imr) times the pressure of ``ventricle`` (the heart's LV or RV
    node); ``pa0`` Ca's start, ``vim0`` Cim's volume at the start."""

    name: str
    kind: str
    inlet: str
    outlet: str
    ra: float
    ram: float
    rv: float
    ca: float
    cim: float
    im: float
    ventricle: str
    pa0: float = 0.0
    vim0: float = 0.0


def elastance_expr(h: Heart) -> str:
    """F(t): the raw Fourier series of the ventricles' elastance (ClosedLoopHeartPulmonary.cpp), of ``time``."""
    T = number(h.period_s)
    w, v, t = 2 * math.pi / h.period_s, dict(h.fourier), f"(time-{T}*floor(time/{T}))"
    terms = "".join(f"+{number(v[f'cos{k}'])}*cos({number(w * k)}*{t})-{number(v[f'sin{k}'])}*sin({number(w * k)}*{t})"
                    for k in range(sum(1 for key in v if key.startswith("cos"))))
    return f"({terms.replace('+-', '-').replace('--', '+')})"


def _valve(h: Heart, conv: units.Convention, valve: str, up: str, down: str, l_key: str, r_key: str) -> list[Element]:
    n = h.name
    mid, p_up, p_down = f"{n}_{up}_l", f"{n}_{up}", f"{n}_{down}"
    x, dp = f"(v({mid})-v({p_down}))", f"(v({p_up})-v({p_down}))"
    g = 1 / conv.ohm(h.value(r_key))
    closed = g * CLOSED_FRACTION
    law = f"I={x}*({number(closed)}+{number(g - closed)}*(1-(1-u({dp}))*(1-u({x}))))"
    return [Element(f"L_{n}_{up}", (p_up, mid), conv.henry(h.value(l_key)), ic=h.start(FLOWS[up]) * conv.amp_per_si),
            Element(f"B_{n}_{valve}", (mid, p_down), expr=law)]


def _volume(h: Heart, conv: units.Convention, chamber: str, inflow: str, outflow: str) -> list[Element]:
    vol = f"{h.name}_{chamber}_vol"
    return [Element(f"C_{vol}", (vol, GROUND), 1.0, ic=h.start(f"V_{chamber.upper()}") / units.M3_PER_ML),
            Element(f"B_{vol}", (GROUND, vol), expr=f"I={number(conv.flow_ml_s(1.0))}*(i({inflow})-i({outflow}))")]


def _atrium(h: Heart, conv: units.Convention, side: str, act: str) -> Element:
    ml, vol = units.M3_PER_ML, f"v({h.name}_{side}a_vol)"
    emax, vaso = conv.volt(h.value(f"Emax_{side}a") * ml), h.value(f"Vaso_{side}a") / ml
    kxp, kxv = conv.volt(h.value(f"Kxp_{side}a")), h.value(f"Kxv_{side}a") * ml
    law = (f"V={act}*{number(emax)}*({vol}-{number(vaso)})"
           f"+(1-{act})*{number(kxp)}*(exp({number(kxv)}*({vol}-{number(vaso)}))-1)")
    return Element(f"B_{h.name}_{side}a", (f"{h.name}_{side}a", GROUND), expr=law)


def _ventricle(h: Heart, conv: units.Convention, side: str, elastance: str) -> Element:
    ml = units.M3_PER_ML
    e, vu = conv.volt(h.value(f"E{side}v_s") * ml), h.value(f"V{side}v_u") / ml
    return Element(f"B_{h.name}_{side}v", (f"{h.name}_{side}v", GROUND),
                   expr=f"V={number(e)}*{elastance}*(v({h.name}_{side}v_vol)-{number(vu)})")


def heart_elements(h: Heart, conv: units.Convention) -> list[Element]:
    """The four chambers' pressure sources and volumes, the four valves, the pulmonary and aortic capacitors."""
    n = h.name
    act = open_heart.activation_expr(open_heart.Activation(
        "wrapping_cosine", h.period_s, (("Tsa", h.value("Tsa")), ("tpwave", h.value("tpwave")))))
    f = elastance_expr(h)
    out = [Element(f"V_{n}_in", (h.inlet, f"{n}_ra"), value=0.0), _atrium(h, conv, "r", act), _ventricle(h, conv, "r", f),
           _atrium(h, conv, "l", act), _ventricle(h, conv, "l", f)]
    for valve in VALVES:
        out += _valve(h, conv, *valve)
    out += [Element(f"C_{n}_pul", (f"{n}_pul", GROUND), conv.farad(h.value("Cp")), ic=conv.volt(h.start("P_pul"))),
            Element(f"B_{n}_rpd", (f"{n}_pul", GROUND), expr=f"I=(v({n}_pul)-v({n}_la))/{number(conv.ohm(h.value('Rpd')))}"),
            Element(f"C_{n}_ao", (f"{n}_ao", GROUND), conv.farad(h.value("Cpa")), ic=conv.volt(h.start("P_ao"))),
            Element(f"V_{n}_out", (f"{n}_ao", h.outlet), value=0.0)]
    for chamber, inflow, outflow in (("ra", f"V_{n}_in", f"L_{n}_ra"), ("rv", f"L_{n}_ra", f"L_{n}_rv"),
                                     ("la", f"L_{n}_rv", f"L_{n}_la"), ("lv", f"L_{n}_la", f"L_{n}_lv")):
        out += _volume(h, conv, chamber, inflow, outflow)
    return out


def rcr_elements(b: ClosedLoopRCR, conv: units.Convention) -> list[Element]:
    n = b.name
    return [Element(f"V_{n}_in", (b.inlet, f"{n}_p"), value=0.0), Element(f"R_{n}_p", (f"{n}_p", f"{n}_c"), conv.ohm(b.rp)),
            Element(f"C_{n}_c", (f"{n}_c", GROUND), conv.farad(b.c), ic=conv.volt(b.pc0)),
            Element(f"R_{n}_d", (f"{n}_c", f"{n}_d"), conv.ohm(b.rd)), Element(f"V_{n}_out", (f"{n}_d", b.outlet), value=0.0)]


BLOCKS = (Heart, ClosedLoopRCR, ClosedLoopCoronary)


def coronary_elements(b: ClosedLoopCoronary, conv: units.Convention) -> list[Element]:
    """Meter, Ra, Ca to ground, Ram, Cim to a B source of P_im = im P_ventricle, Rv, meter."""
    n = b.name
    return [Element(f"V_{n}_in", (b.inlet, f"{n}_p"), value=0.0), Element(f"R_{n}_a", (f"{n}_p", f"{n}_a"), conv.ohm(b.ra)),
            Element(f"C_{n}_a", (f"{n}_a", GROUND), conv.farad(b.ca), ic=conv.volt(b.pa0)),
            Element(f"R_{n}_am", (f"{n}_a", f"{n}_im"), conv.ohm(b.ram)),
            Element(f"C_{n}_im", (f"{n}_im", f"{n}_pim"), conv.farad(b.cim), ic=conv.volt(b.vim0 / b.cim)),
            Element(f"B_{n}_pim", (f"{n}_pim", GROUND), expr=f"V={number(b.im)}*v({b.ventricle})"),
            Element(f"R_{n}_v", (f"{n}_im", f"{n}_d"), conv.ohm(b.rv)), Element(f"V_{n}_out", (f"{n}_d", b.outlet), value=0.0)]


def elements(b: Heart | ClosedLoopRCR | ClosedLoopCoronary, conv: units.Convention) -> list[Element]:
    if isinstance(b, ClosedLoopCoronary):
        return coronary_elements(b, conv)
    return heart_elements(b, conv) if isinstance(b, Heart) else rcr_elements(b, conv)


def kind(b: Heart | ClosedLoopRCR | ClosedLoopCoronary) -> str:
    if isinstance(b, ClosedLoopCoronary):
        return b.kind
    return "ClosedLoopHeartAndPulmonary" if isinstance(b, Heart) else "ClosedLoopRCR"


def flows(b: Heart | ClosedLoopRCR) -> tuple[str, str]:
    """The SPICE sources whose currents are the block's inflow and outflow."""
    return f"V_{b.name}_in", f"V_{b.name}_out"
