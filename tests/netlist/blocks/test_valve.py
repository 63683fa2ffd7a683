"""The valve block: a 0 V meter, then the valve set's diode; a stenosis in series, a leak across."""

import pytest
from helpers import DATA, context

from generator.model.model import Model
from generator.model.variants import step
from generator.netlist.blocks import REGISTRY

import csv


def _model_of(valve_set: str, valve: str) -> str:
    with open(DATA / "valve_sets.csv", newline="") as f:
        return next(r["model"] for r in csv.DictReader(f) if r["valve_set"] == valve_set and r["valve"] == valve)


def test_meter_then_diode_of_the_valve_set():
    built = REGISTRY["valve"].build(step("valve", "aortic", upstream="lv", downstream="root"), context(Model.default()))
    els = built.sections[0].elements
    assert [(e.name, e.nodes, e.value, e.model) for e in els] == [
        ("V_flow_aortic", ("lv", "aortic_in"), 0.0, None),
        ("D_aortic", ("aortic_in", "root"), None, _model_of("default", "aortic"))]
    assert built.probes["valve_meter"] == {"aortic": "V_flow_aortic"}
    assert built.probes["heart_elements"] == {"V_flow_aortic", "D_aortic"}


def test_a_subcircuit_diode_is_an_x_element():
    built = REGISTRY["valve"].build(step("valve", "tricuspid", upstream="ra", downstream="rv"),
                                    context(Model.default(valve_set="paper")))
    assert _model_of("paper", "tricuspid") == "D120NQ045"
    assert built.sections[0].elements[1].name == "X_tricuspid"


def test_stenosis_in_series_and_a_leak_across():
    model = Model.default().with_valve_stenosis("aortic", 20).with_valve_regurgitation("aortic", 500)
    els = {e.name: e for e in REGISTRY["valve"].build(step("valve", "aortic", upstream="lv", downstream="root"),
                                                      context(model)).sections[0].elements}
    assert els["R_aortic_stenosis"].nodes == ("aortic_in", "aortic_valve")
    assert els["R_aortic_stenosis"].value == pytest.approx(20e3)  # 20 Pa s/ml = 20 kOhm
    assert els["D_aortic"].nodes == ("aortic_valve", "root")
    assert els["R_aortic_leak"].nodes == ("aortic_in", "root") and els["R_aortic_leak"].value == pytest.approx(500e3)
