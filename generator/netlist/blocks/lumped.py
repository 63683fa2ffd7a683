"""Lumped block: one R-L-C compartment of ``blocks.csv`` (arterioles, capillaries, veins, lungs, atria).

Equations (SI, converted to SPICE units by the model's convention)::

    P_in - P_out = R Q + L dQ/dt          (the series branch; L = 0: no inductor)
    C dP_out/dt  = Q - Q_next             (C from the outlet to ground)

Parameters (``data/blocks.csv``, one row per block): ``r_pa_s_per_ml``, ``l_pa_s2_per_ml``,
``c_ml_per_pa``, ``group`` (the capacitor's group: which volume it counts in), ``source``.

Usage in a variant's loop::

    step("lumped", "veins_1", inlet="capillaries_out", outlet="veins_1_out", title="systemic veins, segment 1")

Settings: ``valve_fed`` (a pi-section, C/2 at the inlet and C/2 at the outlet, so that a closing
valve never cuts an inductor's current off); ``c_at_inlet`` (C on the inlet, the arterial side of
the arterioles' resistance: docs/reconstruction.md 4). Probes: the block's capacitors' group; its
pressure node (an atrium: its own node; else its outlet).
"""

from __future__ import annotations

from typing import Mapping

from generator.io.files import number
from generator.model import units
from generator.model.variants import Step
from generator.netlist.blocks.base import Block, Built, Context, source_line
from generator.netlist.circuit import GROUND, Element, Section


def chain(name: str, inlet: str, outlet: str, r_ohm: float, l_h: float, c_f: float,
          ic: Mapping[str, float], valve_fed: bool = False, c_at_inlet: bool = False) -> list[Element]:
    """One block compartment: R (then L when non-zero) from inlet to outlet, C from outlet to
    ground; ``valve_fed``: a pi-section as in ``vessel.chain``; ``c_at_inlet``: C on the inlet."""
    if c_at_inlet:
        return [Element(f"C_{name}", (inlet, GROUND), c_f, ic=ic.get(f"C_{name}")),
                Element(f"R_{name}", (inlet, outlet), r_ohm)]
    out: list[Element] = []
    if valve_fed:
        out.append(Element(f"C_{name}_in", (inlet, GROUND), c_f / 2, ic=ic.get(f"C_{name}_in")))
        c_f = c_f / 2
    if l_h > 0:
        out.append(Element(f"R_{name}", (inlet, f"{name}_mid"), r_ohm))
        out.append(Element(f"L_{name}", (f"{name}_mid", outlet), l_h, ic=ic.get(f"L_{name}")))
    else:
        out.append(Element(f"R_{name}", (inlet, outlet), r_ohm))
    out.append(Element(f"C_{name}", (outlet, GROUND), c_f, ic=ic.get(f"C_{name}")))
    return out


def pressure_node(name: str, outlet: str) -> str:
    """The node whose voltage is a block's pressure: an atrium's own node, else the block's outlet."""
    return name if name.endswith("atrium") else outlet


class Lumped(Block):
    name = "lumped"

    def build(self, step: Step, ctx: Context) -> Built:
        b = ctx.data.blocks[step.name]
        inlet, outlet = str(step.get("inlet")), str(step.get("outlet"))
        conv = ctx.conv
        sec = Section(str(step.get("title")), [
            f"R = {number(units.resistance_si_to_pa_s_per_ml(b.r_pa_s_per_m3))} Pa s/ml, "
            f"L = {number(units.inertance_si_to_pa_s2_per_ml(b.l_pa_s2_per_m3))} Pa s2/ml, "
            f"C = {number(units.compliance_si_to_ml_per_pa(b.c_m3_per_pa))} ml/Pa",
            source_line(ctx, b.source, ("blocks",), step.name)])
        sec.elements = chain(step.name, inlet, outlet, conv.ohm(b.r_pa_s_per_m3), conv.henry(b.l_pa_s2_per_m3),
                             conv.farad(b.c_m3_per_pa), ctx.ic, bool(step.get("valve_fed", False)),
                             bool(step.get("c_at_inlet", False)))
        built = Built([sec])
        for e in sec.elements:
            if e.kind == "C":
                built.probe("capacitor_group", e.name, b.group)
        built.probe("vessel_node", step.name, pressure_node(step.name, outlet))
        return built
