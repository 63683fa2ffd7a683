"""The Python API (generator/__init__.py): the documented snippet runs as written, models are
checked once and immutable, and wrong names raise the project's error with the closest name."""

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

import generator as hs
from conftest import ROOT
from generator.model import scenario
from generator.netlist import compartments
from simulators import require_ngspice

SNIPPET = '''
import generator as hs
model = hs.Model.default()                       # or hs.Model.load("data/"), convention=..., valve_set=...
stiff = model.with_vessel("thoracic_aorta", youngs_modulus_mpa=0.8).with_heart_rate(1.5)
sol = hs.simulate(stiff)                          # periodic steady state
sol.pressure_mmhg("asc_aorta"), sol.flow_ml_s("r_femoral"), sol.time_s   # by vessel name, beat time from 0
sol.metrics.aorta_systolic_mmhg; sol.to_dataframe(); sol.plot()
hs.compare(model, stiff); hs.sweep(model, "stenosis.r_int_carotid.area_reduction_percent", [0, 50])
print(round(sol.time_s[0], 9), round(sol.time_s[-1], 9), round(sol.metrics.measured_period_s, 4))
'''


@pytest.mark.simulator
def test_the_documented_snippet_runs_as_written(tmp_path):
    require_ngspice()
    proc = subprocess.run([sys.executable, "-c", SNIPPET], cwd=tmp_path, capture_output=True, text=True,
                          timeout=600, env={"MPLBACKEND": "Agg", "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    t0, t1, period = (float(x) for x in proc.stdout.split())
    assert t0 == 0.0 and t1 == pytest.approx(1 / 1.5, abs=1e-9)  # the beat, from 0, at the new rate
    assert period == pytest.approx(1 / 1.5, abs=2e-3)  # read off the waveform
    assert list(tmp_path.iterdir()) == []  # simulate publishes nothing


@pytest.fixture(scope="module")
def solved():
    require_ngspice()
    model = hs.Model.default()
    return model, hs.simulate(model), hs.simulate(model.with_vessel("thoracic_aorta", youngs_modulus_mpa=0.8))


@pytest.mark.simulator
def test_solution_reads_by_name(solved):
    model, sol, stiff = solved
    p = sol.pressure_mmhg("asc_aorta")
    assert p.shape == sol.time_s.shape and sol.time_s[0] == 0.0
    assert sol.time_s[-1] == pytest.approx(sol.period_s, abs=1e-9)
    assert float(p.max()) == pytest.approx(sol.metrics.aorta_systolic_mmhg, abs=1e-6)
    assert sol.metrics.aorta_systolic_mmhg == sol.summary["aorta_systolic_mmhg"]
    # mass balance over the steady beat (not the summary's own arithmetic): what enters a vessel leaves
    # it through its children, and the aortic valve's net volume is what reaches the arterioles
    def mean(site):
        return np.trapezoid(sol.flow_ml_s(site), sol.time_s) / sol.period_s
    children = [v.name for v in model.data.vessels if v.parent == "thoracic_aorta"]
    assert children and mean("thoracic_aorta") == pytest.approx(sum(mean(c) for c in children), rel=2e-3)
    assert mean("aortic") == pytest.approx(sum(mean(v) for v in model.terminal_vessels), rel=2e-3)
    # and the summary's own means obey it too (its numbers, not this test's integration)
    flows = {v: e["mean_flow_ml_s"] for v, e in sol.summary["vessels"].items() if "mean_flow_ml_s" in e}
    assert flows["thoracic_aorta"] == pytest.approx(sum(flows[c] for c in children), rel=2e-3)
    assert sol.summary["cardiac_output_ml_s"] == pytest.approx(sum(flows[v] for v in model.terminal_vessels), rel=2e-3)
    # a valve by name; stroke volume = the aortic valve's net volume
    sv = np.trapezoid(sol.flow_ml_s("aortic"), sol.time_s)
    assert sv == pytest.approx(sol.metrics.stroke_volume_ml, rel=1e-6)
    assert sol.volume_ml("left_ventricle").shape == sol.time_s.shape
    # a stiffer thoracic aorta (0.4 -> 0.8 MPa) widens the aortic pulse
    assert stiff.metrics.aorta_systolic_mmhg - stiff.metrics.aorta_diastolic_mmhg > \
        sol.metrics.aorta_systolic_mmhg - sol.metrics.aorta_diastolic_mmhg


@pytest.mark.simulator
def test_to_dataframe(solved):
    pd = pytest.importorskip("pandas")
    _, sol, _ = solved
    df = sol.to_dataframe()
    assert isinstance(df, pd.DataFrame) and df.index.name == "time_s"
    assert np.array_equal(df["asc_aorta.pressure_mmhg"].to_numpy(), sol.pressure_mmhg("asc_aorta"))
    assert {"aortic.flow_ml_s", "r_femoral.flow_ml_s", "left_ventricle.volume_ml"} <= set(df.columns)


@pytest.mark.simulator
def test_unknown_site_names_the_closest(solved):
    _, sol, _ = solved
    with pytest.raises(hs.InputError, match=r"unknown site \(did you mean 'asc_aorta'\?\)"):
        sol.pressure_mmhg("asc_aort")
    with pytest.raises(hs.InputError, match=r"unknown vessel or valve \(did you mean 'r_femoral'\?\)"):
        sol.flow_ml_s("r_femorl")


def test_model_changes_are_new_checked_models():
    model = hs.Model.default()
    stiff = model.with_vessel("thoracic_aorta", youngs_modulus_mpa=0.8)
    with pytest.raises(dataclasses.FrozenInstanceError):
        model.options = None
    assert model.vessel("thoracic_aorta").properties.modulus_pa == 0.4e6  # unchanged
    assert stiff.vessel("thoracic_aorta").properties.modulus_pa == pytest.approx(0.8e6)
    # formula (3): C ~ 1/E, so doubling E halves the compliance; R and L do not change
    a = compartments.vessel_rlc(model.data, model.vessel("thoracic_aorta"))
    b = compartments.vessel_rlc(stiff.data, stiff.vessel("thoracic_aorta"))
    assert b.c_m3_per_pa == pytest.approx(a.c_m3_per_pa / 2, rel=1e-12)
    assert (b.r_pa_s_per_m3, b.l_pa_s2_per_m3) == (a.r_pa_s_per_m3, a.l_pa_s2_per_m3)
    assert stiff.changes == ("vessel thoracic_aorta: youngs_modulus_mpa = 0.8",)
    # a new area: the radius follows (round vessel), R ~ 1/A^2
    wide = model.with_vessel("r_femoral", area_cm2=2 * model.vessel("r_femoral").properties.area_m2 * 1e4)
    ra = compartments.vessel_rlc(model.data, model.vessel("r_femoral")).r_pa_s_per_m3
    rb = compartments.vessel_rlc(wide.data, wide.vessel("r_femoral")).r_pa_s_per_m3
    assert rb == pytest.approx(ra / 4, rel=1e-12)


def test_heart_rate_follows_bazett():
    from generator.model.heart import systole_fraction

    model = hs.Model.default()
    fast = model.with_heart_rate(2.0)
    s0, s1 = systole_fraction(model.data.beats["left"]), systole_fraction(fast.data.beats["left"])
    assert fast.heart_rate_hz == 2.0 and fast.period_s == 0.5
    assert s1 == pytest.approx(s0 * (2.0 / 1.219) ** 0.5, rel=1e-9)  # S'/T' = (S/T) sqrt(T/T')


def test_a_scenario_file_and_a_script_make_the_same_model():
    model = hs.Model.default()
    sc = scenario.load(ROOT / "scenarios" / "carotid_stenosis_70.toml", model.data)
    from_file = scenario.apply(scenario.base_model(model, sc), sc)
    assert from_file == model.with_stenosis("r_int_carotid", area_reduction_percent=70)


@pytest.mark.parametrize("call,message", [
    (lambda m: m.with_vessel("thoracic_aort", youngs_modulus_mpa=0.8), "unknown vessel (did you mean 'thoracic_aorta'?)"),
    (lambda m: m.with_vessel("thoracic_aorta", youngs_modulus=0.8),
     "unknown vessel property (did you mean 'youngs_modulus_mpa'?)"),
    (lambda m: m.with_vessel("thoracic_aorta", youngs_modulus_mpa=-1), "'youngs_modulus_mpa' must be a positive"),
    (lambda m: m.with_heart_rate(9), "heart rate: 'hz' out of range (value '9' Hz); allowed: ≥ 0.5 and ≤ 3.5 Hz"),
    (lambda m: m.with_stenosis("r_int_carotid", 100), "'area_reduction_percent' out of range"),
    (lambda m: m.with_valve_stenosis("aortc", 20), "unknown valve (did you mean 'aortic'?)"),
    (lambda m: m.with_peripheral_resistance(2, beds=["r_femoral"]), "not a terminal vessel (bed)"),
    (lambda m: m.with_options(valve_set="defualt"), "unknown valve set (did you mean 'default'?)"),
    (lambda m: m.with_options(convention="consistant"), "unknown unit convention (did you mean 'consistent'?)"),
    (lambda m: m.with_options(compartments=0), "compartment count out of range"),
    (lambda m: m.with_parameter("vessel.thoracic_aorta", 1), "unknown parameter path"),
    (lambda m: hs.sweep(m, "heart_rate_hz", []), "sweep size out of range"),
    (lambda m: hs.compare(m, m, sites=["asc_aort"]), "unknown site (did you mean 'asc_aorta'?)"),
    (lambda m: hs.simulate("data/"), "expects a generator.Model"),
])
def test_wrong_names_and_values_raise_our_error(call, message):
    with pytest.raises(hs.InputError) as e:
        call(hs.Model.default())
    assert message in str(e.value)


@pytest.mark.simulator
def test_sweep_by_parameter_path_and_a_refused_point():
    require_ngspice()
    result = hs.sweep(hs.Model.default(), "stenosis.r_int_carotid.area_reduction_percent", [0, 80, 100],
                      sites=("r_int_carotid",))
    assert [r["stenosis.r_int_carotid.area_reduction_percent"] for r in result.rows] == [0, 80, 100]
    flows = [r["r_int_carotid_flow_ml_s"] for r in result.rows[:2]]
    assert flows[1] < 0.5 * flows[0]
    assert result.rows[2]["error"].startswith("1 problem in the input") and "out of range" in result.rows[2]["error"]
    assert len(result.failed) == 1
