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


def test_api_values_follow_one_rule_real_numbers_accepted():
    """int, float, NumPy scalars and 0-d arrays, Fraction and Decimal are numbers, converted once:
    the same model as the float. (Fraction raised a raw TypeError; np.array(0.8) and Decimal were
    refused as not a number.)"""
    import decimal
    import fractions

    import numpy as np

    model = hs.Model.default()
    same = [(lambda x: model.with_stiffening(x), (0.8, np.array(0.8), np.float64(0.8), decimal.Decimal("0.8"),
                                                  fractions.Fraction(4, 5))),
            (lambda x: model.with_valve_stenosis("aortic", x), (20.0, 20, np.int64(20), decimal.Decimal(20),
                                                                fractions.Fraction(20), np.array(20))),
            (lambda x: model.with_vessel("asc_aorta", length_cm=x), (4.0, np.float32(4), fractions.Fraction(8, 2))),
            (lambda x: model.with_stenosis("r_int_carotid", 50, length_fraction=x), (0.5, fractions.Fraction(1, 2)))]
    for make, values in same:
        models = [make(v) for v in values]
        assert all(m == models[0] for m in models), [m.changes for m in models]


@pytest.mark.parametrize("call,message", [
    (lambda m: m.with_valve_stenosis("aortic", "20"),
     "model change: aortic valve: 'resistance_pa_s_per_ml' not a real number (a str) (value '20' Pa s/ml); "
     "allowed: ≥ 0.01 and ≤ 10000 Pa s/ml"),
    (lambda m: m.with_valve_regurgitation("mitral", [150]),
     "mitral valve: 'leak_resistance_pa_s_per_ml' not a real number (a list) (value '[150]' Pa s/ml)"),
    (lambda m: m.with_valve_regurgitation("mitral", None), "'leak_resistance_pa_s_per_ml' not a real number (None)"),
    (lambda m: m.with_heart_rate(True), "heart rate: 'hz' not a real number (a bool) (value 'True' Hz)"),
    (lambda m: m.with_heart_rate(1.2 + 0j), "heart rate: 'hz' not a real number (a complex)"),
    (lambda m: m.with_heart_rate(float("nan")),
     "heart rate: 'hz' not a finite number (value 'nan' Hz); allowed: ≥ 0.5 and ≤ 3.5 Hz"),
    (lambda m: m.with_stressed_volume(10 ** 400), "stressed volume: 'ml' not a finite number"),
    (lambda m: m.with_block("arterioles", c_ml_per_pa="1"), "block arterioles: 'c_ml_per_pa' not a real number (a str)"),
    (lambda m: m.with_vessel("asc_aorta", area_cm2=[5]), "vessel asc_aorta: 'area_cm2' not a real number (a list)"),
    (lambda m: m.with_stenosis("r_int_carotid", 50, length_fraction="1"),
     "vessel r_int_carotid: 'length_fraction' not a real number (a str)"),
    (lambda m: m.with_stiffening(2, vessels=5), "not a vessel or a list of them (value '5')"),
    (lambda m: m.with_stiffening(2, vessels=[["asc_aorta"]]), "unknown vessel"),
    (lambda m: m.with_block(["arterioles"]), "unknown block (a list, not a name) (did you mean 'arterioles'?) (value \"['arterioles']\")"),
    (lambda m: m.with_valve_stenosis(["aortic"], 20), "unknown valve (a list, not a name) (did you mean 'aortic'?)"),
    (lambda m: m.with_options(compartments=2.0),
     "option --compartments: compartment count not a whole number (a float) (value '2.0')"),
    (lambda m: m.with_options(compartments_for=5), "option --compartments-for: not a list of (vessel, count) pairs"),
    (lambda m: m.with_parameter(5, 1.0), "unknown parameter path (value '5')"),
    (lambda m: m.with_stressed_volume(1e-320), "stressed volume out of range (value '1e-320' ml)"),  # as given
])
def test_api_values_follow_one_rule_others_refused_by_name(call, message):
    """Each raised a raw TypeError or ValueError, or said nothing of the type, before."""
    with pytest.raises(InputError) as e:
        call(hs.Model.default())
    assert message in str(e.value)


def test_a_numpy_count_is_a_count():
    import numpy as np

    model = hs.Model.default()
    assert model.with_options(compartments=np.int64(2)) == model.with_options(compartments=2)
    assert type(model.with_options(compartments=np.int64(2)).options.compartments) is int


def test_experiment_counts_follow_the_count_rule():
    """Experiment(beats=10**5000) raised a raw ValueError (str() of the int) before."""
    import numpy as np

    from generator.model.options import Experiment

    assert Experiment(np.int64(5)) == Experiment(5) and type(Experiment(np.int64(5)).beats) is int
    for value, message in ((10 ** 5000, "beats out of range (value 'a whole number of 16610 bits')"),
                           (2.0, "beats not a whole number (a float) (value '2.0')"),
                           ("3", "beats not a whole number (a str) (value '3')")):
        with pytest.raises(InputError) as e:
            Experiment(value)
        assert f"option --beats: {message}; allowed: ≥ 1 and ≤ 10000" in str(e.value)
