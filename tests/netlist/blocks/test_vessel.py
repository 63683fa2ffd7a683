"""The arterial trees: the compartment chain worked by hand, and formulas (1)-(3) from Table 1's row."""

import math

import pytest
from helpers import DATA, by_name, context, rows

from generator.model.model import Model
from generator.model.variants import step
from generator.netlist.blocks import REGISTRY
from generator.netlist.blocks.vessel import chain


def test_l_sections():
    els = chain("v", "in", "out", [(1.0, 2.0, 3.0, 0.0, None), (4.0, 5.0, 6.0, 0.0, None)], {})
    assert [(e.name, e.nodes, e.value) for e in els] == [
        ("R_v_1", ("in", "v_1_mid"), 1.0), ("L_v_1", ("v_1_mid", "v_1"), 2.0), ("C_v_1", ("v_1", "0"), 3.0),
        ("R_v_2", ("v_1", "v_2_mid"), 4.0), ("L_v_2", ("v_2_mid", "out"), 5.0), ("C_v_2", ("out", "0"), 6.0)]


def test_pi_sections_put_half_of_each_compartment_at_both_ends():
    els = by_name(chain("v", "in", "out", [(1.0, 2.0, 3.0, 0.0, None), (4.0, 5.0, 6.0, 0.0, None)], {}, pi=True))
    assert els["C_v_in"].nodes == ("in", "0") and els["C_v_in"].value == 1.5
    assert els["C_v_1"].value == 4.5  # (3 + 6) / 2
    assert els["C_v_2"].nodes == ("out", "0") and els["C_v_2"].value == 3.0


def test_valve_fed_first_compartment_alone_is_a_pi_section():
    els = by_name(chain("v", "in", "out", [(1.0, 2.0, 3.0, 0.0, None), (4.0, 5.0, 6.0, 0.0, None)], {},
                        valve_fed=True))
    assert (els["C_v_in"].value, els["C_v_1"].value, els["C_v_2"].value) == (1.5, 1.5, 6.0)


def test_kelvin_voigt_wall_and_viscous_ladder():
    els = by_name(chain("v", "in", "out", [(1.0, 2.0, 4.0, 0.02, (0.5, 3.0, 7.0))], {}))
    # the wall: tau / C in series with C; the ladder: L_inf, then R_x || L_x
    assert els["R_v_1_wall"].nodes == ("out", "v_1_wall") and els["R_v_1_wall"].value == pytest.approx(0.005)
    assert els["C_v_1"].nodes == ("v_1_wall", "0")
    assert els["L_v_1"].nodes == ("v_1_mid", "v_1_visc") and els["L_v_1"].value == 0.5
    assert els["R_v_1_x"].nodes == ("v_1_visc", "out") and els["R_v_1_x"].value == 3.0
    assert els["L_v_1_x"].nodes == ("v_1_visc", "out") and els["L_v_1_x"].value == 7.0


def test_paper_tree_values_are_formulas_1_to_3_of_table_1():
    model = Model.default(compartments_for={"thoracic_aorta": 2})
    built = REGISTRY["arterial_tree"].build(step("arterial_tree", root="root", terminal_node="term"), context(model))
    els = by_name(e for s in built.sections for e in s.elements)
    row = rows(DATA / "vessels.csv", "vessel")["thoracic_aorta"]
    blood = rows(DATA / "blood.csv", "parameter")
    mu, rho = float(blood["viscosity"]["value"]), float(blood["density"]["value"])
    a, l = float(row["area_cm2"]) * 1e-4, float(row["length_cm"]) * 1e-2
    r, h, e = float(row["radius_cm"]) * 1e-2, float(row["thickness_cm"]) * 1e-2, float(row["youngs_modulus_mpa"]) * 1e6
    r_si, l_si, c_si = 8 * math.pi * mu * l / a ** 2, 9 * rho * l / (4 * a), 3 * math.pi * r ** 3 * l / (2 * e * h)
    # paper convention: Ohm = Pa s/m3 x 1e-3; H = Pa s2/m3 x 1e-12 (1 Pa s2/ml = 1 uH); F = m3/Pa x 1e3; two halves
    assert els["R_thoracic_aorta_1"].value == pytest.approx(r_si * 1e-3 / 2, rel=1e-9)
    assert els["L_thoracic_aorta_2"].value == pytest.approx(l_si * 1e-12 / 2, rel=1e-9)
    assert els["C_thoracic_aorta_2"].value == pytest.approx(c_si * 1e3 / 2, rel=1e-9)
    assert els["C_thoracic_aorta_2"].nodes == ("thoracic_aorta_out", "0")
    # Table 1 prints them too (kOhm, uH, uF): the same within its rounding
    assert r_si * 1e-6 == pytest.approx(float(row["paper_r_kohm"]), rel=2e-3)


def test_paper_terminal_vessels_end_on_the_shared_node_and_are_read_before_it():
    model = Model.default()
    built = REGISTRY["arterial_tree"].build(step("arterial_tree", root="root", terminal_node="term"), context(model))
    els = by_name(e for s in built.sections for e in s.elements)
    assert len(built.sections) == 36
    assert els["L_r_radial_1"].nodes[1] == "term" and els["C_r_radial_1"].nodes == ("term", "0")
    parent = next(v.parent for v in model.data.vessels if v.name == "r_radial")
    assert built.probes["vessel_node"]["r_radial"] == f"{parent}_out"  # one compartment: its inlet
    assert built.probes["vessel_node"]["thoracic_aorta"] == "thoracic_aorta_out"
    assert els["R_asc_aorta_1"].nodes[0] == "root" and "C_asc_aorta_in" in els  # fed by the valve
    assert built.probes["vessel_flow"]["asc_aorta"] == "L_asc_aorta_1"


def test_outlet_distances_add_up_along_the_tree():
    model = Model.default()
    built = REGISTRY["arterial_tree"].build(step("arterial_tree", root="root", terminal_node="term"), context(model))
    lengths = {n: float(r["length_cm"]) / 100 for n, r in rows(DATA / "vessels.csv", "vessel").items()}
    d = built.probes["outlet_distance_m"]
    assert d["asc_aorta"] == pytest.approx(lengths["asc_aorta"])
    assert d["thoracic_aorta"] == pytest.approx(lengths["asc_aorta"] + lengths["thoracic_aorta"])


def test_wave_tree_has_pi_sections_walls_and_ladders_and_no_shared_node():
    model = Model.physiological()
    built = REGISTRY["wave_tree"].build(step("wave_tree", root="root"), context(model))
    els = by_name(e for s in built.sections for e in s.elements)
    assert "C_r_radial_in" in els and els["L_r_radial_1"].nodes[1].endswith("_visc")
    assert any(n.endswith("_wall") for n in els["R_asc_aorta_1_wall"].nodes)
    n = sum(1 for name in els if name.startswith("L_r_radial_") and not name.endswith("_x"))
    assert built.probes["vessel_node"]["r_radial"] == "r_radial_out" and f"L_r_radial_{n}" in els


def test_a_stenosis_in_the_wave_tree_adds_a_young_tsai_source_behind_a_meter():
    model = Model.physiological().with_stenosis("r_int_carotid", 90)
    built = REGISTRY["wave_tree"].build(step("wave_tree", root="root"), context(model))
    els = by_name(e for s in built.sections for e in s.elements)
    assert els["V_r_int_carotid_stenosis"].value == 0.0
    assert els["B_r_int_carotid_stenosis"].expr.endswith("*abs(i(V_r_int_carotid_stenosis))*i(V_r_int_carotid_stenosis)")
    assert els["R_r_int_carotid_1"].nodes[0] == "r_int_carotid_distal"
    paper = by_name(e for s in REGISTRY["arterial_tree"].build(
        step("arterial_tree", root="root", terminal_node="term"),
        context(Model.default().with_stenosis("r_int_carotid", 90))).sections for e in s.elements)
    assert "B_r_int_carotid_stenosis" not in paper  # the paper model keeps formula (1) alone


def test_outlet_distances_do_not_depend_on_the_row_order_of_the_topology(tmp_path):
    """topology.csv with its rows reversed (every child before its parent): the same distance from the
    valve for every vessel (each was its own length alone, the parent not yet reached, before)."""
    from generator.model import data
    lines = (DATA / "topology.csv").read_text().splitlines()
    (tmp_path / "topology.csv").write_text("\n".join([lines[0]] + lines[:0:-1]) + "\n")
    reversed_model = Model(data.load(DATA, topology=tmp_path / "topology.csv"))
    assert reversed_model.data.vessels[0].name != "asc_aorta"
    built = {}
    for name, model in (("file order", Model.default()), ("reversed", reversed_model)):
        built[name] = REGISTRY["arterial_tree"].build(step("arterial_tree", root="root", terminal_node="term"),
                                                      context(model)).probes["outlet_distance_m"]
    assert built["reversed"] == pytest.approx(built["file order"], rel=1e-12)
    assert built["reversed"]["r_femoral"] > 0.5  # the whole path, not the femoral's own length
