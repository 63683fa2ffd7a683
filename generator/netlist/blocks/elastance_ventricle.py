"""Elastance ventricle (the physiological model): P = E(t) (V - V0).

Equations::

    P(t)  = E(t) (V - V0)
    E(t)  = Emin + (Ees - Emin) k g1 / (1 + g1) / (1 + g2),   g_i = (t_mod / tau_i)^m_i
    dV/dt = Q_inflow - Q_outflow

``t_mod`` is the time within the beat (E repeats every period by itself); ``k`` normalises the
double Hill function to a peak of 1 (``heart.elastance_norm``; Mynard et al. 2012). The volume is
the voltage of a capacitor of 1 ml per volt, which a B current source fills with the net valve
flow; a B voltage source sets the pressure.

Parameters (``data/physiological/elastance.csv``, one row per chamber): ``ees_mmhg_per_ml``,
``emin_mmhg_per_ml``, ``v0_ml``, ``tau1_s``, ``tau2_s``, ``m1``, ``m2``, ``source``.

Usage in a variant's loop::

    step("elastance_ventricle", "left_ventricle", chamber="left", inflow="mitral", outflow="aortic")

``inflow`` and ``outflow`` name the valves whose meters carry its flows. Probes: the volume
capacitor and the pressure source, V0 and Emin (for the PV loop and the initial state), three
heart elements.
"""

from __future__ import annotations

from generator.io.files import number
from generator.model import heart, units
from generator.model.variants import Step
from generator.netlist.blocks.base import Block, Built, Context, source_line
from generator.netlist.circuit import GROUND, Element, Section


class ElastanceVentricle(Block):
    name = "elastance_ventricle"

    def build(self, step: Step, ctx: Context) -> Built:
        chamber, node = str(step.get("chamber")), step.name
        inflow, outflow = str(step.get("inflow")), str(step.get("outflow"))
        e = ctx.data.elastance[chamber]
        period = ctx.period_s
        vol = f"{node}_volume"
        ees, emin = units.elastance_si_to_mmhg_per_ml(e.ees_pa_per_m3), units.elastance_si_to_mmhg_per_ml(e.emin_pa_per_m3)
        v0 = e.v0_m3 / units.M3_PER_ML
        k = heart.elastance_norm(e, period)
        tm = f"(time-{number(period)}*floor(time/{number(period)}))"
        g1, g2 = f"pow({tm}/{number(e.tau1_s)},{number(e.m1)})", f"pow({tm}/{number(e.tau2_s)},{number(e.m2)})"
        elastance = f"({number(emin)}+{number((ees - emin) * k)}*{g1}/(1+{g1})/(1+{g2}))"
        cap = Element(f"C_{vol}", (vol, GROUND), ctx.conv.amp(1.0), ic=ctx.ic.get(f"C_{vol}"))
        pressure = Element(f"B_{node}", (node, GROUND), expr=f"V={elastance}*(v({vol})-{number(v0)})")
        fill = Element(f"B_{node}_fill", (GROUND, vol), expr=f"I=i(V_flow_{inflow})-i(V_flow_{outflow})")
        sec = Section(f"{node.replace('_', ' ')}: time-varying elastance, P = E(t) (V - V0)", [
            f"Ees = {number(ees)} mmHg/ml, Emin = {number(emin)} mmHg/ml, V0 = {number(v0)} ml",
            f"E(t) double Hill (Mynard et al. 2012): tau1 = {number(e.tau1_s)} s, tau2 = {number(e.tau2_s)} s, "
            f"m1 = {number(e.m1)}, m2 = {number(e.m2)}, k = {number(k)}",
            f"the volume (ml) is the voltage of {cap.name} (1 ml per volt), filled by the net valve flow",
            source_line(ctx, e.source, ("elastance",), f"rows of chamber {chamber}")], [pressure, cap, fill])
        built = Built([sec])
        built.probe("ventricle_cap", chamber, cap.name)
        built.probe("ventricle_source", chamber, pressure.name)
        built.probe("ventricle_v0_ml", chamber, v0)
        built.probe("ventricle_emin", chamber, emin)
        for x in (cap, pressure, fill):
            built.probe("heart_elements", x.name)
        built.probe("capacitor_group", cap.name, "heart")
        return built
