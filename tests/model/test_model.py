"""The Model's changes: each checked against the data files' own ranges, with the data files' words."""

import pytest

import generator as hs
from generator.errors import InputError


def test_api_changes_keep_the_data_files_ranges():
    model = hs.Model.default()
    for kw in (dict(r_pa_s_per_ml=1e300), dict(c_ml_per_pa=1e-300), dict(l_pa_s2_per_ml=1e300)):
        with pytest.raises(InputError, match="out of range"):
            model.with_block("arterioles", **kw)
    with pytest.raises(InputError, match=r"'leak_resistance_pa_s_per_ml' out of range"):
        model.with_valve_regurgitation("mitral", 1e-300)
    with pytest.raises(InputError, match=r"'length_fraction' out of range"):
        model.with_stenosis("thoracic_aorta", 50, length_fraction=1e-300)
    with pytest.raises(InputError, match="an empty list of vessels"):
        model.with_stiffening(2, vessels=[])


def test_a_block_property_the_circuit_does_not_use_is_refused():
    """with_block('left_ventricle', r_pa_s_per_ml=1) was recorded as a change, the deck identical (issue 21):
    the paper model's ventricles are a PWL source behind a series C (no R, no L), its arterioles R and C
    with C on the inlet (no L). Each is refused by name; what the deck uses is still taken."""
    model = hs.Model.default()
    for block, prop, element in (("left_ventricle", "r_pa_s_per_ml", "resistance"),
                                 ("right_ventricle", "l_pa_s2_per_ml", "inertance"),
                                 ("arterioles", "l_pa_s2_per_ml", "inertance")):
        with pytest.raises(InputError, match=rf"block {block} has no {element} element in the paper model's "
                                             rf"circuit: '{prop}' would change nothing \(value '{prop}'\)"):
            model.with_block(block, **{prop: 1})
        with pytest.raises(InputError, match="would change nothing"):
            model.with_parameter(f"block.{block}.{prop}", 1)
        with pytest.raises(InputError, match="would change nothing"):
            model.check_parameter_path(f"block.{block}.{prop}")  # a sweep refuses it before it runs
    assert model.with_block("left_ventricle", c_ml_per_pa=0.03).changes == ("block left_ventricle: c_ml_per_pa = 0.03",)
    assert model.with_block("veins_1", l_pa_s2_per_ml=0.001).changes == ("block veins_1: l_pa_s2_per_ml = 0.001",)


def test_an_arterial_block_cannot_hold_ten_times_the_arterial_trees_compliance(data_copy):
    """Arterioles of 100 ml/Pa (inside the block column's range, meant for veins) gave a left atrium of
    -98 mmHg; a systemic-arterial block is held to 0.1 ml/Pa, in the API and in blocks.csv."""
    from conftest import edit
    from generator.model import data

    model = hs.Model.default()
    with pytest.raises(InputError, match=r"block 'arterioles': 'c_ml_per_pa' out of range for a systemic arterial "
                                         r"block .*\(value '100' ml/Pa\); allowed: > 1e-07 and ≤ 0.1 ml/Pa"):
        model.with_block("arterioles", c_ml_per_pa=100)
    assert model.with_block("arterioles", c_ml_per_pa=0.1).block("arterioles").c_m3_per_pa == pytest.approx(1e-7)
    assert model.with_block("veins_1", c_ml_per_pa=100)  # a venous block may (the column's range)
    edit(data_copy / "blocks.csv", "arterioles,systemic_arterial,72,0,0.0014,", "arterioles,systemic_arterial,72,0,0.3,")
    with pytest.raises(InputError, match=r"blocks.csv, row 1, column 'c_ml_per_pa': block 'arterioles': 'c_ml_per_pa' "
                                         r"out of range for a systemic arterial block"):
        data.load(data_copy)


def test_a_block_column_the_circuit_does_not_use_is_refused_in_blocks_csv(data_copy):
    """The same no-op written into the data file: the paper model's ventricles take no R or L, its
    arterioles no L; blocks.csv must hold 0 there (it does), else every one is named with its row."""
    from conftest import edit
    from generator.model import data

    edit(data_copy / "blocks.csv", "left_ventricle,heart,0,0,0.025,", "left_ventricle,heart,1,0,0.025,")
    edit(data_copy / "blocks.csv", "arterioles,systemic_arterial,72,0,", "arterioles,systemic_arterial,72,0.5,")
    with pytest.raises(InputError) as e:
        data.load(data_copy)
    text = str(e.value)
    assert "2 problems in the input" in text
    assert ("blocks.csv, row 11, column 'r_pa_s_per_ml': block 'left_ventricle' has no resistance element in the "
            "paper model's circuit: 'r_pa_s_per_ml' would change nothing (value '1'); allowed: 0") in text
    assert "row 1, column 'l_pa_s2_per_ml': block 'arterioles' has no inertance element" in text
