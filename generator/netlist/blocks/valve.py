"""Valve: a flow meter in series with a diode model of ``models/diodes.lib``.

A 0 V source (the flow meter, current = valve flow, anode side) in series with a diode
or diode subcircuit::

    upstream ──(V_flow_x 0 V)── x_in ──▶|── downstream

Equations: the diode's (Shockley's with the card's series resistance, breakdown and capacitance;
``docs/valve-diodes.md``): forward flow through a small resistance, almost none backwards.

Parameters (``data/valve_sets.csv``): the diode model of each valve in the chosen valve set, with
its source. Model changes: an added series resistance (valve stenosis) and a leak across the
valve (regurgitation), in Pa s/ml.

Usage in a variant's loop::

    step("valve", "aortic", upstream="left_ventricle", downstream="aortic_root")

Probes: the meter (``V_flow_<valve>``, whose current is the valve flow); every element of it is a
heart element.
"""

from __future__ import annotations

from generator.io.files import number
from generator.model import units
from generator.model.variants import Step
from generator.netlist.blocks.base import Block, Built, Context, source_line
from generator.netlist.circuit import Element, Section

SUBCIRCUIT_MODELS = ("D120NQ045", "QSCH5545")  # models/diodes.lib .subckt names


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


class Valve(Block):
    name = "valve"

    def build(self, step: Step, ctx: Context) -> Built:
        valve, model, conv = step.name, ctx.model, ctx.conv
        valve_set = model.options.valve_set
        v = ctx.data.valve_sets[valve_set][valve]
        series = model.valve_series_r_of(valve)
        leak = model.valve_leak_r_of(valve)
        elements = valve_elements(valve, v.model, str(step.get("upstream")), str(step.get("downstream")),
                                  conv.ohm(series) if series else None, conv.ohm(leak) if leak else None)
        notes = [source_line(ctx, v.source, ("valves",), f"{valve_set} {valve}")]
        if series:
            notes.append(f"valve stenosis: + {number(units.resistance_si_to_pa_s_per_ml(series))} Pa s/ml in series")
        if leak:
            notes.append(f"regurgitation: leak of {number(units.resistance_si_to_pa_s_per_ml(leak))} Pa s/ml across it")
        built = Built([Section(f"{valve} valve ({v.model}, valve set '{valve_set}')", notes, elements)])
        built.probe("valve_meter", valve, f"V_flow_{valve}")
        for e in elements:
            built.probe("heart_elements", e.name)
        return built
