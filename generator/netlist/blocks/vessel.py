"""Arterial tree: every vessel of the topology as a chain of R-L-C compartments.

Equations of one compartment k of a vessel (SI; SPICE units by the model's convention)::

    P_{k-1} - P_k = R_k Q_k + L_k dQ_k/dt       formula (1) R = 8 pi mu l / A^2 (Poiseuille),
                                                formula (2) L = 9 rho l / (4 A) (the paper model),
    C_k dP_k/dt   = Q_k - Q_{k+1}               formula (3) C = 3 pi r^3 l / (2 E h)

Two classes, one per variant's vessels:

* ``ArterialTree`` (``"arterial_tree"``, the paper model): each vessel's R, L, C from formulas (1)-(3),
  split into equal compartments (L-sections: R-L in series, C at the outlet); the first compartment
  of the ascending aorta is a pi-section (C/2 at the valve). Every terminal vessel ends on the
  shared node ``terminal_node`` (the arterioles). Stenosis and aneurysm: formulas (1)-(3) over the
  changed part.
* ``WaveTree`` (``"wave_tree"``, the physiological model): each compartment integrated over its own
  piece of a tapered vessel, with Womersley's inertance at the heart rate (``physics.womersley_inertance``)
  and, when chosen, the viscous R || L ladder (``physics.viscous_ladder``: L = rho l / A, then
  R_x || L_x); every compartment a pi-section (second order in the compartment count); Kelvin-Voigt
  walls (a resistor tau / C in series with each capacitor); a stenosis adds Young and Tsai's
  expansion loss as a B source behind a flow meter.

Parameters: ``data/vessels.csv`` (Table 1: area, length, thickness, radius, Young's modulus; the
physiological overlay's ``geometry.csv``, ``wave_speeds.csv``, ``walls.csv``, ``choices.csv``),
``data/topology.csv`` (the tree), ``data/blood.csv`` (density, viscosity).

Usage in a variant's loop::

    step("arterial_tree", root="aortic_root", terminal_node="arterioles_in")    # the paper model
    step("wave_tree", root="aortic_root")                                       # the physiological model

Probes: each vessel's pressure node (its outlet; a paper-model terminal vessel's last inner node or
inlet, since its outlet is shared), its inflow element (``L_<vessel>_1``), its capacitors' group
(``systemic_arterial``) and its outlet's distance from the valve along the tree.
"""

from __future__ import annotations

import math
from typing import Mapping

from generator.io.files import number
from generator.model import physics, units
from generator.model.variants import Step
from generator.netlist import compartments
from generator.netlist.blocks.base import Block, Built, Context, source_line
from generator.netlist.circuit import GROUND, Element, Section


def chain(name: str, inlet: str, outlet: str, parts: list[tuple],
          ic: Mapping[str, float], valve_fed: bool = False, pi: bool = False) -> list[Element]:
    """Compartments R-L then C to ground, one per (R, L, C, tau, ladder) of ``parts`` (SPICE units,
    tau in s; ladder None or (L_inf, R_x, L_x)).
    ``valve_fed``: the first compartment is a pi-section (C/2 at the inlet, C/2 at its outlet)
    so that a closing valve never cuts an inductor's current off (that would be an unphysical
    inductive pressure spike).
    ``pi``: every compartment a pi-section, C/2 at both of its ends, so C/2 at the vessel's inlet and
    outlet and the sum of its neighbours' halves at its inner nodes: second-order convergence in the
    number of compartments (L-sections are first order, docs/verification.md).
    tau > 0: a viscoelastic (Kelvin-Voigt) wall, a resistor tau / C in series with the capacitor;
    a node between two compartments takes their halves' mean tau weighted by C.
    ladder: Womersley's viscous loss, the series L is L_inf followed by R_x || L_x
    (``physics.viscous_ladder``)."""
    out: list[Element] = []
    a = inlet
    n = len(parts)

    def wall(cname: str, node: str, value: float, tau: float) -> list[Element]:
        if tau <= 0:
            return [Element(cname, (node, GROUND), value, ic=ic.get(cname))]
        inner = f"{cname[2:]}_wall"
        return [Element(f"R_{cname[2:]}_wall", (node, inner), tau / value),
                Element(cname, (inner, GROUND), value, ic=ic.get(cname))]

    if valve_fed or pi:
        out += wall(f"C_{name}_in", inlet, parts[0][2] / 2, parts[0][3])
    for k, (r, l, c, tau, ladder) in enumerate(parts, start=1):
        b = outlet if k == n else f"{name}_{k}"
        tag = f"{name}_{k}"
        mid = f"{tag}_mid"
        if pi and k < n:
            c_next, tau_next = parts[k][2], parts[k][3]
            cap = (c + c_next) / 2
            tau = (tau * c + tau_next * c_next) / (c + c_next)
        elif pi:
            cap = c / 2
        else:
            cap = c / 2 if valve_fed and k == 1 else c
        out.append(Element(f"R_{tag}", (a, mid), r))
        if ladder is None:
            out.append(Element(f"L_{tag}", (mid, b), l, ic=ic.get(f"L_{tag}")))
        else:
            l_inf, r_x, l_x = ladder
            visc = f"{tag}_visc"
            out += [Element(f"L_{tag}", (mid, visc), l_inf, ic=ic.get(f"L_{tag}")),
                    Element(f"R_{tag}_x", (visc, b), r_x),
                    Element(f"L_{tag}_x", (visc, b), l_x, ic=ic.get(f"L_{tag}_x"))]
        out += wall(f"C_{tag}", b, cap, tau)
        a = b
    return out


def young_tsai_coefficient(vessel, ds) -> float:
    """Kt rho / (2 A0^2) (A0/A1 - 1)^2 in Pa s^2/m^6 of a stenosed vessel (Young & Tsai 1973), 0 when
    the vessel is not narrowed. A0 = the vessel's area at the middle of its narrowest segment (the
    taper's there), A1 = A0 times that segment's area factor. The viscous part
    of Young and Tsai's loss, Kv mu / (2 pi r0^3) Q with Kv = 32 (Ls / D0) (A0/A1)^2, equals
    formula (1) on the narrowed length, 8 pi mu Ls / A1^2, which the compartments already hold."""
    start, end, narrowest = min(compartments.segment_pieces(vessel), key=lambda piece: piece[2])
    kt = ds.parameters["stenosis_kt"].value if "stenosis_kt" in ds.parameters else 0.0
    if narrowest >= 1.0 or kt <= 0:
        return 0.0
    p = vessel.properties  # A0: the vessel's own area where the narrowing sits (a tapered vessel's there)
    x = (start + end) / 2
    a0 = p.area_m2 * (1 + (p.taper_area_ratio ** 0.5 - 1) * x) ** 2
    return kt * ds.density_kg_m3 / (2 * a0 ** 2) * (1 / narrowest - 1) ** 2


def young_tsai_elements(vessel, inlet: str, ds, conv: units.Convention) -> list[Element]:
    """A flow meter and a B voltage source V = k |i| i at the inlet of a stenosed vessel."""
    k = young_tsai_coefficient(vessel, ds)
    if k == 0.0:
        return []
    k_v = conv.volt_per_pa * k / conv.amp_per_si ** 2  # V per A^2
    meter = Element(f"V_{vessel.name}_stenosis", (inlet, f"{vessel.name}_stenosis"), value=0.0)
    i = f"i({meter.name})"
    loss = Element(f"B_{vessel.name}_stenosis", (f"{vessel.name}_stenosis", f"{vessel.name}_distal"),
                   expr=f"V={number(k_v)}*abs({i})*{i}")
    return [meter, loss]


def vessel_comments(ctx: Context, v, whole: physics.RLC, n: int) -> list[str]:
    """The comment lines of a vessel's section: its geometry and wall, its whole R, L, C, its sources
    (``source_line``: the vessel's rows of the data files that make it)."""
    p = v.properties
    return [
        f"A = {number(p.area_m2 / units.M2_PER_CM2)} cm2"
        + (f" tapering to {number(p.area_m2 * p.taper_area_ratio / units.M2_PER_CM2)} cm2 (radius linear)"
           if p.taper_area_ratio != 1.0 else "")
        + f", l = {number(p.length_m / units.M_PER_CM)} cm, "
        f"h = {number(p.thickness_m / units.M_PER_CM)} cm, r = {number(p.radius_m / units.M_PER_CM)} cm, "
        f"E = {number(p.modulus_pa / units.PA_PER_MPA)} MPa",
        f"R = {number(units.resistance_si_to_pa_s_per_ml(whole.r_pa_s_per_m3))} Pa s/ml, "
        f"L = {number(units.inertance_si_to_pa_s2_per_ml(whole.l_pa_s2_per_m3))} Pa s2/ml, "
        f"C = {number(units.compliance_si_to_ml_per_pa(whole.c_m3_per_pa))} ml/Pa; "
        f"{n} compartment{'s' if n > 1 else ''}; parent: {v.parent or 'aortic valve'}",
        source_line(ctx, f"{p.source}; tree: {v.source}",
                    tuple(r for r in ("vessels", "geometry", "wave_speeds", "topology") if r in ctx.data.files),
                    v.name)] + (
        [f"scenario: segments (length fraction, area factor) {v.segments}, resistance x {number(v.r_factor)}"]
        if v.segments != ((1.0, 1.0),) or v.r_factor != 1.0 else [])


def wall_note(wall_class: str, taus: list[float]) -> str:
    """The Kelvin-Voigt wall's line: its relaxation time, one value when every compartment has it."""
    ms = [number(t * units.MS_PER_S) for t in taus]
    times = ms[0] if len(set(ms)) == 1 else f"{ms[0]} (first compartment) to {ms[-1]} (last)"
    return f"Kelvin-Voigt wall ({wall_class}): relaxation time {times} ms"


def tree_order(ds) -> list:
    """The vessels breadth first from the root (``topology.csv`` may list a child before its parent)."""
    order = [v for v in ds.vessels if v.parent is None]
    for v in order:  # grows as it is read: one pass over the tree
        order.extend(ds.vessel(c) for c in ds.children(v.name))
    return order


class ArterialTree(Block):
    """The paper model's tree (see the module's docstring)."""

    name = "arterial_tree"
    pi = False  # every compartment a pi-section
    losses = False  # Young-Tsai expansion loss at a stenosis

    def ladder(self, ctx: Context, x: physics.RLC, omega: float | None) -> tuple | None:
        """(L_inf, R_x, L_x) in SPICE units of a compartment's viscous ladder, or None (R and L alone)."""
        return None

    def choice_notes(self, ctx: Context, omega: float | None) -> list[str]:
        return []

    def outlet(self, step: Step, ctx: Context, vessel: str) -> str:
        terminal = step.get("terminal_node")
        return str(terminal) if terminal and ctx.data.is_terminal(vessel) else f"{vessel}_out"

    def build(self, step: Step, ctx: Context) -> Built:
        ds, conv, built = ctx.data, ctx.conv, Built()
        omega = compartments.womersley_omega_rad_s(ds)
        root = str(step.get("root"))
        for v in tree_order(ds):  # a parent's distance before its children's, whatever the file's row order
            parent = built.probes.get("outlet_distance_m", {}).get(v.parent, 0.0)
            built.probe("outlet_distance_m", v.name, parent + v.properties.length_m)
        for v in ds.vessels:
            n = compartments.count(ctx.model, v.name)
            inlet = root if v.parent is None else f"{v.parent}_out"
            outlet = self.outlet(step, ctx, v.name)
            p = v.properties
            origin = f"Table 1 row {p.table1_row}" if p.table1_row else "no Table 1 row"
            sec = Section(f"vessel {v.name} ({origin}{', mirrored from ' + p.vessel if v.mirrored else ''})",
                          vessel_comments(ctx, v, compartments.vessel_rlc(ds, v), n))
            built.probe("vessel_inlet", v.name, inlet)  # before a stenosis' loss: where the parent ends
            loss = young_tsai_elements(v, inlet, ds, conv) if self.losses else []
            if loss:
                sec.comments += ["Young-Tsai stenosis: expansion loss Kt rho / (2 A0^2) (A0/A1 - 1)^2 |Q| Q, a B source "
                                 "behind a flow meter", "(its viscous term is formula (1) on the narrowed part)"]
                inlet = loss[-1].nodes[1]
            taus = compartments.wall_relaxation_times(ds, v, n)
            sec.elements = loss + chain(v.name, inlet, outlet,
                                        [(conv.ohm(x.r_pa_s_per_m3), conv.henry(x.l_pa_s2_per_m3),
                                          conv.farad(x.c_m3_per_pa), tau, self.ladder(ctx, x, omega))
                                         for x, tau in zip(compartments.parts(ctx.model, v, n), taus)], ctx.ic,
                                        valve_fed=v.parent is None, pi=self.pi)
            sec.comments += self.choice_notes(ctx, omega)
            if taus[0] > 0:
                sec.comments.append(wall_note(ds.walls[v.name].wall_class, taus))
            for e in sec.elements:
                if e.kind == "C":
                    built.probe("capacitor_group", e.name, "systemic_arterial")
            built.probe("vessel_flow", v.name, f"L_{v.name}_1")
            built.probe("vessel_outflow", v.name, f"L_{v.name}_{n}")
            # pressure of a vessel: its outlet; a terminal vessel whose outlet is the shared arteriole
            # node: its last internal node (n > 1) or its inlet (n = 1)
            shared = outlet != f"{v.name}_out"
            built.probe("vessel_node", v.name, (f"{v.name}_{n - 1}" if n > 1 else inlet) if shared else outlet)
            built.sections.append(sec)
        return built


class WaveTree(ArterialTree):
    """The physiological model's tree (see the module's docstring)."""

    name = "wave_tree"
    pi = True
    losses = True

    def ladder(self, ctx: Context, x: physics.RLC, omega: float | None) -> tuple | None:
        if ctx.data.viscous_loss != "womersley":
            return None
        r_x, l_x = physics.viscous_ladder(x, omega)
        return ctx.conv.henry(x.l_inf_pa_s2_per_m3), ctx.conv.ohm(r_x), ctx.conv.henry(l_x)

    def choice_notes(self, ctx: Context, omega: float | None) -> list[str]:
        ds = ctx.data
        return [f"inertance: {ds.inertance}" + (
            f" (Womersley's, at {number(omega / (2 * math.pi))} Hz)" if ds.inertance == "womersley" else "")
            + f"; viscous loss: {ds.viscous_loss}" + (
            " (rho l / A, then R_x || L_x: Womersley's impedance at the heart rate)"
            if ds.viscous_loss == "womersley" else "")]
