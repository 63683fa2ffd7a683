"""svZeroDSolver export (generator/formats/svzerod.py) of the open-loop tree (generator/netlist/open_tree.py):
values by hand in cgs, the network's structure, determinism. No simulator: a synthetic inflow."""

import json
import math

import numpy as np
import pytest

from generator.errors import InputError
from generator.formats import svzerod
from generator.model import units
from generator.model.model import Model
from generator.netlist import compartments, open_tree
from generator.netlist.circuit import check

PERIOD = 0.8203445447087776
PD_MMHG = 5.0


def synthetic_tree(model: Model) -> open_tree.OpenTree:
    t = np.linspace(0.0, PERIOD, 101)
    q_ml_s = 100.0 + 300.0 * np.maximum(np.sin(2 * np.pi * t / PERIOD), 0.0)
    t, q = open_tree.periodic_inflow(t[:-1], q_ml_s[:-1] * units.M3_PER_ML, PERIOD, 100)
    return open_tree.build(model, t, q, units.mmhg_to_pa(PD_MMHG))


@pytest.fixture(scope="module")
def paper():
    model = Model.default()
    return model, svzerod.to_config(synthetic_tree(model))


@pytest.fixture(scope="module")
def physiological():
    model = Model.physiological()
    return model, svzerod.to_config(synthetic_tree(model))


def vessel(config, name):
    return next(v for v in config["vessels"] if v["vessel_name"] == name)


def bc(config, name):
    return next(b for b in config["boundary_conditions"] if b["bc_name"] == name)


def test_units_are_cgs_by_hand():
    # 1 Pa s/ml = 10 dyn/cm^2 per cm^3/s; 1 ml/Pa = 0.1 cm^5/dyn; 1 mmHg = 1333.22 dyn/cm^2
    assert svzerod.cgs("resistance", units.resistance_pa_s_per_ml_to_si(1.0)) == pytest.approx(10.0)
    assert svzerod.cgs("inertance", units.inertance_pa_s2_per_ml_to_si(1.0)) == pytest.approx(10.0)
    assert svzerod.cgs("compliance", units.compliance_ml_per_pa_to_si(1.0)) == pytest.approx(0.1)
    assert svzerod.cgs("pressure", units.mmhg_to_pa(1.0)) == pytest.approx(1333.22387415)
    assert svzerod.cgs("flow", 1e-6) == pytest.approx(1.0)
    assert svzerod.cgs("stenosis_coefficient", 1e12) == pytest.approx(10.0)  # 1 Pa s^2/ml^2 = 10 dyn s^2/cm^8


def test_paper_vessels_carry_the_element_table(paper):
    model, config = paper
    part = compartments.parts(model, model.vessel("r_femoral"), 1)[0]
    v = vessel(config, "r_femoral_1")["zero_d_element_values"]
    assert v["R_poiseuille"] == pytest.approx(10 * units.resistance_si_to_pa_s_per_ml(part.r_pa_s_per_m3), rel=1e-9)
    assert v["C"] == pytest.approx(0.1 * units.compliance_si_to_ml_per_pa(part.c_m3_per_pa), rel=1e-9)
    # the paper convention's L as its deck simulates it: Table 1's number read as uH, 1e-9 of formula (2)'s
    assert v["L"] == pytest.approx(10 * units.inertance_si_to_pa_s2_per_ml(part.l_pa_s2_per_m3) * 1e-9, rel=1e-9)
    assert v["stenosis_coefficient"] == 0.0
    assert len(config["vessels"]) == 36 + 1  # one compartment a vessel, one zero vessel for the periphery


def test_paper_periphery_is_one_rcr_of_the_arterioles_and_capillaries(paper):
    _, config = paper
    values = bc(config, "periphery")["bc_values"]
    # blocks.csv: arterioles 72 Pa s/ml, 0.0014 ml/Pa; capillaries 13.82789598 Pa s/ml
    assert values == pytest.approx({"Rp": 0.0, "C": 0.00014, "Rd": 10 * (72 + 13.82789598), "Pd": PD_MMHG * 1333.22387415})
    carrier = vessel(config, "periphery_carrier")
    assert carrier["boundary_conditions"] == {"outlet": "periphery"}
    junction = next(j for j in config["junctions"] if j["junction_name"] == "J_arterioles_in")
    assert junction["outlet_vessels"] == [carrier["vessel_id"]]
    assert len(junction["inlet_vessels"]) == len(Model.default().terminal_vessels) == 21


def test_physiological_beds_are_rcr_outlets(physiological):
    model, config = physiological
    rcr = [b for b in config["boundary_conditions"] if b["bc_type"] == "RCR"]
    assert sorted(b["bc_name"] for b in rcr) == sorted(b.name for b in model.data.beds)
    femoral = bc(config, "r_profundis_bed")["bc_values"]
    bed = next(b for b in model.data.beds if b.name == "r_profundis_bed")
    p = model.data.parameters  # beds.csv R1 + R2 and C, times the model's bed scales (blocks/bed.py)
    total = units.resistance_si_to_pa_s_per_ml(bed.r1_pa_s_per_m3 + bed.r2_pa_s_per_m3) * p["bed_resistance_scale"].value
    c = units.compliance_si_to_ml_per_pa(bed.c_m3_per_pa) * p["bed_compliance_scale"].value
    assert femoral["Rp"] + femoral["Rd"] == pytest.approx(10 * total, rel=1e-9)
    assert femoral["C"] == pytest.approx(0.1 * c, rel=1e-9)
    notes = " ".join(config["hemospice"]["approximations"])
    assert "elastic_walls" in notes and "womersley_viscous_loss" in notes and "open_loop" in notes


def test_network_is_connected_once(physiological, paper):
    for _, config in (paper, physiological):
        ids = [v["vessel_id"] for v in config["vessels"]]
        assert ids == list(range(len(ids)))
        inlets = [i for j in config["junctions"] for i in j["inlet_vessels"]]
        outlets = [i for j in config["junctions"] for i in j["outlet_vessels"]]
        bcs = [v.get("boundary_conditions", {}) for v in config["vessels"]]
        for vid, b in zip(ids, bcs):  # each vessel: its inlet from a junction or the inflow, its outlet into one or a BC
            assert (vid in outlets) + ("inlet" in b) == 1, vid
            assert (vid in inlets) + ("outlet" in b) == 1, vid
        named = [b["outlet"] for b in bcs if "outlet" in b] + [b["inlet"] for b in bcs if "inlet" in b]
        assert sorted(named) == sorted(b["bc_name"] for b in config["boundary_conditions"])


def test_stenosis_coefficient_is_young_tsai_on_the_first_compartment():
    model = Model.physiological().with_stenosis("r_femoral", 70)
    config = svzerod.to_config(synthetic_tree(model))
    first = vessel(config, "r_femoral_1")["zero_d_element_values"]["stenosis_coefficient"]
    # Kt rho / (2 A0^2) (A0/A1 - 1)^2: A1 = 0.3 A0, Kt = 1.52 (model.csv)
    a0 = model.vessel("r_femoral").properties.area_m2  # untapered at the middle of a whole-length stenosis: check
    rho = model.data.density_kg_m3
    taper = model.vessel("r_femoral").properties.taper_area_ratio
    a_mid = a0 * (1 + (taper ** 0.5 - 1) * 0.5) ** 2
    by_hand = 1.52 * rho / (2 * a_mid ** 2) * (1 / 0.3 - 1) ** 2 * 1e-11
    assert first == pytest.approx(by_hand, rel=1e-9)
    others = [v["zero_d_element_values"]["stenosis_coefficient"] for v in config["vessels"]
              if v["vessel_name"] != "r_femoral_1"]
    assert not any(others)


def test_text_is_deterministic_json_with_its_mark(paper):
    model, config = paper
    text = svzerod.dumps(config)
    assert text == svzerod.dumps(svzerod.to_config(synthetic_tree(model)))
    assert text.startswith(svzerod.MARK) and text.endswith("}\n")
    assert json.loads(text) == config
    assert config["hemospice"]["units"]["pressure"] == "dyn/cm^2"
    inflow = bc(config, "INFLOW")["bc_values"]
    assert inflow["t"][0] == 0.0 and inflow["t"][-1] == pytest.approx(PERIOD) and inflow["Q"][0] == inflow["Q"][-1]


def test_open_loop_circuit_passes_the_circuit_check(physiological):
    model, _ = physiological
    tree = synthetic_tree(model.with_stenosis("r_femoral", 70))
    circuit = open_tree.circuit(tree, 100, 2)
    check(circuit)
    names = {e.name for e in circuit.elements()}
    assert "B_r_femoral_1_stenosis" in names and "I_inflow" in names
    inflow = next(e for e in circuit.elements() if e.name == "I_inflow")
    assert inflow.pwl[-1][0] == pytest.approx(2 * PERIOD) and len(inflow.pwl) == 201
    assert math.isclose(inflow.pwl[0][1], open_tree.CONSISTENT.amp_per_si * tree.inflow_m3_s[0])


def test_public_api_name():
    import generator as hs

    assert hs.to_svzerod is svzerod.export


def structure(tree: open_tree.OpenTree):
    """Each segment's upstream segments and each outlet's feeding segments, by name (node names of
    terminal ends are not part of svZeroDSolver's file)."""
    feeding = {}
    for s in tree.segments:
        feeding.setdefault(s.outlet, []).append(s.name)
    ups = {s.name: sorted(feeding.get(s.inlet, [])) + (["<inflow>"] if s.inlet == tree.root else []) for s in tree.segments}
    return ups, {o.name: sorted(feeding.get(o.node, [])) for o in tree.outlets}


@pytest.mark.parametrize("make", [Model.default, lambda: Model.physiological().with_stenosis("r_femoral", 70)],
                         ids=["paper", "physiological_stenosis"])
def test_export_then_import_gives_the_same_elements(make):
    tree = synthetic_tree(make())
    back = svzerod.to_tree(svzerod.to_config(tree))
    assert [s.name for s in back.segments] == [s.name for s in tree.segments]
    for a, b in zip(tree.segments, back.segments):
        assert (b.r, b.c, b.l, b.s) == pytest.approx((a.r, a.c, a.l, a.s), rel=1e-9, abs=0), a.name
    assert [o.name for o in back.outlets] == [o.name for o in tree.outlets]
    for a, b in zip(tree.outlets, back.outlets):
        assert (b.rp, b.c, b.rd, b.pd) == pytest.approx((a.rp, a.c, a.rd, a.pd), rel=1e-9, abs=0), a.name
    assert structure(back) == structure(tree)
    assert back.inflow_m3_s == pytest.approx(tree.inflow_m3_s, rel=1e-9, abs=1e-15)
    assert back.approximations == tree.approximations


def test_import_names_each_block_it_does_not_support():
    config = svzerod.to_config(synthetic_tree(Model.default()))
    config["vessels"][3]["zero_d_element_type"] = "BloodVesselX"
    config["boundary_conditions"].append({"bc_name": "OUT2", "bc_type": "UNKNOWN_BC", "bc_values": {}})
    config["closed_loop_blocks"] = []
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(config)
    text = str(exc.value)
    assert "block type not supported by the import" in text and "BloodVesselX" in text and "UNKNOWN_BC" in text
    assert "section not supported by the import" in text and "closed_loop_blocks" in text


def hand_made_case(q_cm3_s=2.2):
    """Constant flow -> one R-only vessel -> RCR (cgs): R = 100, Rp = 1000, C = 1e-4, Rd = 1000, Pd = 0."""
    return {"boundary_conditions": [{"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [q_cm3_s] * 3, "t": [0.0, 0.5, 1.0]}},
                                    {"bc_name": "OUT", "bc_type": "RCR", "bc_values": {"Rp": 1000.0, "C": 1e-4, "Rd": 1000.0, "Pd": 0.0}}],
            "junctions": [], "simulation_parameters": {"number_of_cardiac_cycles": 5, "number_of_time_pts_per_cardiac_cycle": 101},
            "vessels": [{"vessel_id": 0, "vessel_name": "branch0_seg0", "zero_d_element_type": "BloodVessel",
                         "boundary_conditions": {"inlet": "INFLOW", "outlet": "OUT"},
                         "zero_d_element_values": {"R_poiseuille": 100.0}}]}


@pytest.mark.simulator
def test_an_imported_r_only_vessel_makes_a_deck_with_the_steady_pressure_by_hand(tmp_path):
    from generator.run import engines
    from generator.netlist import text

    tree = svzerod.to_tree(hand_made_case())
    (seg,) = tree.segments
    assert (seg.r, seg.c, seg.l) == (pytest.approx(1e7), 0.0, 0.0)  # 100 dyn s/cm^5 = 1e7 Pa s/m^3
    circuit = open_tree.circuit(tree, 100, 5)
    check(circuit)
    deck = tmp_path / "case.cir"
    deck.write_text(text.write(circuit))
    raw = engines.run_cli(deck, tmp_path, "case", progress=False)
    # after 5 tau (Rd C = 0.1 s) of constant flow: P_in = Q (R + Rp + Rd) + Pd = 2.2 x 2100 = 4620 dyn/cm^2
    p_mmhg = open_tree.CONSISTENT.pressure_mmhg(raw["v(aortic_root)"][-1])
    assert p_mmhg == pytest.approx(4620 / 1333.22387415, rel=1e-6)


def test_a_coronary_outlet_and_a_pressure_inflow_read_back_the_same():
    """to_tree, to_config, to_tree: a CORONARY outlet's seven values and a PRESSURE inflow survive (cgs in, cgs out)."""
    coronary = {"bc_name": "COR", "bc_type": "CORONARY", "bc_values": {"Ra1": 300.0, "Ra2": 500.0, "Rv1": 200.0, "Ca": 2e-4,
                                                                       "Cc": 5e-4, "Pim": [2000.0, 2000.0], "t": [0.0, 0.8], "P_v": 500.0}}
    config = {"boundary_conditions": [{"bc_name": "IN", "bc_type": "PRESSURE", "bc_values": {"P": [1e4, 1.2e4, 1e4], "t": [0.0, 0.4, 0.8]}},
                                      coronary],
              "vessels": [{"vessel_id": 0, "vessel_name": "v0", "zero_d_element_type": "BloodVessel",
                           "boundary_conditions": {"inlet": "IN", "outlet": "COR"},
                           "zero_d_element_values": {"R_poiseuille": 100.0, "C": 1e-4, "L": 2.0}}]}
    tree = svzerod.to_tree(config)
    assert tree.inflow_m3_s == () and tree.inflow_pressure_pa == pytest.approx((1e3, 1.2e3, 1e3))  # 1 dyn/cm^2 = 0.1 Pa
    back = svzerod.to_config(tree)
    assert back["boundary_conditions"][0]["bc_type"] == "PRESSURE"
    for key in ("P", "t"):
        assert back["boundary_conditions"][0]["bc_values"][key] == pytest.approx(config["boundary_conditions"][0]["bc_values"][key])
    cor = back["boundary_conditions"][1]
    assert cor["bc_type"] == "CORONARY" and sorted(cor["bc_values"]) == sorted(coronary["bc_values"])
    for key, value in coronary["bc_values"].items():
        assert cor["bc_values"][key] == pytest.approx(value), key
    assert svzerod.to_tree(back).outlets == tree.outlets


@pytest.mark.simulator
def test_the_exported_inflows_mean_is_the_models_cardiac_output():
    """The export's FLOW (500 points a beat, read linearly by svZeroDSolver) carries the model's beat volume: its
    trapezoidal mean is summary.json's cardiac output to 1e-6 (linear samples were 0.17 % off: 99.29 for 99.12)."""
    from generator.simulation.solution import simulate
    from simulators import require_ngspice

    require_ngspice()
    model = Model.default()
    sol = simulate(model)
    inflow = bc(svzerod.to_config(svzerod.tree_of(model, sol)), "INFLOW")["bc_values"]
    assert len(inflow["t"]) == svzerod.INFLOW_POINTS + 1 and inflow["Q"][-1] == inflow["Q"][0]
    mean_ml_s = np.trapezoid(inflow["Q"], inflow["t"]) / inflow["t"][-1]  # cm^3/s = ml/s
    assert mean_ml_s == pytest.approx(sol.summary["cardiac_output_ml_s"], rel=1e-6)


def test_a_single_point_inflow_is_a_constant_over_the_cycle():
    """svZeroDSolver reads an inflow of one value (t [0.0]) as a constant; the deck was '.tran 0 0 0 0'."""
    config = {"simulation_parameters": {"number_of_cardiac_cycles": 2, "number_of_time_pts_per_cardiac_cycle": 11},
              "boundary_conditions": [{"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [5.0], "t": [0.0]}},
                                      {"bc_name": "OUT", "bc_type": "RESISTANCE", "bc_values": {"R": 100.0, "Pd": 0.0}}],
              "vessels": [{"vessel_id": 0, "vessel_name": "v", "zero_d_element_type": "BloodVessel",
                           "boundary_conditions": {"inlet": "INFLOW", "outlet": "OUT"},
                           "zero_d_element_values": {"R_poiseuille": 100.0}}]}
    tree = svzerod.to_tree(config)
    assert tree.inflow_time_s == (0.0, 1.0) and tree.period_s == 1.0  # no cardiac_period: svZeroDSolver's 1 s
    assert tree.inflow_m3_s == pytest.approx((5e-6, 5e-6))
    config["simulation_parameters"]["cardiac_period"] = 0.8
    assert svzerod.to_tree(config).period_s == 0.8
