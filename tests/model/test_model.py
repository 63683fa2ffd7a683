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
