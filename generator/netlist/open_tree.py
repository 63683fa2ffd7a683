"""The open-loop arterial tree: the model's vessels fed by a given flow at the root and drained by
three-element Windkessel (RCR) outlets, as data and as a SPICE circuit.

It is the network the svZeroDSolver export writes (``generator.formats.svzerod``) and the one
hemospice's own ngspice run of the side-by-side check solves, so both solvers get one network:

    inlet ──R──[S |Q| Q]──┬──L── outlet        one segment a vessel compartment (svZeroDSolver's
                          ┴ C                  ``BloodVessel``: C between R and L)
                          ⏚
    node ──Rp──┬──Rd── Pd                      one outlet (svZeroDSolver's ``RCR``)
               ┴ C
               ⏚

Equations of a segment: P_in - P_c = (R + S |Q_in|) Q_in, C dP_c/dt = Q_in - Q_out,
P_c - P_out = L dQ_out/dt. What the closed-loop model has beyond this, and what stands for it here
(``APPROXIMATIONS``): each compartment keeps its R, L and C, with C between R and L instead of at
the compartment's outlet (the paper model's L-sections) or split in halves at both ends (the
physiological model's pi-sections); walls are elastic (no Kelvin-Voigt resistor); Womersley's
viscous ladder is replaced by the compartment's Poiseuille R and Womersley inertance; the heart and
its diode valves by the aortic-valve flow of a hemospice solution; the veins, the right heart and
the lungs by a constant outlet pressure Pd (the solution's mean venous pressure). A stenosis keeps
its Young-Tsai coefficient S on the first compartment of its vessel. The paper model's shared
arteriole node becomes one RCR outlet: Rp = 0, C = the arterioles' C, Rd = the arterioles' and
capillaries' R.

Values are SI (Pa, m^3/s, Pa s/m^3, Pa s^2/m^3, m^3/Pa, Pa s^2/m^6). A paper-convention model's
inductances are taken as its deck simulates them (Table 1's label: 1e-9 of formula (2)'s).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from generator.io.files import number
from generator.model import units
from generator.model.model import Model
from generator.model.options import Experiment
from generator.model.variants import ROOT_NODE, TERMINAL_NODE
from generator.netlist import closed_loop_heart, compartments, open_blocks, open_heart
from generator.netlist.blocks import base, bed as bed_block
from generator.netlist.blocks.vessel import young_tsai_coefficient
from generator.netlist.circuit import GROUND, Circuit, Element, Section

APPROXIMATIONS = {
    "compartment_layout": "each compartment's R, L, C kept; C between R and L (svZeroDSolver's BloodVessel) "
                          "instead of at the compartment's outlet (L-sections) or halved at both ends (pi-sections)",
    "elastic_walls": "walls without damping: the Kelvin-Voigt resistor in series with each C is left out",
    "womersley_viscous_loss": "Womersley's viscous R || L ladder left out: the compartment's Poiseuille R and "
                              "Womersley inertance at the heart rate",
    "open_loop": "the heart, its diode valves, the veins, the right heart and the lungs left out: the inflow is "
                 "the aortic-valve flow of one hemospice beat, periodic; each outlet drains to a constant "
                 "pressure Pd, the solution's mean venous pressure",
    "behavioural_sources": "the heart's behavioural sources (elastance ventricles) are not exported; "
                           "a stenosis's Young-Tsai loss is svZeroDSolver's stenosis coefficient",
    "shared_periphery": "the paper model's terminal vessels all end on the arteriole node: one RCR outlet there "
                        "(Rp = 0, C = the arterioles' C, Rd = arterioles' + capillaries' R; the capillaries' "
                        "venous C left out)",
}
CONSISTENT = units.convention("consistent")


@dataclass(frozen=True)
class Segment:
    """One compartment of a vessel, between two nodes of the tree (SI)."""

    name: str
    vessel: str
    inlet: str
    outlet: str
    r: float
    c: float
    l: float
    s: float = 0.0  # stenosis coefficient: Delta P = s |Q| Q
    layout: str = ""  # "": svZeroDSolver's BloodVessel (R, S, C, L); else open_blocks.LAYOUTS ("CRL", "RC")


@dataclass(frozen=True)
class Outlet:
    """A three-element Windkessel at a node, draining to the pressure ``pd`` (SI)."""

    name: str
    node: str
    rp: float
    c: float
    rd: float
    pd: float


@dataclass(frozen=True)
class Coronary:
    """svZeroDSolver's open-loop coronary outlet at a node (SI; Kim et al.): ``ra`` to a node with ``ca`` to
    ground, ``ram`` to a node with ``cim`` to the constant intramyocardial pressure ``pim``, ``rv`` to ``pv``."""

    name: str
    node: str
    ra: float
    ram: float
    rv: float
    ca: float
    cim: float
    pim: float
    pv: float
    pim_source: bool = False  # Pim varies: the tree's Source V_<name>_pim holds it (open_blocks), no DC source


@dataclass(frozen=True)
class VarResCoronary(Coronary):
    """svZeroDSolver's coronary outlet with a time-varying microvascular resistance (Yong et al.):
    Ram(t) = [(sqrt(ram_max) - sqrt(ram)) e(t) + sqrt(ram)]^2, e(t) rising over ``t_vc``, falling over
    ``t_vr``, then 0 until the cycle ``cycle_s`` ends (``open_blocks.varying_resistance``); ``ram`` is Ram's minimum."""

    ram_max: float = 0.0
    t_vc: float = 0.0
    t_vr: float = 0.0
    cycle_s: float = 1.0


@dataclass(frozen=True)
class OpenTree:
    """The open-loop tree: segments (parents before children), outlets, and the inflow at ``root``
    over one beat (``inflow_time_s`` from 0 to the period, the last flow equal to the first); an imported
    tree may instead be driven by a pressure at the root (``inflow_pressure_pa``, ``inflow_m3_s`` empty)."""

    model_name: str
    root: str
    segments: tuple[Segment, ...]
    outlets: tuple[Outlet | Coronary, ...]
    inflow_time_s: tuple[float, ...]
    inflow_m3_s: tuple[float, ...]
    approximations: tuple[str, ...]
    inflow_pressure_pa: tuple[float, ...] = ()
    sources: tuple[open_blocks.Source, ...] = ()  # further time-varying sources (an imported file's), same period
    blocks: tuple = ()  # an imported file's valves and chambers (open_heart), heart and closed-loop RCRs (closed_loop_heart)
    # an imported file's connections "A:B" (svZeroDSolver's names): (name, node, how its flow is measured)
    probes: tuple[tuple[str, str, tuple[str, str]], ...] = ()
    initial: tuple[tuple[str, float], ...] = ()  # an imported file's initial state: (C or L element, Pa or m^3/s); else rest

    @property
    def period_s(self) -> float:
        return self.inflow_time_s[-1] - self.inflow_time_s[0]

    def first_segment(self, vessel: str) -> Segment:
        return next(s for s in self.segments if s.vessel == vessel)


def periodic_inflow(time_s, flow_m3_s, period_s: float, points: int) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """``points`` + 1 equally spaced samples over one beat of a periodic flow that keep the beat's volume.

    The flow is its samples joined linearly (as the trapezoidal rule, and so a solution's cardiac output, reads
    them; samples over [0, period], closed with the first at ``period_s`` when the last lies before it). A grid
    point takes the flow's average weighted by its hat function (1 at the point, 0 at its neighbours, periodic),
    integrated exactly (Simpson's rule on the pieces between source and grid points). The hats sum to one, so
    the samples joined linearly, as svZeroDSolver's FLOW reads them, hold the beat's volume to rounding (linear
    samples cut a sharp peak unevenly: 0.17 % off the paper model's output at 500 points); a point lies within
    max|dQ/dt| h / 3 of the flow (h the grid step), within h^2/12 max|Q''| where it is smooth, and equals it where
    the flow is linear over its two intervals. The last value equals the first."""
    t = np.asarray(time_s, dtype=float) - float(time_s[0])
    q = np.asarray(flow_m3_s, dtype=float)
    if t[-1] < period_s * (1.0 - 1e-12):
        t, q = np.append(t, period_s), np.append(q, q[0])
    grid = np.linspace(0.0, period_s, points + 1)
    h = period_s / points
    s = np.union1d(t, grid)
    s = s[s <= period_s]  # the pieces on which both the flow and the hats are linear
    qs, mid = np.interp(s, t, q), (s[:-1] + s[1:]) / 2.0
    j = np.clip(np.searchsorted(grid, mid) - 1, 0, points - 1)  # the grid interval of each piece
    rise = lambda x: (x - grid[j]) / h  # the hat of point j + 1 over interval j
    piece = np.diff(s) * (qs[:-1] + qs[1:]) / 2.0
    right = np.diff(s) / 6.0 * (qs[:-1] * rise(s[:-1]) + 2.0 * (qs[:-1] + qs[1:]) * rise(mid) + qs[1:] * rise(s[1:]))
    weighted = np.bincount(j, piece - right, minlength=points) + np.roll(np.bincount(j, right, minlength=points), 1)
    values = np.append(weighted, weighted[0]) / h
    return tuple(float(x) for x in grid), tuple(float(x) for x in values)


def _vessel_segments(model: Model) -> list[Segment]:
    ds = model.data
    conv = units.convention(model.options.convention)
    losses = model.variant.wave_vessels
    out: list[Segment] = []
    for v in _tree_order(model):
        n = compartments.count(model, v.name)
        inlet = ROOT_NODE if v.parent is None else f"{v.parent}_out"
        outlet = _outlet_node(model, v.name)
        s = young_tsai_coefficient(v, ds) if losses else 0.0
        for k, part in enumerate(compartments.parts(model, v, n), start=1):
            b = outlet if k == n else f"{v.name}_{k}"
            # the inductance as the deck simulates it (the paper convention's label)
            l_si = conv.henry(part.l_pa_s2_per_m3) / CONSISTENT.henry_per_si
            out.append(Segment(f"{v.name}_{k}", v.name, inlet, b, part.r_pa_s_per_m3, part.c_m3_per_pa, l_si,
                               s if k == 1 else 0.0))
            inlet = b
    return out


def _outlet_node(model: Model, vessel: str) -> str:
    """A vessel's outlet node: the shared arteriole node for a terminal vessel of a tree without beds."""
    return TERMINAL_NODE if not model.data.beds and model.data.is_terminal(vessel) else f"{vessel}_out"


def _tree_order(model: Model) -> list:
    ds = model.data
    order = [v for v in ds.vessels if v.parent is None]
    for v in order:
        order.extend(ds.vessel(c) for c in ds.children(v.name))
    return order


def _bed_outlets(model: Model, pd_pa: float) -> list[Outlet]:
    """The model's Windkessel beds as RCR outlets, R1, C, R2 as its deck has them (``blocks.bed``)."""
    conv = units.convention(model.options.convention)
    ctx = base.Context(model, Experiment(), conv, {}, model.period_s)
    out = []
    for b in model.data.beds:
        _, _, node = bed_block.attachment(ctx, b)
        section = bed_block.bed_section(ctx, b, "venules", base.Built())
        value = {e.name: e.value for e in section.elements}
        out.append(Outlet(b.name, node, value[f"R_{b.name}_1"] / conv.ohm_per_si, value[f"C_{b.name}"] / conv.farad_per_si,
                          value[f"R_{b.name}_2"] / conv.ohm_per_si, pd_pa))
    return out


def _periphery_outlet(model: Model, pd_pa: float) -> Outlet:
    """The paper model's arterioles and capillaries as one RCR at the shared arteriole node."""
    blocks = model.data.blocks
    return Outlet("periphery", TERMINAL_NODE, 0.0, blocks["arterioles"].c_m3_per_pa,
                  blocks["arterioles"].r_pa_s_per_m3 + blocks["capillaries"].r_pa_s_per_m3, pd_pa)


def build(model: Model, inflow_time_s, inflow_m3_s, venous_pa: float) -> OpenTree:
    """The open-loop tree of ``model``: its compartments, its beds (or the paper model's periphery)
    as RCR outlets draining to ``venous_pa``, the inflow given (one beat, periodic)."""
    outlets = _bed_outlets(model, venous_pa) if model.data.beds else [_periphery_outlet(model, venous_pa)]
    notes = ["compartment_layout", "open_loop", "behavioural_sources"]
    if model.variant.wave_vessels:
        notes[1:1] = ["elastic_walls", "womersley_viscous_loss"]
    else:
        notes.append("shared_periphery")
    return OpenTree(model.variant.name, ROOT_NODE, tuple(_vessel_segments(model)), tuple(outlets),
                    tuple(float(t) for t in inflow_time_s), tuple(float(q) for q in inflow_m3_s),
                    tuple(f"{key}: {APPROXIMATIONS[key]}" for key in notes))


def circuit(tree: OpenTree, steps_per_beat: int, beats: int) -> Circuit:
    """The open-loop tree as a SPICE circuit (consistent convention: 1 V = 1 mmHg, 1 kOhm = 1 Pa s/ml),
    started from rest (every C and L at 0) and run ``beats`` beats with the step period/steps_per_beat
    as its largest step. A segment's inflow is (v(inlet) - v(after_r(segment))) / R."""
    conv, sections = CONSISTENT, []
    period = tree.period_s
    pressure = bool(tree.inflow_pressure_pa)
    values = [conv.volt(p) for p in tree.inflow_pressure_pa] if pressure else [q * conv.amp_per_si for q in tree.inflow_m3_s]
    points = [(k * period + t, v) for k in range(beats)
              for t, v in zip(tree.inflow_time_s[:-1] if k < beats - 1 else tree.inflow_time_s, values)]
    source = (Element("V_inflow", (tree.root, GROUND), pwl=tuple(points)) if pressure
              else Element("I_inflow", (GROUND, tree.root), pwl=tuple(points)))
    if values:  # none in a closed loop (chambers drive it)
        sections.append(Section(f"inflow: the {'pressure' if pressure else 'flow'} of one beat at the root, repeated", [],
                                [source]))
    for s in tree.segments:  # behind a valve's current source, a C's start (0, uic's) is written as its IC
        elements = segment_elements(s, conv)
        if tree.blocks:
            elements = [replace(e, ic=0.0) if e.kind == "C" and e.ic is None else e for e in elements]
        sections.append(Section(f"segment {s.name}", [], elements))
    for o in tree.outlets:
        kind = "coronary" if isinstance(o, Coronary) else "RCR"
        sections.append(Section(f"outlet {o.name} ({kind})", [], outlet_elements(o, conv)))
    for src in tree.sources:
        sections.append(Section(f"source {src.element}: the {src.drive} of one cycle at {src.node}, repeated", [],
                                [open_blocks.source_element(src, conv, period, beats)]))
    for b in tree.blocks:
        if isinstance(b, closed_loop_heart.BLOCKS):
            sections.append(Section(f"closed-loop block {b.name} ({closed_loop_heart.kind(b)}, svZeroDSolver)", [],
                                    closed_loop_heart.elements(b, conv)))
            continue
        valve = isinstance(b, open_heart.Valve)
        elements = open_heart.valve_elements(b, conv) if valve else open_heart.chamber_elements(b, conv)
        sections.append(Section(f"{'valve' if valve else 'chamber'} {b.name} ({b.kind}, svZeroDSolver)", [], elements))
    if tree.initial:  # an imported file's starting state: a C's pressure (V), an L's flow (A)
        start = dict(tree.initial)
        scale = {"C": conv.volt(1.0), "L": conv.amp_per_si}
        for section in sections:
            section.elements = [replace(e, ic=start[e.name] * scale[e.kind]) if e.name in start else e for e in section.elements]
    step = period / steps_per_beat
    title = ("* hemospice open-loop arterial tree (the svZeroDSolver export's network)" if values else
             "* hemospice closed loop of an svZeroDSolver file (its chambers drive it)")
    return Circuit(title,
                   [f"model: {tree.model_name}; {len(tree.segments)} segments, {len(tree.outlets)} outlets"], [],
                   sections, tran=(step, beats * period, step), uic=True,
                   options=(("method", "gear"), ("reltol", "1e-6"), ("trtol", "1e7"), ("abstol", number(conv.amp(1e-7)))))


def after_r(s: Segment) -> str:
    """The node after a segment's R: its inflow is (v(inlet) - v(this)) / R (R > 0)."""
    return f"{s.name}_r" if s.s > 0 or s.r <= 0 else f"{s.name}_c"


def _short(name: str, a: str, b: str) -> Element:
    return Element(name, (a, b), value=0.0)  # a 0 V source: a zero R or L of an imported file, and its meter


def segment_elements(s: Segment, conv: units.Convention) -> list[Element]:
    """R, the stenosis loss (a B source of the segment's inflow), C and L of one segment; a zero R or L
    is a 0 V source, a zero C left out (an imported file's R-only vessel). Other layouts: ``open_blocks``."""
    if s.layout == "CRL":
        return open_blocks.crl_elements(s, conv, segment_elements)
    if s.layout == "RC":
        return open_blocks.rc_elements(s, conv)
    r_node, c_node = after_r(s), f"{s.name}_c"
    if s.r > 0:
        out = [Element(f"R_{s.name}", (s.inlet, r_node), conv.ohm(s.r))]
        i = f"((v({s.inlet})-v({r_node}))/{number(conv.ohm(s.r))})"
    else:
        out = [_short(f"V_{s.name}_r", s.inlet, r_node)]
        i = f"i(V_{s.name}_r)"
    if s.s > 0:
        k_v = conv.volt_per_pa * s.s / conv.amp_per_si ** 2
        out.append(Element(f"B_{s.name}_stenosis", (r_node, c_node), expr=f"V={number(k_v)}*abs({i})*{i}"))
    elif r_node != c_node:
        out.append(_short(f"V_{s.name}_c", r_node, c_node))
    if s.c > 0:
        out.append(Element(f"C_{s.name}", (c_node, GROUND), conv.farad(s.c)))
    out.append(Element(f"L_{s.name}", (c_node, s.outlet), conv.henry(s.l)) if s.l > 0
               else _short(f"V_{s.name}_l", c_node, s.outlet))
    return out


def coronary_elements(o: Coronary, conv: units.Convention) -> list[Element]:
    """Ra, Ca to ground, Ram, Cim to a DC source of Pim, Rv into a DC source of Pv (a zero C left out, a
    zero R a 0 V source)."""
    a, im, pim, pv = (f"{o.name}_{k}" for k in ("a", "im", "pim", "pv"))
    def r(name: str, ends: tuple[str, str], value: float) -> Element:  # a zero R: a 0 V source
        return Element(f"R_{name}", ends, conv.ohm(value)) if value > 0 else _short(f"V_{name}", *ends)

    am = (open_blocks.varying_resistance(f"B_{o.name}_am", (a, im), conv, o.ram, o.ram_max, o.t_vc, o.t_vr, o.cycle_s)
          if isinstance(o, VarResCoronary) else r(f"{o.name}_am", (a, im), o.ram))
    out = [r(f"{o.name}_a", (o.node, a), o.ra), am, r(f"{o.name}_v", (im, pv), o.rv),
           Element(f"V_{o.name}_pv", (pv, GROUND), value=conv.volt(o.pv))]
    out += [Element(f"C_{o.name}_a", (a, GROUND), conv.farad(o.ca))] if o.ca > 0 else []
    if o.cim > 0:
        out += [Element(f"C_{o.name}_im", (im, pim), conv.farad(o.cim))]
        out += [] if o.pim_source else [Element(f"V_{o.name}_pim", (pim, GROUND), value=conv.volt(o.pim))]
    return out


def outlet_elements(o: Outlet | Coronary, conv: units.Convention) -> list[Element]:
    """Rp, C and Rd of an outlet (each left out when 0), draining into a DC source of Pd; a coronary
    outlet's network (``coronary_elements``)."""
    if isinstance(o, Coronary):
        return coronary_elements(o, conv)
    wk, pd = f"{o.name}_wk", f"{o.name}_pd"
    out = [Element(f"R_{o.name}_p", (o.node, wk), conv.ohm(o.rp))] if o.rp > 0 else []
    wk = wk if o.rp > 0 else o.node
    out += [Element(f"C_{o.name}", (wk, GROUND), conv.farad(o.c))] if o.c > 0 else []
    if o.rd <= 0:
        return out + [Element(f"V_{o.name}_pd", (wk, GROUND), value=conv.volt(o.pd))]
    return out + [Element(f"R_{o.name}_d", (wk, pd), conv.ohm(o.rd)),
                  Element(f"V_{o.name}_pd", (pd, GROUND), value=conv.volt(o.pd))]
