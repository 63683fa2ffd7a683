"""Metrics on synthetic waveforms whose answers are derived by hand."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from conftest import ROOT
from generator.netlist import assemble
from generator.netlist import compartments
from generator.results import metrics
from generator.results.waveforms import Waveforms
from generator.model.model import Model
from generator.model.options import Experiment, Options


def test_peaks_counts_prominent_maxima_only():
    t = np.linspace(0, 1, 1001)
    one = 80 + 40 * np.exp(-((t - 0.2) / 0.05) ** 2)
    assert len(metrics.peaks(one)) == 1
    two = one + 3 * np.exp(-((t - 0.45) / 0.03) ** 2)  # a 3 mmHg dicrotic wave
    assert len(metrics.peaks(two)) == 2
    ripple = one + 0.1 * np.sin(2 * np.pi * 40 * t)  # 0.2 mmHg ripple: below the 0.5 mmHg prominence
    assert len(metrics.peaks(ripple)) == 1


def test_valve_volumes_and_regurgitant_fraction(dataset):
    _, layout = assemble.build(Model(dataset), state={})
    T = 1.0
    t = np.linspace(0, T, 10001)
    # aortic flow: 300 ml/s for 0.3 s, then -10 ml/s for 0.1 s
    # forward = 90 ml, regurgitant = 1 ml, fraction 1/90, net 89 ml -> CO 89 ml/s
    q = np.where(t < 0.3, 300.0, np.where(t < 0.4, -10.0, 0.0))
    series = {f"pressure:{n}": 80 + 40 * np.sin(np.pi * t) for n in set(layout.vessel_node.values())}
    series["pressure:left_ventricle"] = 10 + 110 * np.sin(np.pi * t) ** 2
    series["pressure:aortic_root"] = series["pressure:pulm_root"] = 80 + 40 * np.sin(np.pi * t)
    series["pressure:right_ventricle"] = 5 + 20 * np.sin(np.pi * t) ** 2
    for v in layout.vessel_flow.values():
        series[f"flow:{v}"] = np.full_like(t, 2.0)
    for m in layout.valve_meter.values():
        series[f"flow:{m}"] = q
    series["volume:left_ventricle"] = series["volume:right_ventricle"] = np.zeros_like(t)
    m = metrics.beat_metrics(Waveforms(t, series), layout, 1.0)
    a = m["valves"]["aortic"]
    assert a["forward_volume_ml"] == pytest.approx(90, rel=2e-3)
    assert a["regurgitant_volume_ml"] == pytest.approx(1, rel=2e-2)
    assert a["regurgitant_fraction"] == pytest.approx(1 / 90, rel=2e-2)
    assert m["cardiac_output_ml_s"] == pytest.approx(89, rel=2e-3)
    assert m["lv_max_mmhg"] == pytest.approx(120, abs=1e-6)
    assert m["lv_min_mmhg"] == pytest.approx(10, abs=1e-6)
    # mean of 80 + 40 sin(pi t) over [0, 1] = 80 + 80 / pi
    assert m["aorta_mean_mmhg"] == pytest.approx(80 + 80 / np.pi, rel=1e-6)
    assert m["terminal_bed_flow_ml_s"]["coeliac"] == pytest.approx(2.0)


def _find_peaks(y, prominence):
    """The reference: scipy.signal.find_peaks, which metrics.prominent_maxima replaces in the
    library (its import costs 0.75 s)."""
    from scipy.signal import find_peaks

    found, props = find_peaks(np.asarray(y, dtype=float), prominence=prominence)
    return [int(i) for i in found], list(props["prominences"])


def test_peaks_are_scipys_on_the_golden_beats():
    import csv as _csv
    from pathlib import Path

    for conv in ("paper", "consistent"):
        rows = list(_csv.DictReader((ROOT / "tests" / "golden" / f"{conv}_beat.csv").open()))
        for site in ("aorta", "l_common_carotid", "r_femoral", "left_ventricle"):
            y = np.array([float(r[f"{site}_mmhg"]) for r in rows])
            for sign in (1, -1):  # maxima, and the minima the incisura looks for
                idx, prom = _find_peaks(sign * y, 0.1)
                mine = metrics.prominent_maxima(sign * y, 0.1)
                assert [i for i, _ in mine] == idx, (conv, site, sign)
                assert [p for _, p in mine] == pytest.approx(prom, abs=1e-12)
            assert metrics.peaks(y) == _find_peaks(y, metrics.PEAK_PROMINENCE_MMHG)[0]


@given(st.lists(st.floats(-50, 200, allow_nan=False), min_size=3, max_size=80), st.floats(0.01, 20))
@settings(max_examples=300, deadline=None)
def test_peaks_equal_scipys_find_peaks(values, prominence):
    """Positions (plateaus too: values rounded so that ties happen) and prominences."""
    y = np.round(np.array(values), 1)
    idx, prom = _find_peaks(y, prominence)
    mine = metrics.prominent_maxima(y, prominence)
    assert [i for i, _ in mine] == idx
    assert [p for _, p in mine] == pytest.approx(prom, abs=1e-9)


def test_plateau_peaks_by_hand():
    # a flat top names its middle sample (the left one of two), as scipy.signal.find_peaks does;
    # prominence = height above the higher of the two lowest points before higher ground
    assert metrics.prominent_maxima(np.array([0, 1, 3, 3, 3, 1, 0.5]), 0.1) == [(3, 2.5)]  # 3 - max(0, 0.5)
    assert metrics.prominent_maxima(np.array([0, 2, 2, 0]), 0.1) == [(1, 2.0)]
    assert metrics.prominent_maxima(np.array([0, 5, 1, 3, 2, 9, 0]), 0.1) == [(1, 4.0), (3, 1.0), (5, 9.0)]
    assert metrics.prominent_maxima(np.array([0, 5, 1, 3, 2, 9, 0]), 1.5) == [(1, 4.0), (5, 9.0)]


def test_input_impedance_by_hand():
    """P built from Q harmonic by harmonic with known Z_k: the metric returns them (trapezoidal
    Fourier coefficients on uneven time points), Z0 = mean P / mean Q, Zc the mean modulus of
    harmonics 4-10 and the phase's first zero crossing interpolated between harmonics."""
    import cmath

    from generator.results.metrics import input_impedance

    period = 0.82
    w = 2 * np.pi / period
    t = np.sort(np.concatenate([np.linspace(0, period, 3001), np.random.default_rng(1).uniform(0, period, 500)]))
    z = {1: cmath.rect(0.10, np.radians(-40)), 2: cmath.rect(0.07, np.radians(-10)), 3: cmath.rect(0.05, np.radians(20)),
         5: cmath.rect(0.04, np.radians(5))}
    q = 100 + sum(60 / k * np.cos(k * w * t + 0.3 * k) for k in range(1, 11))
    p = 0.9 * 100 + 0 * t
    for k in range(1, 11):
        zk = z.get(k, 0.05)
        p = p + abs(zk) * 60 / k * np.cos(k * w * t + 0.3 * k + cmath.phase(zk))
    out = input_impedance(t, p, q, harmonics=10)
    assert out["z0_mmhg_s_per_ml"] == pytest.approx(0.9, rel=1e-6)
    for k, zk in z.items():
        assert out["modulus_mmhg_s_per_ml"][k - 1] == pytest.approx(abs(zk), rel=1e-4)
        assert out["phase_deg"][k - 1] == pytest.approx(np.degrees(cmath.phase(zk)), abs=0.05)
    assert out["frequency_hz"][2] == pytest.approx(3 / period, rel=1e-12)
    # Zc: harmonics 4-10 all 0.05 but the 5th, 0.04
    assert out["zc_mmhg_s_per_ml"] == pytest.approx((6 * 0.05 + 0.04) / 7, rel=1e-4)
    # phase -10 deg at harmonic 2, +20 at 3: crosses at 2 + 10/30 harmonics
    assert out["phase_zero_crossing_hz"] == pytest.approx((2 + 10 / 30) / period, rel=1e-3)
