"""The unit mapping: derived factors, both conventions, conversions both ways."""

import pytest

from generator.model import units
from generator.errors import InputError

C = units.Convention.consistent()
P = units.Convention.paper()


def test_base_mapping():
    # 1 V = 1 mmHg
    assert C.volt(units.PA_PER_MMHG) == pytest.approx(1.0, rel=1e-15)
    # 1 kOhm = 1 Pa s/ml = 1e6 Pa s/m^3
    assert C.ohm(1e6) == pytest.approx(1e3, rel=1e-15)


def test_derived_factors_by_hand():
    # 1 A = 133.322 Pa / 1e-3 (Pa s/ml) = 133 322 ml/s
    assert C.flow_ml_s(1.0) == pytest.approx(133322.387415, rel=1e-12)
    # 1 uF = 0.001 ml/Pa = 1e-9 m^3/Pa
    assert C.farad(1e-9) == pytest.approx(1e-6, rel=1e-12)
    # 1 Pa s^2/ml (= 1e6 Pa s^2/m^3) = 1 kH in the consistent convention
    assert C.henry(1e6) == pytest.approx(1e3, rel=1e-12)
    # ... and 1 uH in the paper convention (Table 1's label)
    assert P.henry(1e6) == pytest.approx(1e-6, rel=1e-12)


def test_conventions_differ_only_in_inductance():
    assert P.ohm_per_si == C.ohm_per_si
    assert P.farad_per_si == C.farad_per_si
    assert P.volt_per_pa == C.volt_per_pa
    assert P.amp_per_si == C.amp_per_si
    assert C.henry_per_si / P.henry_per_si == pytest.approx(1e9, rel=1e-12)


@pytest.mark.parametrize("conv", [C, P])
def test_round_trips(conv):
    assert conv.pressure_mmhg(conv.volt(units.mmhg_to_pa(93.5))) == pytest.approx(93.5, rel=1e-14)
    assert conv.flow_ml_s(conv.amp(100.0)) == pytest.approx(100.0, rel=1e-14)
    # cardiac output 100 ml/s is 0.75 mA
    assert conv.amp(100.0) == pytest.approx(100 / 133322.387415, rel=1e-12)
    assert units.resistance_si_to_pa_s_per_ml(units.resistance_pa_s_per_ml_to_si(72.0)) == pytest.approx(72.0)
    assert units.compliance_si_to_ml_per_pa(units.compliance_ml_per_pa_to_si(0.0014)) == pytest.approx(0.0014)
    assert units.inertance_si_to_pa_s2_per_ml(units.inertance_pa_s2_per_ml_to_si(0.5)) == pytest.approx(0.5)


def test_volume_of_one_coulomb():
    assert C.volume_ml(1.0) == pytest.approx(133322.387415, rel=1e-12)


def test_unknown_convention_suggests():
    with pytest.raises(InputError, match=r"unknown unit convention \(did you mean 'consistent'\?\)"):
        units.convention("consistant")
