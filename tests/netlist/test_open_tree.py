"""The open-loop tree (generator/netlist/open_tree.py) and its deck: segments, outlets, the PWL
current source, worked by hand."""

import numpy as np
import pytest

from generator.errors import CircuitError
from generator.model import units
from generator.model.model import Model
from generator.netlist import compartments, open_tree, text
from generator.netlist.circuit import Circuit, Element, Section, check


def tree(model, pd_mmhg=5.0):
    t, q = open_tree.periodic_inflow([0.0, 0.4], [1e-4, 0.0], 0.8, 4)
    return open_tree.build(model, t, q, units.mmhg_to_pa(pd_mmhg))


def test_periodic_inflow_interpolates_one_beat_and_closes_it():
    t, q = open_tree.periodic_inflow([0.0, 0.4], [1e-4, 0.0], 0.8, 4)
    assert t == pytest.approx((0.0, 0.2, 0.4, 0.6, 0.8))
    # linear between (0, 1e-4) and (0.4, 0), then back to 1e-4 at 0.8 (periodic)
    assert q == pytest.approx((1e-4, 5e-5, 0.0, 5e-5, 1e-4))


def test_paper_tree_has_one_segment_a_compartment_and_one_outlet():
    model = Model.default().with_options(compartments=2)
    t = tree(model)
    assert len(t.segments) == 2 * 36
    assert [s.name for s in t.segments[:2]] == ["asc_aorta_1", "asc_aorta_2"]
    assert t.segments[0].inlet == "aortic_root" and t.segments[1].outlet == "asc_aorta_out"
    assert {s.outlet for s in t.segments if s.vessel in model.terminal_vessels and s.name.endswith("_2")} == {"arterioles_in"}
    (outlet,) = t.outlets
    assert outlet.node == "arterioles_in" and outlet.rp == 0.0
    assert outlet.pd == pytest.approx(units.mmhg_to_pa(5.0))
    part = compartments.parts(model, model.vessel("asc_aorta"), 2)[0]
    assert t.segments[0].r == part.r_pa_s_per_m3 and t.segments[0].c == part.c_m3_per_pa
    assert any(a.startswith("shared_periphery") for a in t.approximations)


def test_deck_has_the_inflow_as_a_current_source_card():
    t = tree(Model.default())
    deck = text.write(open_tree.circuit(t, 10, 2))
    amp = open_tree.CONSISTENT.amp_per_si * 1e-4  # 1e-4 m^3/s = 100 ml/s = 1/1333.22 A
    assert amp == pytest.approx(100 / 133322.387415)
    assert "I_inflow 0 aortic_root PWL(" in deck
    assert f"+ 0 {amp:.10g} 0.2 {amp / 2:.10g}" in deck
    assert ".options method=gear reltol=1e-6 trtol=1e7" in deck
    assert "C_periphery arterioles_in 0 " in deck and "V_periphery_pd periphery_pd 0 DC 5" in deck


def test_a_current_source_without_points_is_refused():
    bad = Circuit("* t", [], [], [Section("s", [], [Element("I_x", ("0", "a")), Element("R_a", ("a", "0"), 1.0)])],
                  tran=(1e-3, 1e-2, 1e-3))
    with pytest.raises(CircuitError, match="I_x: a current source needs its PWL points"):
        check(bad)
