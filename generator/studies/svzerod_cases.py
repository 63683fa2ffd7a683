"""svZeroDSolver's own test cases as a peer check: each case (a JSON configuration with stored results)
whose blocks the import reads (``formats.svzerod.to_tree``) is run in ngspice through hemospice's
open-loop deck and compared with svZeroDSolver's stored results, and with svZeroDSolver run here.

The case's last cycle is compared (both start differently: svZeroDSolver from its steady solution,
the deck from rest; the cases run until their transients have gone): for each vessel the largest
difference of pressure_in, pressure_out, flow_in and flow_out, relative to the largest magnitude of
that quantity in the stored results. A case passes when every difference is within ``TOLERANCE``.
A case with only mean values stored (``output_mean_only``) compares the means of the last cycle.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from generator.errors import InputError, SimulationError
from generator.formats import svzerod
from generator.io.scratch import private_folder
from generator.model import units
from generator.netlist import open_heart, open_tree, text
from generator.netlist.circuit import check
from generator.run import engines

TOLERANCE = 1e-3  # of the quantity's largest magnitude
QUANTITIES = ("pressure_in", "pressure_out", "flow_in", "flow_out")
MIN_STEPS = 1000  # deck steps a cycle at least (and ten a stored point)
REFINE = 50  # a case that differs: svZeroDSolver run here with REFINE x its time points (at most REFINED_POINTS a
REFINED_POINTS = 5000  # cycle, for the run's cost), against the deck


def blocks(config: dict) -> list[str]:
    kinds = [v.get("zero_d_element_type") for v in config.get("vessels", [])]
    kinds += [j.get("junction_type", "NORMAL_JUNCTION") for j in config.get("junctions", [])]
    kinds += [b.get("bc_type") for b in config.get("boundary_conditions", [])]
    kinds += [k for k in ("valves", "chambers", "closed_loop_blocks", "external_solver_coupling_blocks") if k in config]
    return sorted(set(map(str, kinds)))


def _last_cycle(frame, period: float):
    t_end = float(frame["time"].max())
    start = max(0.0, t_end - period)
    part = frame[frame["time"] >= start - 1e-9 * max(1.0, t_end)]
    return part, start, t_end


def deck_series(tree: open_tree.OpenTree, steps: int, beats: int) -> tuple[np.ndarray, dict]:
    """ngspice's run of the tree: time and, by segment name, its four quantities (cgs)."""
    conv, cgs = open_tree.CONSISTENT, units.CGS_PER_SI
    circuit = open_tree.circuit(tree, steps, beats)
    check(circuit)
    with private_folder(prefix="hemospice-svzcase-", what="temporary directory") as tmp:
        deck = tmp / "case.cir"
        deck.write_text(text.write(circuit))
        raw = engines.run_cli(deck, tmp, "case", progress=False)
    def current(element: str) -> np.ndarray:  # ngspice names a branch current i(x) (or x#branch)
        key = f"i({element.lower()})"
        return raw[key] if key in raw else raw[f"{element.lower()}#branch"]

    out = {}
    pressure = lambda node: conv.pressure_mmhg(raw[f"v({node.lower()})"]) * units.PA_PER_MMHG * cgs["pressure"]
    flow = lambda amps: conv.flow_ml_s(amps)  # ml/s = cm^3/s
    for s in tree.segments:
        if s.layout:  # a CRL or RC vessel: a 0 V meter at its inlet (netlist.open_blocks)
            q_in = flow(current(f"V_{s.name}_in"))
        else:
            q_in = (flow((raw[f"v({s.inlet.lower()})"] - raw[f"v({open_tree.after_r(s).lower()})"]) / conv.ohm(s.r))
                    if s.r > 0 else flow(current(f"V_{s.name}_r")))
        q_out = flow(current(f"L_{s.name}") if s.l > 0 else current(f"V_{s.name}_l"))
        out[s.name] = {"pressure_in": pressure(s.inlet), "pressure_out": pressure(s.outlet),
                       "flow_in": q_in, "flow_out": q_out}
    for name, node, (how, what) in tree.probes:  # svZeroDSolver's variables by connection (output_variable_based)
        out[f"pressure:{name}"] = pressure(node)
        out[f"flow:{name}"] = flow(current(what)) if how == "i" else out[what][f"flow_{how}"]
    for b in tree.blocks:
        if isinstance(b, open_heart.Chamber):
            out[f"Vc:{b.name}"] = raw[f"v({b.name.lower()}_vol)"]  # ml = cm^3
    return raw["time"], out


def compare_variables(tree, stored, series: dict, t_series: np.ndarray, beats: int) -> dict[str, float]:
    """A variable-based result (name "pressure:A:B", "flow:A:B", "Vc:X"; column y): the largest difference of each
    kind over the stored last cycle, relative to the largest magnitude of that kind in the stored results."""
    period = tree.period_s
    last, start, _ = _last_cycle(stored, period)
    t0 = (beats - 1) * period
    prefix = stored["name"].str.split(":").str[0]
    worst: dict[str, float] = {}
    for name, rows in last.groupby("name"):
        k = name.split(":")[0]
        if name not in series:
            continue  # a status (valve_status) or a connection of two zero blocks
        scale = max(float(np.max(np.abs(stored["y"][prefix == k].to_numpy(dtype=float)))), 1e-30)
        got = np.interp(t0 + rows["time"].to_numpy(dtype=float) - start, t_series, series[name])
        worst[k] = max(worst.get(k, 0.0), float(np.max(np.abs(got - rows["y"].to_numpy(dtype=float)))) / scale)
    return worst


def compare_frames(tree, stored, series: dict, t_series: np.ndarray, beats: int) -> dict[str, float]:
    """The largest relative difference of each quantity over the stored last cycle (or its means)."""
    period = tree.period_s
    last, start, _ = _last_cycle(stored, period)
    worst = {q: 0.0 for q in QUANTITIES}
    t0 = (beats - 1) * period
    mean_only = stored.groupby("name").size().max() == 1
    for name, rows in last.groupby("name"):
        if name not in series:
            continue  # a zero vessel: joined into a node
        for q in QUANTITIES:
            ref = rows[q].to_numpy(dtype=float)
            scale = max(float(np.max(np.abs(stored[q].to_numpy(dtype=float)))), 1e-30)
            if mean_only:
                m = (t_series >= t0 - 1e-12) & (t_series <= t0 + period + 1e-12)
                got = np.array([np.trapezoid(series[name][q][m], t_series[m]) / period])
            else:
                got = np.interp(t0 + rows["time"].to_numpy(dtype=float) - start, t_series, series[name][q])
            worst[q] = max(worst[q], float(np.max(np.abs(got - ref))) / scale)
    return worst


def svzerod_vs_stored(here, stored) -> float:
    """svZeroDSolver run here against its stored result: the largest relative difference of the
    quantities both have (nan when the tables differ in shape)."""
    common = [q for q in QUANTITIES + ("y",) if q in here.columns and q in stored.columns]
    if not common or len(here) != len(stored):
        return float("nan")
    return max(float(np.max(np.abs(here[q].to_numpy(dtype=float) - stored[q].to_numpy(dtype=float))))
               / max(float(np.max(np.abs(stored[q].to_numpy(dtype=float)))), 1e-30) for q in common)


def refined(config: dict, factor: int = 0) -> dict:
    """``config`` with ``factor`` times the time points a cycle (svZeroDSolver's step / factor); by default REFINE
    times, at most REFINED_POINTS steps a cycle."""
    params = dict(config.get("simulation_parameters", {}))
    steps = int(params.get("number_of_time_pts_per_cardiac_cycle", 101)) - 1
    params["number_of_time_pts_per_cardiac_cycle"] = steps * (factor or max(1, min(REFINE, REFINED_POINTS // steps))) + 1
    return {**config, "simulation_parameters": params}


def _first_reason(message: str) -> str:
    """ngspice's own reason (its "Timestep too small ... node" line), else the error's first line."""
    lines = [ln.strip(" |") for ln in message.splitlines()]
    return next((ln for ln in lines if "too small" in ln or "singular" in ln), lines[0])


def run_case(case: Path, results_dir: Path, with_svzerod: bool = True) -> dict:
    """One case's row: its blocks, verdict and largest relative differences."""
    config = json.loads(Path(case).read_text())
    row = {"case": Path(case).stem, "blocks": ", ".join(blocks(config))}
    try:
        tree = svzerod.to_tree(config)
    except InputError as exc:
        row["verdict"] = "not run: " + "; ".join(sorted({f"{p.message} ({p.value})" for p in exc.problems}))
        return row
    import pandas as pd

    result = Path(results_dir) / f"result_{row['case']}.json"
    if not result.exists():
        row["verdict"] = "not run: no stored result"
        return row
    stored = pd.read_json(result)
    variables = "y" in stored.columns and bool(tree.probes)  # output_variable_based, a network read by svzerod_loop
    wanted = ("name", "time", "y") if variables else ("name", "time") + QUANTITIES
    missing = [q for q in wanted if q not in stored.columns or stored[q].isna().any()]
    if missing:
        row["verdict"] = "not compared: the stored result has no " + ", ".join(missing) + " (an output option)"
        return row
    params = config.get("simulation_parameters", {})
    pts = int(params.get("number_of_time_pts_per_cardiac_cycle", 101))
    beats = max(int(params.get("number_of_cardiac_cycles", 1)), math.ceil(float(stored["time"].max()) / tree.period_s - 1e-6))
    steps = max(MIN_STEPS * (5 if tree.blocks else 1), 10 * (pts - 1))  # a valve switches within a few steps
    try:
        t, series = deck_series(tree, steps, beats)
    except SimulationError as exc:  # the deck read, ngspice could not solve it: the verdict says where
        row["verdict"] = "ngspice fails: " + _first_reason(str(exc))
        return row
    row["ngspice"] = (compare_variables if variables else compare_frames)(tree, stored, series, t, beats)
    if with_svzerod:
        row["svzerod"] = svzerod_vs_stored(svzerod.run(config), stored)
    if not row["ngspice"]:
        row["verdict"] = "not compared: no stored quantity is one the deck has"
        return row
    ok = all(v <= TOLERANCE for v in row["ngspice"].values())
    row["verdict"] = "pass" if ok else "differs"
    if with_svzerod and not ok:  # is it svZeroDSolver's time step? run it with REFINE x the points
        row["deck_vs_refined_svzerod"] = (compare_variables if variables else compare_frames)(
            tree, svzerod.run(refined(config)), series, t, beats)
    return row


def run_all(cases_dir: Path, with_svzerod: bool = True) -> list[dict]:
    cases_dir = Path(cases_dir)
    return [run_case(c, cases_dir / "results", with_svzerod) for c in sorted((cases_dir / "cases").glob("*.json"))]
