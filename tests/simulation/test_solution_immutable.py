"""A Solution is immutable (issue 21): its summary is a read-only view all the way down, its waveforms
read-only arrays, and ``save`` refuses a solution whose content was changed after it was computed
(no edited values under a valid MANIFEST). A synthetic solution (every vector a sine, no
simulator) stands for a computed one: only the bookkeeping is under test."""

import dataclasses
import json

import numpy as np
import pytest

import generator as hs
from generator.errors import HemospiceError
from generator.io.rawfile import RawData
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.circuit import GROUND
from generator.simulation import results_set, solution, steady

READ_ONLY = r"read-only|immutable"
EDITED = "changed after it was computed"


def synthetic(model: hs.Model) -> solution.Solution:
    steps = 64
    circuit, layout = assemble.build(model, Experiment(solution.KEEP_BEATS, steps))
    T = layout.period_s
    t = np.linspace(0.0, solution.KEEP_BEATS * T, solution.KEEP_BEATS * steps + 1)
    names = ["time"] + [f"v({n})" for n in circuit.nodes() if n != GROUND] + [
        f"i({e.name})" for e in circuit.elements() if e.kind in "LV"]
    columns = [t] + [2.0 + np.sin(2 * np.pi * t / T + 0.1 * k) for k in range(len(names) - 1)]
    raw = RawData("synthetic", [n.lower() for n in names], np.column_stack(columns))
    state = {e.name: 1.0 for e in circuit.elements() if e.kind in "CL"}
    ss = steady.SteadyState(circuit, layout, raw, solution.KEEP_BEATS, solution.KEEP_BEATS, 1,
                            steady.Periodicity(0.0, "", 0.0, "", 0.0), history=[{"run": 1, "beats": 2}],
                            final_state=state, log="synthetic log\n")
    summary, keep = solution.summarise(ss, model, "synthetic", steps)
    return solution.Solution(model, summary, keep, ss)


@pytest.fixture(scope="module")
def sol():
    return synthetic(hs.Model.default())


def test_the_summary_is_read_only_all_the_way_down(sol):
    s = sol.summary
    for change in (lambda: s.__setitem__("aorta_mean_mmhg", 120.4), lambda: s.pop("steady_state"),
                   lambda: s.update(steady_state=True), lambda: s["valves"]["aortic"].__setitem__("regurgitant_fraction", 0),
                   lambda: s["vessels"]["asc_aorta"].clear(), lambda: s["capacitance"].__setitem__("total", 0),
                   lambda: s["model_changes"].append("none"), lambda: s["steady_state_history"].clear(),
                   lambda: s["steady_state_criterion"].__setitem__("pressure_mmhg", 1e9),
                   lambda: sol.metrics.valves["aortic"].__setitem__("regurgitant_fraction", 0),
                   lambda: sol.steady.final_state.__setitem__(next(iter(sol.steady.final_state)), 0.0),
                   lambda: sol.steady.history.append({}), lambda: sol.layout.vessel_node.__setitem__("asc_aorta", "x")):
        with pytest.raises(TypeError, match=READ_ONLY):
            change()
    # still a dict to every reader: JSON, isinstance, equality with a plain copy
    assert isinstance(s, dict) and json.loads(json.dumps(s, default=str)) == json.loads(json.dumps(dict(s), default=str))


def test_the_waveforms_are_read_only(sol):
    for change in (lambda: sol.beats.time_s.__setitem__(0, 1.0), lambda: sol.pressure_mmhg("asc_aorta").__setitem__(0, 1.0),
                   lambda: sol.beats.series["pressure:aortic_root"].__iadd__(5.0), lambda: sol.time_s.__setitem__(0, 1.0)):
        with pytest.raises(ValueError, match="read-only"):
            change()
    with pytest.raises(TypeError, match=READ_ONLY):
        sol.beats.series["pressure:aortic_root"] = np.zeros(3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sol.beats.time_s = np.zeros(3)
    with pytest.raises(dataclasses.FrozenInstanceError):
        sol.steady.final_state = {}
    assert sol.final_state == dict(sol.steady.final_state)  # a plain copy to start another run from
    copy, element = sol.final_state, next(iter(sol.steady.final_state))
    copy[element] = 5.0
    assert sol.steady.final_state[element] == 1.0


def test_an_unedited_solution_saves_and_its_summary_is_what_was_computed(sol, tmp_path):
    sol.save(tmp_path / "run", figures=False)
    written = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert written["aorta_mean_mmhg"] == pytest.approx(sol.summary["aorta_mean_mmhg"], rel=1e-6)
    results_set.verify(tmp_path / "run")  # every listed file is what its manifest says


@pytest.mark.parametrize("edit", ["summary value", "nested summary value", "summary replaced", "waveform array",
                                  "final state", "model changed", "model data swapped"])
def test_an_edited_solution_is_not_saved(edit, tmp_path):
    sol = synthetic(hs.Model.default())
    if edit == "summary value":  # behind the read-only view
        dict.__setitem__(sol.summary, "aorta_mean_mmhg", 120.4)
    elif edit == "nested summary value":
        dict.__setitem__(sol.summary["valves"]["aortic"], "regurgitant_fraction", 0.0)
    elif edit == "summary replaced":  # a copy of the solution with another summary
        sol = dataclasses.replace(sol, summary={**sol.summary, "aorta_mean_mmhg": 120.4})
    elif edit == "waveform array":
        a = sol.beats.series["pressure:aortic_root"]
        a.setflags(write=True)
        a[0] += 10.0
    elif edit == "final state":
        dict.__setitem__(sol.steady.final_state, next(iter(sol.steady.final_state)), 7.0)
    elif edit == "model changed":
        sol = dataclasses.replace(sol, model=sol.model.with_heart_rate(1.5))
    else:  # other data, no change note: its deck is not the one that made the summary (it was saved)
        m = sol.model
        r = m.data.blocks["arterioles"]
        blocks = {**m.data.blocks, "arterioles": dataclasses.replace(r, r_pa_s_per_m3=3 * r.r_pa_s_per_m3)}
        sol = dataclasses.replace(sol, model=hs.Model(dataclasses.replace(m.data, blocks=blocks), m.options))
        assert sol.model.changes == () and sol.model.data != m.data
    with pytest.raises(HemospiceError, match=EDITED):
        sol.save(tmp_path / "run", figures=False)
    assert not (tmp_path / "run").exists() or not any((tmp_path / "run").iterdir())  # nothing written


def test_a_comparison_of_an_edited_solution_is_not_saved(tmp_path):
    from generator.studies.compare import Comparison

    base, changed = synthetic(hs.Model.default()), synthetic(hs.Model.default().with_heart_rate(1.5))
    Comparison(base, changed, ("asc_aorta",)).save(tmp_path / "fine", figures=False)
    assert json.loads((tmp_path / "fine" / "summary_base.json").read_text())["aorta_mean_mmhg"] == pytest.approx(
        base.summary["aorta_mean_mmhg"], rel=1e-6)
    dict.__setitem__(changed.summary, "aorta_mean_mmhg", 120.4)
    with pytest.raises(HemospiceError, match=EDITED):
        Comparison(base, changed, ("asc_aorta",)).save(tmp_path / "edited", figures=False)
    assert not (tmp_path / "edited").exists()
