"""PWL ventricle (the paper model): a piecewise-linear pressure source in series with the
ventricle's compliance.

Equations::

    P_ventricle(t) = P_source(t) + q / C      (q: the charge, the volume the capacitor holds)

``P_source`` repeats the chamber's beat (``data/ventricle_sources.csv``: pressure against the
fraction of the period) for every beat of the experiment (``heart.pwl_points``); C is the
ventricle's block of ``data/blocks.csv``.

Usage in a variant's loop::

    step("pwl_ventricle", "left_ventricle", chamber="left")

Node ``<name>`` is the ventricle (the valves connect there); ``<name>_source`` lies between the
capacitor and the source. Probes: the chamber's capacitor and source, both heart elements.
"""

from __future__ import annotations

from generator.io.files import number
from generator.model import heart, units
from generator.model.variants import Step
from generator.netlist.blocks.base import Block, Built, Context
from generator.netlist.circuit import GROUND, Element, Section


class PwlVentricle(Block):
    name = "pwl_ventricle"

    def build(self, step: Step, ctx: Context) -> Built:
        chamber, block = str(step.get("chamber")), step.name
        b = ctx.data.blocks[block]
        c = ctx.conv.farad(b.c_m3_per_pa)
        beat = ctx.data.beats[chamber]
        heart_rate_hz = 1.0 / ctx.period_s
        src = f"{block}_source"
        cap = Element(f"C_{block}", (block, src), c, ic=ctx.ic.get(f"C_{block}"))
        source = Element(f"V_{block}", (src, GROUND), pwl=heart.pwl_points(beat, ctx.period_s, ctx.experiment.beats))
        lo, hi = min(beat.pressure_mmhg), max(beat.pressure_mmhg)
        sec = Section(f"{block.replace('_', ' ')}: PWL source in series with the ventricle's compliance", [
            f"C = {number(units.compliance_si_to_ml_per_pa(b.c_m3_per_pa))} ml/Pa "
            f"({number(units.farad_to_microfarad(c))} uF); source {number(lo)} to {number(hi)} mmHg, "
            f"{len(beat.t_fraction)} points per beat, {ctx.experiment.beats} beats at "
            f"{number(ctx.data.parameters['heart_rate'].value)} Hz",
            f"capacitor source: {b.source}", f"beat source: {beat.source}"], [cap, source])
        built = Built([sec])
        built.probe("ventricle_cap", chamber, cap.name)
        built.probe("ventricle_source", chamber, source.name)
        built.probe("heart_elements", cap.name)
        built.probe("heart_elements", source.name)
        built.probe("capacitor_group", cap.name, "heart")
        return built
