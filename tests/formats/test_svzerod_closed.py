"""svZeroDSolver's lumped closed-loop heart (ClosedLoopHeartAndPulmonary) and ClosedLoopRCR read by the import
(generator/formats/svzerod_closed.py -> generator/netlist/closed_loop_heart.py): the deck's first state computed by
hand from the equations, the valves' switch, the left atrium filled by the right ventricle's flow (as svZeroDSolver
writes it), refusals named. The case against svZeroDSolver: tests/studies/test_svzerod_cases.py."""

import copy
import json
import math

import numpy as np
import pytest

from conftest import ROOT
from generator.errors import InputError
from generator.formats import svzerod, svzerod_loop
from generator.model import units
from generator.netlist import closed_loop_heart, open_tree, text
from generator.run import engines
from simulators import require_ngspice

CASE = json.loads((ROOT / "tests/data/svzerod_cases/cases/closedLoopHeart_singleVessel.json").read_text())
P = CASE["closed_loop_blocks"][0]["parameters"]
T = CASE["closed_loop_blocks"][0]["cardiac_cycle_period"]
FILE_PRESSURE = units.PA_PER_MMHG * units.CGS_PER_SI["pressure"]  # a deck volt in the file's pressure unit


def _f(t: float) -> float:  # the ventricles' raw Fourier elastance shape (ClosedLoopHeartPulmonary.cpp)
    c = dict(svzerod_loop.fourier())
    modes = [(c[f"cos{k}"], c[f"sin{k}"]) for k in range(25)]
    return sum(c * math.cos(2 * math.pi * k * t / T) - s * math.sin(2 * math.pi * k * t / T) for k, (c, s) in enumerate(modes))


def _aa(t: float) -> float:  # the atria's activation at t < tpwave
    tsa, tp = T * P["Tsa"], T / P["tpwave"]
    return 0.5 * (1 - math.cos(2 * math.pi * (t - tp + tsa) / tsa))


CORONARIES = json.loads((ROOT / "tests/data/svzerod_cases/cases/closedLoopHeart_withCoronaries.json").read_text())


def _one_beat(config: dict, tmp):
    """One beat of the file's deck at 2000 steps: its raw waveforms by name."""
    require_ngspice()
    deck = tmp / "heart.cir"
    deck.write_text(text.write(open_tree.circuit(svzerod.to_tree(config), 2000, 1)))
    return engines.run_cli(deck, tmp, "heart", progress=False)


@pytest.fixture(scope="module")
def beat(tmp_path_factory):
    return _one_beat(CASE, tmp_path_factory.mktemp("heart"))


@pytest.fixture(scope="module")
def coronary_beat(tmp_path_factory):
    return _one_beat(CORONARIES, tmp_path_factory.mktemp("coronaries"))


def _current(raw, element: str) -> np.ndarray:
    key = f"i({element.lower()})"
    return np.asarray(raw[key] if key in raw else raw[f"{element.lower()}#branch"])


@pytest.mark.simulator
def test_a_closed_loop_coronary_takes_its_pim_from_its_ventricle_and_stores_what_it_takes_in(coronary_beat):
    """ClosedLoopCoronaryLeft: Pim = iml P_LV, Right: imr P_RV; over the beat the inflow less the outflow is what
    Ca and Cim hold: integral of (Q_in - Q_out) = Ca dP_a + Cim d(P_im - Pim) (the block's equations by hand)."""
    raw, t, conv = coronary_beat, np.asarray(coronary_beat["time"]), open_tree.CONSISTENT
    params = CORONARIES["closed_loop_blocks"][0]["parameters"]
    v = lambda node: np.asarray(raw[f"v({node.lower()})"])
    bcs = {b["bc_name"]: b for b in CORONARIES["boundary_conditions"]}
    for name, im, ventricle in (("LCA", params["iml"], "clh_lv"), ("RCA", params["imr"], "clh_rv")):
        assert np.max(np.abs(v(f"{name}_pim") - im * v(ventricle))) < 1e-9 * np.max(np.abs(v(ventricle))), name
        c = bcs[name]["bc_values"]
        net = units.CGS_PER_SI["flow"] * conv.amp_per_si ** -1 * (_current(raw, f"V_{name}_in") - _current(raw, f"V_{name}_out"))
        stored = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (net[1:] + net[:-1]))])  # cm^3
        held = (c["Ca"] * (v(f"{name}_a") - v(f"{name}_a")[0]) + c["Cim"] * ((v(f"{name}_im") - v(f"{name}_pim"))
                - (v(f"{name}_im") - v(f"{name}_pim"))[0])) * FILE_PRESSURE
        assert np.max(np.abs(stored - held)) < 1e-3 * np.max(np.abs(held)), name
        assert np.max(np.abs(held)) > 0


@pytest.mark.simulator
def test_the_chambers_pressures_follow_their_laws_computed_by_hand(beat):
    """Over the beat: P_RV = Erv_s F(t) (V_RV - Vrv_u), P_LV likewise (F the raw Fourier series), P_RA = AA Emax (V -
    Vaso) + (1 - AA) Kxp (exp(Kxv (V - Vaso)) - 1) in the P wave (t < T/tpwave), 0 AA after it (file units); the deck
    starts at the file's initial volumes and P_pul."""
    ic, t = CASE["initial_condition"], np.asarray(beat["time"])
    got = lambda node: np.asarray(beat[f"v({node})"]) * FILE_PRESSURE
    vol = lambda side: np.asarray(beat[f"v(clh_{side}_vol)"])
    f = np.array([_f(x) for x in t])
    for side in ("r", "l"):
        want = P[f"E{side}v_s"] * f * (vol(f"{side}v") - P[f"V{side}v_u"])
        assert np.max(np.abs(got(f"clh_{side}v") - want)) < 1e-6 * np.max(np.abs(want)), side
        dv = vol(f"{side}a") - P[f"Vaso_{side}a"]
        a = np.where(t < T / P["tpwave"], [_aa(x) for x in t], 0.0)
        want = a * P[f"Emax_{side}a"] * dv + (1 - a) * P[f"Kxp_{side}a"] * (np.exp(P[f"Kxv_{side}a"] * dv) - 1)
        late = t < T * (1 - P["Tsa"]) + T / P["tpwave"]  # before the next P wave starts
        assert np.max(np.abs(got(f"clh_{side}a") - want)[late]) < 1e-5 * np.max(np.abs(want)), side
    assert got("clh_pul")[0] == pytest.approx(ic["P_pul:CLH"], rel=1e-3)
    for side in ("ra", "rv", "la", "lv"):
        assert vol(side)[0] == pytest.approx(ic[f"V_{side.upper()}:CLH"], rel=1e-6)


@pytest.mark.simulator
def test_each_valve_opens_forward_only_and_the_left_atrium_fills_with_the_right_ventricles_flow(beat):
    """A valve's flow is never backward beyond its closed leak (svZeroDSolver: closed when P_up <= P_down and Q <= 0);
    each opens once a beat; dV_LA/dt = Q_RV - Q_LA (not the pulmonary Rpd flow, as svZeroDSolver writes it)."""
    t = beat["time"]
    flow = {side: np.asarray(beat[f"i(l_clh_{side})"] if f"i(l_clh_{side})" in beat else beat[f"l_clh_{side}#branch"])
            for side in ("ra", "rv", "la", "lv")}
    for side, q in flow.items():
        assert q.max() > 0 and q.min() > -1e-5 * q.max(), side
    v_la = np.asarray(beat["v(clh_la_vol)"])
    q_ml = lambda amps: open_tree.CONSISTENT.flow_ml_s(amps)
    integral = np.concatenate([[0.0], np.cumsum(np.diff(t) * 0.5 * (q_ml(flow["rv"] - flow["la"])[1:] + q_ml(flow["rv"] - flow["la"])[:-1]))])
    assert np.max(np.abs(v_la - v_la[0] - integral)) < 1e-3 * (v_la.max() - v_la.min())
    rpd = (np.asarray(beat["v(clh_pul)"]) - np.asarray(beat["v(clh_la)"])) / open_tree.CONSISTENT.ohm(P["Rpd"] / units.CGS_PER_SI["resistance"])
    pulmonary = np.cumsum(np.diff(t) * q_ml(rpd[1:] - flow["la"][1:]))
    assert np.max(np.abs(v_la[1:] - v_la[0] - pulmonary)) > 0.05 * (v_la.max() - v_la.min())  # a different volume


def test_the_heart_block_deck_has_its_four_valves_and_closed_loop_rcr():
    tree = svzerod.to_tree(CASE)
    kinds = {type(b).__name__: b for b in tree.blocks}
    assert set(kinds) == {"Heart", "ClosedLoopRCR"} and tree.period_s == T and not tree.outlets
    rcr, heart = kinds["ClosedLoopRCR"], kinds["Heart"]
    assert (rcr.inlet, rcr.outlet, heart.inlet, heart.outlet) == ("branch0_seg0_RCR_aorta", "J_heart_inlet", "J_heart_inlet",
                                                                  "J_heart_outlet")
    assert rcr.rp == pytest.approx(0.134156617 / units.CGS_PER_SI["resistance"])
    names = {e.name for e in closed_loop_heart.heart_elements(heart, open_tree.CONSISTENT)}
    assert {"B_CLH_tricuspid", "B_CLH_pulmonary", "B_CLH_mitral", "B_CLH_aortic", "C_CLH_pul", "C_CLH_ao"} <= names
    said = svzerod_loop.describe(CASE, tree, ())
    assert said[0].endswith("closed-loop blocks: CLH (ClosedLoopHeartAndPulmonary), closed-loop outlets: 1")
    assert said[1] == "no inflow: a closed loop driven by its heart block, cardiac cycle 1.0169 s"
    assert any("the left atrium fills with the right ventricle's flow" in line for line in said)


def test_closed_loop_refusals_name_the_block_and_svzerodsolvers_reason():
    mismatch = json.loads((ROOT / "tests/data/svzerod_cases/cases/closedLoopHeart_singleVessel_mistmatchPeriod.json").read_text())
    with pytest.raises(InputError, match=r"Inconsistent cardiac cycle period defined in parameters \(svZeroDSolver refuses "
                                         r"it too\) \(value '1.0169 s: ClosedLoopHeartAndPulmonary; 0.67 s: "):
        svzerod.to_tree(mismatch)
    bad = copy.deepcopy(CASE)
    bad["boundary_conditions"][0]["bc_values"]["closed_loop_outlet"] = False
    bad["closed_loop_blocks"].append({"closed_loop_type": "ClosedLoopHeartOnly", "parameters": {}})
    del bad["closed_loop_blocks"][0]["parameters"]["Rpd"]
    bad["initial_condition"]["V_XX:CLH"] = 1.0
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(bad)
    said = str(exc.value)
    assert "svZeroDSolver boundary condition RCR_aorta: a ClosedLoopRCR must drain into the ClosedLoopHeartAndPulmonary" in said
    assert "closed-loop block type not supported by the import (value 'ClosedLoopHeartOnly')" in said
    assert "svZeroDSolver ClosedLoopHeartAndPulmonary: parameters missing (value 'Rpd')" in said
    assert "initial_condition: entries not read by the import (value 'V_XX:CLH')" in said
    coronaries = json.loads((ROOT / "tests/data/svzerod_cases/cases/closedLoopHeart_withCoronaries.json").read_text())
    coronaries["closed_loop_blocks"] = [{"closed_loop_type": "ClosedLoopHeartOnly"}]
    del coronaries["boundary_conditions"][0]["bc_values"]["Cim"]
    with pytest.raises(InputError) as exc:
        svzerod.to_tree(coronaries)
    said = str(exc.value)
    assert "svZeroDSolver boundary condition LCA: parameters missing (value 'Cim')" in said
    assert "svZeroDSolver boundary condition RCA: a ClosedLoopCoronaryRight takes its Pim from the ClosedLoopHeartAndPulmonary" in said
