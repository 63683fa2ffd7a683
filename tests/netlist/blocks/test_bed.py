"""The Windkessel beds: R1 - C - R2 from beds.csv; a bed that ends its vessel takes the vessel's
characteristic impedance as R1, read here from the built compartment's own L and C."""

import pytest
from helpers import DATA, by_name, context, rows

from generator.model.model import Model
from generator.model.variants import step
from generator.netlist.blocks import REGISTRY


def _built(model):
    ctx = context(model)
    tree = REGISTRY["wave_tree"].build(step("wave_tree", root="root"), ctx)
    beds = REGISTRY["beds"].build(step("beds", outlet="venules"), ctx)
    return by_name(e for s in tree.sections + beds.sections for e in s.elements), beds


def test_a_side_branch_keeps_its_own_r1_and_r2_from_the_table():
    model = Model.physiological()
    els, beds = _built(model)
    table = rows(DATA / "physiological" / "beds.csv", "bed")
    params = rows(DATA / "physiological" / "model.csv", "parameter")
    rs, cs = float(params["bed_resistance_scale"]["value"]), float(params["bed_compliance_scale"]["value"])
    side = next(b for b, r in table.items() if r["attach_fraction"] not in ("", "1"))
    r = table[side]
    assert els[f"R_{side}_1"].value == pytest.approx(float(r["r1_pa_s_per_ml"]) * rs * 1e3, rel=1e-9)
    assert els[f"R_{side}_2"].value == pytest.approx(float(r["r2_pa_s_per_ml"]) * rs * 1e3, rel=1e-9)
    assert els[f"C_{side}"].value == pytest.approx(float(r["c_ml_per_pa"]) * cs * 1e-3, rel=1e-9)
    assert els[f"R_{side}_2"].nodes == (f"{side}_wk", "venules")
    assert beds.probes["bed_attach"][side] == r["attach_to"] and beds.probes["vessel_node"][side] == f"{side}_wk"


def test_a_bed_that_ends_its_vessel_takes_its_characteristic_impedance():
    model = Model.physiological()
    els, beds = _built(model)
    table = rows(DATA / "physiological" / "beds.csv", "bed")
    params = rows(DATA / "physiological" / "model.csv", "parameter")
    rs = float(params["bed_resistance_scale"]["value"])
    bed, vessel = "r_int_carotid_bed", "r_int_carotid"
    n = max(int(name.rsplit("_", 1)[1]) for name in els if name.startswith(f"L_{vessel}_") and not name.endswith("_x"))
    # the last compartment: L = rho l / A (the ladder's first inductor), its C is twice the outlet's half
    z0 = (els[f"L_{vessel}_{n}"].value / (2 * els[f"C_{vessel}_{n}"].value)) ** 0.5
    total = (float(table[bed]["r1_pa_s_per_ml"]) + float(table[bed]["r2_pa_s_per_ml"])) * rs * 1e3
    assert els[f"R_{bed}_1"].value == pytest.approx(min(z0, total / 2), rel=1e-9)
    assert els[f"R_{bed}_1"].value + els[f"R_{bed}_2"].value == pytest.approx(total, rel=1e-9)
    assert els[f"V_{bed}"].nodes == (f"{vessel}_out", f"{bed}_in")
