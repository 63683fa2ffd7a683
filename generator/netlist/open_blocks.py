"""More blocks of the open-loop tree (``open_tree``) an imported svZeroDSolver file may hold, as SPICE
elements: vessels in other layouts than the BloodVessel's, and time-varying sources at any node.

Vessel layouts (a ``Segment`` with ``layout`` set; SI values, consistent convention in the deck):

* ``CRL`` (svZeroDSolver's ``BloodVesselCRL``): C at the inlet, then R, the stenosis loss, L::

      P_in - P_out - (R + S |Q_out|) Q_out - L dQ_out/dt = 0,   Q_in - Q_out - C dP_in/dt = 0

  elements: a 0 V meter into the vessel (its Q_in), C to ground, then R, S and L as a BloodVessel
  without C (``open_tree.segment_elements``), so Q_out is the current of ``L_<name>`` (or its 0 V source).
* ``RC`` (``BloodVesselRC``, a flow-through RC: the capacitor stores pressure, not volume)::

      C dP_in/dt + (P_in - P_out) / R - Q_in = 0,   Q_in - Q_out = 0

  elements: a 0 V meter into the vessel, R from the inlet to an inner node, C from the inlet to ground
  through a 0 V meter, and a B current source that puts the C's current back into the inner node (so
  no volume is stored), then a 0 V meter out (its Q_out).

A coronary outlet with a time-varying microvascular resistance (svZeroDSolver's ``CORONARY_VAR_RES``):
its Ram a B current source (``varying_resistance``) I = (v(a) - v(im)) / Ram(t) of the exact activation e(t)::

    Ram(t) = [(sqrt(Ram_max) - sqrt(Ram_min)) e(t) + sqrt(Ram_min)]^2,
    e = (1 - cos(pi t_c / T_vc)) / 2 for t_c <= T_vc, (1 + cos(pi (t_c - T_vc) / T_vr)) / 2 up to T_vc + T_vr, then 0,

t_c = time - T floor(time / T) the time in the cycle T; in the deck e = (1 - cos(pi x)) / 2 (1 + cos(pi y)) / 2,
x = min(t_c, T_vc) / T_vc, y = min(max(t_c - T_vc, 0), T_vr) / T_vr (the same three phases, one expression).

Sources (``Source``): a flow injected at a node (a further FLOW inflow), a flow drawn from a node (a FLOW
at an outlet: svZeroDSolver's Q is the flow leaving the vessel) or a pressure held at a node (a PRESSURE
outlet, a coronary's Pim), each a PWL over one cycle repeated ``beats`` times.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from generator.io.files import number
from generator.model import units
from generator.netlist.circuit import GROUND, Element

LAYOUTS = ("CRL", "RC")


@dataclass(frozen=True)
class Source:
    """A time-varying source at ``node`` over one cycle (``time_s`` from its start, SI ``values``):
    ``inflow`` injects the flow into the node, ``outflow`` draws it out, ``pressure`` holds the node's
    pressure. ``element`` is its SPICE name."""

    element: str
    node: str
    drive: str
    time_s: tuple[float, ...]
    values: tuple[float, ...]


def repeated(time_s, values, period_s: float, beats: int) -> tuple[tuple[float, float], ...]:
    """PWL points of one cycle repeated ``beats`` times (each cycle's last point left out but the last's)."""
    n = len(time_s)
    return tuple((k * period_s + t, v) for k in range(beats)
                 for i, (t, v) in enumerate(zip(time_s, values)) if k == beats - 1 or i < n - 1)


def source_element(s: Source, conv: units.Convention, period_s: float, beats: int) -> Element:
    """The PWL source of ``s``: an I source (into or out of its node) or a V source to ground."""
    if s.drive == "pressure":
        return Element(s.element, (s.node, GROUND), pwl=repeated(s.time_s, [conv.volt(v) for v in s.values],
                                                               period_s, beats))
    ends = (GROUND, s.node) if s.drive == "inflow" else (s.node, GROUND)
    return Element(s.element, ends, pwl=repeated(s.time_s, [q * conv.amp_per_si for q in s.values], period_s, beats))


def crl_elements(s, conv: units.Convention, blood_vessel) -> list[Element]:
    """A ``CRL`` segment: a meter in, C at its inner inlet, then ``blood_vessel`` (R, S, L; no C) of it."""
    from dataclasses import replace

    inner = f"{s.name}_i"
    out = [Element(f"V_{s.name}_in", (s.inlet, inner), value=0.0)]
    out += [Element(f"C_{s.name}", (inner, GROUND), conv.farad(s.c))] if s.c > 0 else []
    return out + blood_vessel(replace(s, inlet=inner, c=0.0, layout=""), conv)


def rc_elements(s, conv: units.Convention) -> list[Element]:
    """An ``RC`` segment (flow-through): Q_out = Q_in = (P_in - P_out) / R + C dP_in/dt."""
    inner, out_node, cap = f"{s.name}_i", f"{s.name}_o", f"{s.name}_cm"
    out = [Element(f"V_{s.name}_in", (s.inlet, inner), value=0.0),
           Element(f"R_{s.name}", (inner, out_node), conv.ohm(s.r))]
    if s.c > 0:
        out += [Element(f"V_{s.name}_cm", (inner, cap), value=0.0), Element(f"C_{s.name}", (cap, GROUND), conv.farad(s.c)),
                Element(f"B_{s.name}_flow", (GROUND, out_node), expr=f"I=i(V_{s.name}_cm)")]
    return out + [Element(f"V_{s.name}_l", (out_node, s.outlet), value=0.0)]


def varying_resistance(name: str, ends: tuple[str, str], conv: units.Convention, r_min: float, r_max: float,
                       t_vc: float, t_vr: float, cycle_s: float) -> Element:
    """A B current source between ``ends`` of resistance Ram(t) (the module's docstring), SI in."""
    a, b = conv.ohm(r_max) ** 0.5, conv.ohm(r_min) ** 0.5
    tc = f"(time-{number(cycle_s)}*floor(time/{number(cycle_s)}))"
    x = f"(min({tc},{number(t_vc)})/{number(t_vc)})"
    y = f"(min(max({tc}-{number(t_vc)},0),{number(t_vr)})/{number(t_vr)})"
    e = f"(0.25*(1-cos({number(math.pi)}*{x}))*(1+cos({number(math.pi)}*{y})))"
    ram = f"({number(a - b)}*{e}+{number(b)})"
    return Element(name, ends, expr=f"I=(v({ends[0]})-v({ends[1]}))/({ram}*{ram})")
