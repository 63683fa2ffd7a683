"""Windkessel beds (the physiological model): a three-element Windkessel per vascular bed.

Equations of one bed, fed at node P_attach of its vessel and draining into the venules P_v::

    P_attach - P_wk = R1 Q_in                  (behind a 0 V meter whose current is Q_in)
    C dP_wk/dt      = Q_in - (P_wk - P_v) / R2

R1 + R2 is the bed's resistance (``beds.csv`` R1 + R2 x ``bed_resistance_scale``), C its
compliance (x ``bed_compliance_scale``). A bed that ends its vessel (the only bed at the outlet
of a vessel without branches) takes as R1 that vessel's characteristic impedance sqrt(L/C) at its
last compartment (at most half the bed's resistance): a wave arriving there is not reflected at
high frequency. A side branch (a bed along a vessel, or beside its branches) keeps its own R1 of
beds.csv, its own vessel's characteristic impedance, which the tree does not hold.

Parameters (``data/physiological/beds.csv``, one row per bed): ``attach_to`` (a vessel),
``attach_fraction`` (where along it, 1 = its outlet), ``r1_pa_s_per_ml``, ``r2_pa_s_per_ml``,
``c_ml_per_pa``, ``source``.

Usage in a variant's loop::

    step("beds", outlet="venules")

Probes: each bed's meter, the vessel it sits on, its capacitor's group (``systemic_arterial``)
and its pressure node (``<bed>_wk``).
"""

from __future__ import annotations

from generator.io.files import number
from generator.model import units
from generator.model.variants import Step
from generator.netlist import compartments
from generator.netlist.blocks.base import Block, Built, Context, source_line
from generator.netlist.circuit import GROUND, Element, Section


def attachment(ctx: Context, bed) -> tuple[int, int, str]:
    """(k, n, node): the compartment boundary k of n of the bed's vessel where it attaches, and its
    node. ``compartments.compartment_bounds`` puts a boundary at the fraction when the count allows;
    else the nearest; a vessel of one compartment has none inside: its outlet."""
    attach = ctx.data.vessel(bed.attach_to)
    n = compartments.count(ctx.model, attach.name)
    edges = compartments.compartment_bounds(ctx.data, attach, n)
    k = n if bed.attach_fraction >= 1.0 or n == 1 else min(
        range(1, n), key=lambda j: abs(edges[j] - bed.attach_fraction))
    return k, n, f"{attach.name}_out" if k == n else f"{attach.name}_{k}"


def bed_section(ctx: Context, bed, outlet: str, built: Built) -> Section:
    """One bed's section; its probes go into ``built``."""
    ds, conv = ctx.data, ctx.conv
    attach = ds.vessel(bed.attach_to)
    k, n, node = attachment(ctx, bed)
    last = compartments.vessel_parts(ds, attach, n)[k - 1]
    # the characteristic impedance at high frequency: with the viscous ladder its inertance is rho l / A
    inertance = last.l_inf_pa_s2_per_m3 if ds.viscous_loss == "womersley" else last.l_pa_s2_per_m3
    z0 = (inertance / last.c_m3_per_pa) ** 0.5
    scale = ds.parameters["bed_resistance_scale"].value
    total = (bed.r1_pa_s_per_m3 + bed.r2_pa_s_per_m3) * scale
    ends = k == n and not ds.children(attach.name) and sum(
        b.attach_fraction >= 1.0 for b in ds.beds_at(attach.name)) == 1
    r1 = min(z0, total / 2) if ends else bed.r1_pa_s_per_m3 * scale
    c = bed.c_m3_per_pa * ds.parameters["bed_compliance_scale"].value
    name = bed.name
    meter = Element(f"V_{name}", (node, f"{name}_in"), value=0.0)
    els = [meter, Element(f"R_{name}_1", (f"{name}_in", f"{name}_wk"), conv.ohm(r1)),
           Element(f"C_{name}", (f"{name}_wk", GROUND), conv.farad(c), ic=ctx.ic.get(f"C_{name}")),
           Element(f"R_{name}_2", (f"{name}_wk", outlet), conv.ohm(total - r1))]
    built.probe("bed_meter", name, meter.name)
    built.probe("bed_attach", name, bed.attach_to)
    built.probe("capacitor_group", f"C_{name}", "systemic_arterial")
    built.probe("vessel_node", name, f"{name}_wk")
    where = (f"the outlet of {bed.attach_to}" if k == n else
             f"node {node} of {bed.attach_to} ({number(k / n)} of its length, asked {number(bed.attach_fraction)})")
    why = (f"characteristic impedance of {bed.attach_to}: {number(units.resistance_si_to_pa_s_per_ml(z0))}" if ends
           else "its own, a side branch: beds.csv R1 x bed_resistance_scale")
    return Section(f"bed {name} at {where}: three-element Windkessel", [
        f"R1 = {number(units.resistance_si_to_pa_s_per_ml(r1))} Pa s/ml, R2 = "
        f"{number(units.resistance_si_to_pa_s_per_ml(total - r1))} Pa s/ml, C = "
        f"{number(units.compliance_si_to_ml_per_pa(c))} ml/Pa",
        f"R1: {why}; R1 + R2: beds.csv x bed_resistance_scale; C: beds.csv x bed_compliance_scale",
        source_line(ctx, bed.source, ("beds",), name)], els)


class Beds(Block):
    name = "beds"

    def build(self, step: Step, ctx: Context) -> Built:
        built = Built()
        outlet = str(step.get("outlet"))
        for bed in ctx.data.beds:
            built.sections.append(bed_section(ctx, bed, outlet, built))
        return built
