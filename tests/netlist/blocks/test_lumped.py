"""The lumped block: R (and L) in series, C at the outlet, from blocks.csv, in both conventions."""

import pytest
from helpers import DATA, by_name, context, rows

from generator.model.model import Model
from generator.model.variants import step
from generator.netlist.blocks import REGISTRY


def test_veins_1_is_r_then_l_then_c_with_the_table_values_in_spice_units():
    row = rows(DATA / "blocks.csv", "block")["veins_1"]
    built = REGISTRY["lumped"].build(step("lumped", "veins_1", inlet="a", outlet="b", title="t"),
                                     context(Model.default()))
    (sec,) = built.sections
    e = by_name(sec.elements)
    assert [x.name for x in sec.elements] == ["R_veins_1", "L_veins_1", "C_veins_1"]
    # 1 Pa s/ml = 1 kOhm; paper convention: 1 Pa s2/ml = 1 uH; 1 ml/Pa = 1000 uF
    assert e["R_veins_1"].nodes == ("a", "veins_1_mid") and e["R_veins_1"].value == pytest.approx(
        float(row["r_pa_s_per_ml"]) * 1e3, rel=1e-12)
    assert e["L_veins_1"].nodes == ("veins_1_mid", "b") and e["L_veins_1"].value == pytest.approx(
        float(row["l_pa_s2_per_ml"]) * 1e-6, rel=1e-12)
    assert e["C_veins_1"].nodes == ("b", "0") and e["C_veins_1"].value == pytest.approx(
        float(row["c_ml_per_pa"]) * 1e-3, rel=1e-12)
    assert built.probes["capacitor_group"] == {"C_veins_1": row["group"]}
    assert built.probes["vessel_node"] == {"veins_1": "b"}


def test_the_consistent_convention_gives_kilohenries():
    row = rows(DATA / "blocks.csv", "block")["veins_1"]
    built = REGISTRY["lumped"].build(step("lumped", "veins_1", inlet="a", outlet="b", title="t"),
                                     context(Model.default(convention="consistent")))
    assert by_name(built.sections[0].elements)["L_veins_1"].value == pytest.approx(
        float(row["l_pa_s2_per_ml"]) * 1e3, rel=1e-12)  # 1 Pa s2/ml = 1 kH


def test_a_block_without_inertance_has_no_inductor_and_an_atrium_is_read_at_its_own_node():
    built = REGISTRY["lumped"].build(step("lumped", "right_atrium", inlet="v", outlet="right_atrium", title="t"),
                                     context(Model.default()))
    assert [x.name for x in built.sections[0].elements] == ["R_right_atrium", "C_right_atrium"]
    assert by_name(built.sections[0].elements)["R_right_atrium"].nodes == ("v", "right_atrium")
    assert built.probes["vessel_node"] == {"right_atrium": "right_atrium"}


def test_c_at_inlet_and_valve_fed():
    ctx = context(Model.default())
    row = rows(DATA / "blocks.csv", "block")
    inlet = REGISTRY["lumped"].build(step("lumped", "arterioles", inlet="a", outlet="b", title="t", c_at_inlet=True),
                                     ctx).sections[0].elements
    assert [(x.name, x.nodes) for x in inlet] == [("C_arterioles", ("a", "0")), ("R_arterioles", ("a", "b"))]
    fed = by_name(REGISTRY["lumped"].build(step("lumped", "pulm_arteries", inlet="a", outlet="b", title="t",
                                                valve_fed=True), ctx).sections[0].elements)
    half = float(row["pulm_arteries"]["c_ml_per_pa"]) * 1e-3 / 2
    assert fed["C_pulm_arteries_in"].nodes == ("a", "0") and fed["C_pulm_arteries_in"].value == pytest.approx(half)
    assert fed["C_pulm_arteries"].nodes == ("b", "0") and fed["C_pulm_arteries"].value == pytest.approx(half)


def test_initial_conditions_are_taken_by_element_name():
    built = REGISTRY["lumped"].build(step("lumped", "veins_1", inlet="a", outlet="b", title="t"),
                                     context(Model.default(), ic={"C_veins_1": 7.5, "L_veins_1": 1e-4}))
    e = by_name(built.sections[0].elements)
    assert (e["C_veins_1"].ic, e["L_veins_1"].ic, e["R_veins_1"].ic) == (7.5, 1e-4, None)
