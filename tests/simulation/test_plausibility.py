"""Is a solution a circulation (generator/simulation/plausibility.py)? Absurd circuits inside the
documented ranges were reported as steady, exit 0 (issue 21); the named models pass every check."""

import csv
import json

import pytest

from conftest import ROOT, edit
from generator import cli
from generator.model import data
from generator.model.model import Model
from generator.model.options import Options
from generator.simulation import plausibility, steady
from generator.simulation.solution import metric_paths, simulate
from simulators import require_ngspice

FAST = 200  # steps per beat: the paper model's numbers move little, the checks' verdicts not at all
CHECKS = {"min_pressure_mmhg", "lowest_pressure_mmhg", "max_pressure_mmhg", "systemic_arterial_volume_ml", "systemic_venous_volume_ml", "pulmonary_volume_ml",
          "heart_volume_ml", "heart_mass_balance", "bed_mass_balance", "stressed_volume", "steady_state"}


def failed(summary: dict) -> set[str]:
    return {n for n, c in summary["plausibility"]["checks"].items() if not c["passed"]}


def test_every_check_is_a_number_of_summary_json_with_its_bound():
    """The checks are what metric_paths finds (so cohorts, sweeps and [[expect]] may name them), and each
    bound is the module's named constant."""
    paths = metric_paths(Model.default())
    assert {f"plausibility.checks.{c}.value" for c in CHECKS} <= paths
    assert "plausibility.checks.min_pressure_mmhg.bound" in paths and "plausibility.plausible" in paths
    physio = metric_paths(Model.physiological())
    assert {"plausibility.checks.left_ventricle_volume_ml.value",
            "plausibility.checks.right_ventricle_volume_ml.value"} <= physio  # real chamber volumes
    assert "plausibility.checks.left_ventricle_volume_ml.value" not in paths  # a PWL source's series C: none
    assert plausibility.MIN_PRESSURE_MMHG == -5.0 and plausibility.MASS_BALANCE_REL == steady.STROKE_TOL


def test_a_failed_check_is_named_with_its_value_bound_and_place():
    c = plausibility.Check("min_pressure_mmhg", -98.0, "at least", -5.0, "mmHg", "left_atrium")
    assert not c.passed and c.text() == "min_pressure_mmhg -98 mmHg at left_atrium (allowed: at least -5 mmHg)"
    assert not plausibility.Check("bed_mass_balance", None, "at most", 0.005, "").passed  # NaN is no pass
    summary = {"plausibility": plausibility.entry([c, plausibility.Check("steady_state", 2.0, "at most", 1.0, "x")])}
    assert plausibility.failures(summary) == [c.text()]  # the steady state has its own warning and code
    assert len(plausibility.failures(summary, steady_too=True)) == 2 and not plausibility.plausible(summary)


@pytest.mark.simulator
@pytest.mark.parametrize("label, make, expected", [
    ("arterioles 100 ml/Pa", lambda m: _block_in_data(m, "arterioles", c_m3_per_pa=100e-6),
     {"min_pressure_mmhg", "systemic_venous_volume_ml", "pulmonary_volume_ml", "heart_volume_ml"}),
    ("stressed volume 1 ml", lambda m: m.with_stressed_volume(1), {"heart_volume_ml"}),
    ("capillaries 3 ml/Pa", lambda m: m.with_block("capillaries", c_ml_per_pa=3),
     {"min_pressure_mmhg", "pulmonary_volume_ml", "heart_volume_ml"}),
    ("every vessel 50 cm2 x 200 cm", lambda m: _every_vessel(m, area_cm2=50, length_cm=200),
     {"min_pressure_mmhg", "systemic_venous_volume_ml", "pulmonary_volume_ml", "heart_volume_ml"}),
    ("stressed volume 9000 ml", lambda m: m.with_stressed_volume(9000), {"lowest_pressure_mmhg"}),
])
def test_absurd_circuits_are_no_circulation(label, make, expected):
    """Each of the issue's three: a left atrium of -98 mmHg, 109 / 52 mmHg from 1 ml, 360 l of arteries."""
    require_ngspice()
    s = simulate(make(Model.default()), steps_per_beat=FAST).summary
    assert s["plausibility"]["plausible"] is False
    assert expected <= failed(s), failed(s)
    low = s["plausibility"]["checks"]["min_pressure_mmhg"]
    assert low["bound"] == -5.0 and low["rule"] == "at least" and low["where"]
    high = s["plausibility"]["checks"]["lowest_pressure_mmhg"]  # the same lowest pressure, from above
    assert high["value"] == low["value"] and high["bound"] == 30.0 and high["rule"] == "at most"


@pytest.mark.simulator
def test_an_overfilled_physiological_model_is_no_circulation():
    """A stressed volume of 4 000 ml (inside its range): an aorta at 369 mmHg was 'circulation: yes'."""
    require_ngspice()
    s = simulate(Model.physiological().with_stressed_volume(4000)).summary
    high = s["plausibility"]["checks"]["max_pressure_mmhg"]
    assert not high["passed"] and high["value"] > 300 and high["bound"] == 300.0 and high["where"]
    assert s["plausibility"]["plausible"] is False


@pytest.mark.simulator
def test_the_loop_volume_is_measured_at_the_end_of_the_run_not_taken_from_its_start(monkeypatch):
    """The check compared the volume of the initial conditions, set to the stressed volume by
    match_volume, with the stressed volume: it could not fail. Now the final state's charges: a run
    whose final state lost 10 % of a capacitor group's charge fails it."""
    require_ngspice()
    from generator.netlist import initial_state
    from generator.simulation import summary as summary_module  # summarise and its stored_volume_ml

    s = simulate(Model.default(), steps_per_beat=FAST).summary["plausibility"]["checks"]["stressed_volume"]
    assert s["passed"] and 0 < s["value"] < 1e-6  # measured: the integration's own round-off, not an identity
    real = initial_state.stored_volume_ml

    def leaky(circuit, conv, v0_ml=0.0, state=None):
        held = real(circuit, conv, v0_ml, state)
        return held if state is None else 0.9 * held
    monkeypatch.setattr(summary_module, "stored_volume_ml", leaky)
    s = simulate(Model.default(), steps_per_beat=FAST).summary
    check = s["plausibility"]["checks"]["stressed_volume"]
    assert not check["passed"] and check["value"] == pytest.approx(0.1, rel=1e-6) and not s["plausibility"]["plausible"]


def _block_in_data(model, block, **si):
    """The block changed in the data itself: with_block now refuses 100 ml/Pa for an arterial block
    (tests/model/test_model.py), a data folder of a variant that has no such limit would not."""
    import dataclasses

    blocks = {**model.data.blocks, block: dataclasses.replace(model.data.blocks[block], **si)}
    return dataclasses.replace(model, data=dataclasses.replace(model.data, blocks=blocks))


def _every_vessel(model, **properties):
    for name in model.vessel_names:
        model = model.with_vessel(name, **properties)
    return model


@pytest.mark.simulator
@pytest.mark.parametrize("model", ["paper", "consistent", "physiological"])
def test_the_named_models_and_goldens_are_circulations(model):
    """The committed decks' models (the goldens are the first two) pass every check at their own steps."""
    require_ngspice()
    m = Model.physiological() if model == "physiological" else Model(data.load(), Options(convention=model))
    s = simulate(m).summary
    assert failed(s) == set() and s["plausibility"]["plausible"] is True
    checks = s["plausibility"]["checks"]
    assert CHECKS <= set(checks)
    assert checks["min_pressure_mmhg"]["value"] > 0  # no blood pressure below zero in a healthy circulation
    assert checks["bed_mass_balance"]["value"] < 2e-3 and checks["stressed_volume"]["value"] < 1e-6


@pytest.mark.simulator
def test_simulate_warns_and_exits_5_on_no_circulation(data_copy, tmp_path, capsys):
    require_ngspice()
    edit(data_copy / "blocks.csv", "13.82789598,0,0.03348151784,", "13.82789598,0,3,")  # capillaries: 3 ml/Pa
    out = tmp_path / "r"
    code = cli.main(["simulate", "--data", str(data_copy), "--steps-per-beat", str(FAST), "--no-figures",
                     "--results", str(out)])
    assert code == cli.Exit.IMPLAUSIBLE == 5
    err = capsys.readouterr().err
    assert "hemospice: warning: the result is no circulation (results written, do not use them): " \
           "min_pressure_mmhg -1" in err and "(allowed: at least -5 mmHg)" in err
    s = json.loads((out / "summary.json").read_text())
    assert s["plausibility"]["plausible"] is False and "heart_volume_ml" in failed(s)


def _scenario(tmp_path):
    f = tmp_path / "fast.toml"
    f.write_text('name = "faster heart"\nsites = ["asc_aorta"]\n[heart_rate]\nhz = 1.3\n')
    return f


@pytest.mark.simulator
def test_compare_says_a_run_is_not_steady(tmp_path, monkeypatch, capsys):
    """compare exited 0 with no word on stdout or in comparison.csv (steady_state only in the JSON)."""
    require_ngspice()
    monkeypatch.setattr(steady, "PRESSURE_TOL_MMHG", 0.0)  # never steady
    out = tmp_path / "out"
    assert cli.main(["compare", str(_scenario(tmp_path)), "--no-figures", "--results", str(out)]) == cli.Exit.NOT_STEADY
    stdout = capsys.readouterr().out
    assert "WARNING: the scenario did not reach its periodic steady state" in stdout
    assert "WARNING: the base did not reach its periodic steady state" in stdout
    rows = {r["quantity"]: r for r in csv.DictReader((out / "comparison.csv").open())}
    assert (rows["steady_state"]["base"], rows["steady_state"]["scenario"]) == ("false", "false")
    assert rows["plausible"]["scenario"] == "true"


@pytest.mark.simulator
def test_compare_and_sweep_say_a_run_is_no_circulation(data_copy, tmp_path, capsys):
    require_ngspice()
    edit(data_copy / "blocks.csv", "13.82789598,0,0.03348151784,", "13.82789598,0,3,")  # capillaries: 3 ml/Pa
    out = tmp_path / "out"
    code = cli.main(["compare", str(_scenario(tmp_path)), "--data", str(data_copy), "--no-figures",
                     "--results", str(out)])
    assert code == cli.Exit.IMPLAUSIBLE
    stdout = capsys.readouterr().out
    assert "WARNING: the scenario is no circulation: min_pressure_mmhg" in stdout
    rows = {r["quantity"]: r for r in csv.DictReader((out / "comparison.csv").open())}
    assert (rows["plausible"]["base"], rows["plausible"]["scenario"]) == ("false", "false")
    code = cli.main(["sweep", str(_scenario(tmp_path)), "--data", str(data_copy), "--parameter", "heart_rate_hz",
                     "--values", "1.3", "--results", str(tmp_path / "sweep")])
    assert code == cli.Exit.IMPLAUSIBLE
    assert "1 no circulation" in capsys.readouterr().out
    row, = csv.DictReader((tmp_path / "sweep" / "sweep.csv").open())
    assert row["plausible"] == "False"


def test_the_readme_names_the_plausibility_code():
    text = (ROOT / "README.md").read_text().split("## Exit codes", 1)[1]
    assert "`5` the result is no circulation" in text and "plausibility" in text


def test_the_key_table_says_whether_the_result_is_a_circulation():
    """simulate and summarise print it under the steady-state line (a stored summary from before the
    checks prints as before)."""
    from generator.simulation.solution import _steady_line

    base = {"steady_state": True, "beats_simulated": 2, "simulator_runs": 1, "max_beat_change_mmhg": 0.01}
    assert "\n" not in _steady_line(base)
    ok = plausibility.entry([plausibility.Check("min_pressure_mmhg", 7.0, "at least", -5.0, "mmHg", "pulmonary_in")])
    assert _steady_line({**base, "plausibility": ok}).endswith(
        "\ncirculation: yes (1 plausibility checks, summary.json 'plausibility')")
    bad = plausibility.entry([plausibility.Check("min_pressure_mmhg", -98.0, "at least", -5.0, "mmHg", "left_atrium")])
    assert _steady_line({**base, "plausibility": bad}).endswith(
        "\ncirculation: NO, min_pressure_mmhg -98 mmHg at left_atrium (allowed: at least -5 mmHg)")
