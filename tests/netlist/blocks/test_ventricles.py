"""The ventricles: the PWL source repeats the table's beat; the elastance's emitted expression,
evaluated, starts at Emin and peaks at Ees."""

import math

import numpy as np
import pytest
from helpers import DATA, by_name, context, rows

from generator.model.model import Model
from generator.model.variants import step
from generator.netlist.blocks import REGISTRY

import csv


def test_pwl_source_repeats_the_tables_beat_behind_the_block_capacitor():
    model = Model.default()
    built = REGISTRY["pwl_ventricle"].build(step("pwl_ventricle", "left_ventricle", chamber="left"),
                                            context(model, beats=3))
    els = by_name(built.sections[0].elements)
    with open(DATA / "ventricle_sources.csv", newline="") as f:
        beat = [(float(r["t_fraction"]), float(r["pressure_mmhg"])) for r in csv.DictReader(f) if r["chamber"] == "left"]
    t, v = np.array(els["V_left_ventricle"].pwl).T
    period = model.period_s
    for k in range(3):
        for frac, p in beat:
            assert np.interp(k * period + frac * period, t, v) == pytest.approx(p, abs=1e-6)
    c = float(rows(DATA / "blocks.csv", "block")["left_ventricle"]["c_ml_per_pa"])
    assert els["C_left_ventricle"].nodes == ("left_ventricle", "left_ventricle_source")
    assert els["C_left_ventricle"].value == pytest.approx(c * 1e-3)
    assert built.probes["ventricle_cap"] == {"left": "C_left_ventricle"}


def _evaluate(expr: str, time: float, volume: float) -> float:
    body = expr.split("=", 1)[1].replace("v(left_ventricle_volume)", repr(volume))
    return eval(body, {"__builtins__": {}}, {"pow": pow, "floor": math.floor, "time": time})


def test_elastance_expression_starts_at_emin_and_peaks_at_ees():
    model = Model.physiological()
    built = REGISTRY["elastance_ventricle"].build(
        step("elastance_ventricle", "left_ventricle", chamber="left", inflow="mitral", outflow="aortic"), context(model))
    els = by_name(built.sections[0].elements)
    table = {r["parameter"]: float(r["value"]) for r in csv.DictReader(open(DATA / "physiological" / "elastance.csv"))
             if r["chamber"] == "left"}
    ees, emin, v0 = table["Ees"], table["Emin"], table["V0"]
    expr = els["B_left_ventricle"].expr
    assert _evaluate(expr, 0.0, v0 + 10) == pytest.approx(10 * emin, rel=1e-6)
    times = np.linspace(0, model.period_s, 4001)
    peak = max(_evaluate(expr, t, v0 + 1) for t in times)
    assert peak == pytest.approx(ees, rel=1e-3)
    assert _evaluate(expr, model.period_s * 1.3, v0 + 1) == pytest.approx(_evaluate(expr, model.period_s * 0.3, v0 + 1))
    assert els["B_left_ventricle_fill"].expr == "I=i(V_flow_mitral)-i(V_flow_aortic)"
    assert built.probes["ventricle_v0_ml"] == {"left": pytest.approx(v0)}
