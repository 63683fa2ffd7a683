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
    t, q = (0.0, 0.2, 0.4, 0.6, 0.8), (1e-4, 5e-5, 0.0, 5e-5, 1e-4)  # one beat of a triangle wave
    return open_tree.build(model, t, q, units.mmhg_to_pa(pd_mmhg))


def test_periodic_inflow_keeps_the_beats_volume_and_closes_it():
    t, q = open_tree.periodic_inflow([0.0, 0.4], [1e-4, 0.0], 0.8, 4)
    assert t == pytest.approx((0.0, 0.2, 0.4, 0.6, 0.8))
    # the flow: linear from (0, 1e-4) to (0.4, 0), back to 1e-4 at 0.8 (periodic); at a corner its hat-weighted
    # average is 1e-4 (1 - (h / 3) / 0.4) from the peak, h = 0.2; between the corners the flow itself
    assert q == pytest.approx((1e-4 * 5 / 6, 0.5e-4, 1e-4 / 6, 0.5e-4, 1e-4 * 5 / 6), rel=1e-12)
    assert np.mean(q[:-1]) == pytest.approx(0.5e-4, rel=1e-12)


def _trapezoid_mean(t, q) -> float:
    return float(np.trapezoid(q, t) / (t[-1] - t[0]))


def test_periodic_inflow_of_an_unevenly_sampled_systole_has_its_exact_mean_and_shape():
    """A triangular systole (0 -> 1034 ml/s at 0.1 s -> 0 at 0.3 s, then 0 to 0.8 s), sampled at uneven points
    (its corners among them, so the samples hold it exactly): the resampled beat's mean is the flow's, A Ts / 2 / T,
    to 1e-12 (linear resampling at these 50 points is 0.16 % off); each point within max|dQ/dt| h / 3 of the flow and
    exact (1e-12) where its two intervals hold no corner."""
    period, peak, rise, ts, points = 0.8, 1034e-6, 0.1, 0.3, 50
    flow = lambda x: np.interp(x, [0.0, rise, ts, period], [0.0, peak, 0.0, 0.0])
    rng = np.random.default_rng(23)
    t = np.unique(np.concatenate([[0.0, rise, ts], rng.uniform(0.0, period, 400)]))
    t, q = open_tree.periodic_inflow(t, flow(t), period, points)
    grid, q = np.array(t), np.array(q)
    exact_mean = peak * ts / 2.0 / period
    assert _trapezoid_mean(grid, q) == pytest.approx(exact_mean, rel=1e-12)
    assert q[-1] == q[0]
    h = period / points
    assert np.max(np.abs(q - flow(grid))) <= (peak / rise) * h / 3.0 * (1.0 + 1e-12)
    clear = np.array([all(abs(x - c) >= h * (1.0 - 1e-9) for c in (0.0, rise, ts, period)) for x in grid])
    assert np.abs(q - flow(grid))[clear] == pytest.approx(0.0, abs=1e-12 * peak)
    samples = np.unique(np.concatenate([[0.0, rise, ts], rng.uniform(0.0, period, 400)]))
    linear = np.interp(grid, samples, flow(samples), period=period)  # the resampling this replaces
    assert abs(_trapezoid_mean(grid, linear) / exact_mean - 1.0) > 1e-3


def test_periodic_inflow_of_a_half_sine_keeps_the_samples_mean_and_its_shape_to_h2_q2_over_12():
    """A half-sine systole sampled unevenly over [0, period] (both ends, as a solution's beat): the mean is the
    samples' trapezoidal mean (a solution's cardiac output) to 1e-12; each point within h^2/12 max|Q''| (plus the
    samples' own linear error) of the sine away from systole's two corners."""
    period, peak, ts, points = 0.8, 1034e-6, 0.3, 500
    flow = lambda x: peak * np.sin(np.pi * np.clip(x, 0.0, ts) / ts)
    rng = np.random.default_rng(5)
    t = np.concatenate([[0.0], np.sort(rng.uniform(0.0, period, 4000)), [period]])
    grid, q = (np.array(x) for x in open_tree.periodic_inflow(t, flow(t), period, points))
    assert _trapezoid_mean(grid, q) == pytest.approx(_trapezoid_mean(t, flow(t)), rel=1e-12)
    h, gap = period / points, np.max(np.diff(t))
    smooth = (np.abs(grid - ts) > h) & (grid > h) & (grid < period - h)
    bound = h * h / 12.0 * peak * (np.pi / ts) ** 2 + gap * gap / 8.0 * peak * (np.pi / ts) ** 2
    assert np.max(np.abs(q - flow(grid))[smooth]) <= bound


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
