"""Independent verification: each check runs the real pipeline (generator blocks ->
netlist -> ngspice -> raw reader -> units) and compares it with a reference that
hemospice's circuit code did not produce: a closed form, a series/parallel reduction
by hand, or a numpy computation from the element table.

    .venv/bin/python -m generator verify       (make verification: docs/verification.md)

Checks (tests/test_verification.py asserts each; tolerances below):
    analytic       R-C step, series R-L-C step, Windkessel decay (closed forms), DC
                   resistance of the arterial tree (operating point vs reduction)
    conservation   KCL at every junction at every sample; ventricle volume in = out
                   over a steady beat; total stored volume constant
    impedance      input impedance of the tree, ngspice .ac vs numpy recursion
    convergence    one vessel in N compartments vs the exact lossy transmission line
    gnucap         the default deck in gnucap vs ngspice (verification_gnucap)
"""

from __future__ import annotations

import csv
import io
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generator.model import units
from generator.model.data import DataSet
from generator.model.model import Model
from generator.model.options import Experiment, Options
from generator.model.variants import TERMINAL_NODE
from generator.netlist import assemble, compartments
from generator.netlist.blocks import lumped
from generator.netlist.blocks import vessel as vessel_block
from generator.netlist.circuit import GROUND, Circuit, Element, Section, check
from generator.netlist.text import write
from generator.results import waveforms as results
from generator.run import engines as run
from generator.run.engines import gnucap_path, run_gnucap

ANALYTIC_TOL = 1e-3  # relative to the step or initial value
KCL_TOL = 1e-6  # of the cardiac output
VENTRICLE_TOL = 1e-3  # volume in vs out over a steady beat, relative to the stroke volume
IMPEDANCE_TOL = 1e-4  # max relative difference
FREQUENCIES_HZ = (0.1, 25.0)


@dataclass
class Check:
    name: str
    measured: float  # the error, in the unit of ``unit``
    tolerance: float
    unit: str
    detail: str = ""

    @property
    def ok(self) -> bool:
        return self.measured <= self.tolerance


def _run_text(text: str, name: str):
    with tempfile.TemporaryDirectory(prefix="hemospice-verify-") as tmp:
        deck = Path(tmp) / f"{name}.cir"
        deck.write_text(text)
        return run.run_cli(deck, Path(tmp), name, progress=False)


def _run(elements: list[Element], analyses: list[str] | None, tran: tuple[float, float, float] = (1e-3, 1.0, 1e-3),
         title: str = "* hemospice verification", saves: list[str] = ()):
    c = Circuit(title, [], [], [Section("case", [], elements)], tran, uic=True, options=(("method", "gear"),))
    check(c)
    text = write(c, analyses)
    if saves:
        text = text.replace("\n.end\n", "\n" + "\n".join(saves) + "\n.end\n")
    return _run_text(text, "case")


# --- analytic cases --------------------------------------------------------------

def rc_step(ds: DataSet) -> Check:
    """The arteriole block (72 kOhm, 1.4 uF) charged through its R by a 100 mmHg step:
    p(t) = 100 (1 - exp(-t / RC))."""
    conv = units.convention("paper")
    b = ds.blocks["arterioles"]
    r, c = conv.ohm(b.r_pa_s_per_m3), conv.farad(b.c_m3_per_pa)
    tau = r * c
    els = [Element("V_step", ("src", GROUND), value=100.0)] + lumped.chain(
        "arterioles", "src", "out", r, 0.0, c, {"C_arterioles": 0.0})
    raw = _run(els, None, (tau / 1000, 5 * tau, tau / 1000))
    t = raw["time"]
    p = np.array([conv.pressure_mmhg(v) for v in raw["v(out)"]])
    err = float(np.max(np.abs(p - 100 * (1 - np.exp(-t / tau))))) / 100
    return Check("R-C step (arterioles, tau = RC)", err, ANALYTIC_TOL, "of the step",
                 f"R = {r:.6g} Ohm, C = {c:.6g} F, tau = {tau:.6g} s")


def rlc_step(ds: DataSet) -> Check:
    """The thoracic aorta (consistent convention: R, L in series, C at the outlet) under a
    100 mmHg step: v(t) = V [1 - exp(-a t)(cos wd t + a/wd sin wd t)], a = R/2L, wd^2 = 1/LC - a^2."""
    conv = units.convention("consistent")
    v = ds.vessel("thoracic_aorta")
    whole = compartments.vessel_rlc(ds, v)
    r, l, c = conv.ohm(whole.r_pa_s_per_m3), conv.henry(whole.l_pa_s2_per_m3), conv.farad(whole.c_m3_per_pa)
    a = r / (2 * l)
    wd = math.sqrt(1 / (l * c) - a * a)
    period = 2 * math.pi / wd
    els = [Element("V_step", ("src", GROUND), value=100.0)] + vessel_block.chain(
        "thoracic_aorta", "src", "out", [(r, l, c, 0.0, None)], {"C_thoracic_aorta_1": 0.0, "L_thoracic_aorta_1": 0.0})
    step = period / 4000
    raw = _run(els, None, (step, 5 * period, step))
    t = raw["time"]
    expected = 100 * (1 - np.exp(-a * t) * (np.cos(wd * t) + a / wd * np.sin(wd * t)))
    err = float(np.max(np.abs(raw["v(out)"] - expected))) / 100
    return Check("series R-L-C step (thoracic aorta, kH)", err, ANALYTIC_TOL, "of the step",
                 f"R = {r:.6g} Ohm, L = {l:.6g} H, C = {c:.6g} F, f_d = {wd / 2 / math.pi:.4g} Hz, 5 periods")


def windkessel_decay(ds: DataSet) -> Check:
    """All systemic arterial compliance (8.19 uF) holding 120 mmHg, emptying through the
    arterioles (72 kOhm): p(t) = 120 exp(-t / RC)."""
    conv = units.convention("paper")
    circuit, layout = assemble.build(Model(ds), state={})
    c = sum(e.value for e in circuit.elements() if layout.capacitor_group.get(e.name) == "systemic_arterial")
    r = conv.ohm(ds.blocks["arterioles"].r_pa_s_per_m3)
    tau = r * c
    els = [Element("C_arterial", ("p", GROUND), c, ic=120.0), Element("R_arterioles", ("p", GROUND), r)]
    raw = _run(els, None, (tau / 1000, 3 * tau, tau / 1000))
    t = raw["time"]
    err = float(np.max(np.abs(raw["v(p)"] - 120 * np.exp(-t / tau)))) / 120
    return Check("Windkessel decay (arterial C through the arterioles)", err, ANALYTIC_TOL, "of the start",
                 f"R = {r:.6g} Ohm, C = {c:.6g} F, tau = {tau:.6g} s")


def tree_elements(ds: DataSet, options: Options, terminal: str) -> list[Element]:
    """The arterial tree alone as generated, its terminal node renamed ``terminal``."""
    circuit, _ = assemble.build(Model(ds, options), state={})
    out = []
    for s in circuit.sections:
        if not s.title.startswith("vessel "):
            continue
        for e in s.elements:
            nodes = tuple(terminal if n == TERMINAL_NODE else n for n in e.nodes)
            if nodes[0] == nodes[1]:
                continue  # a terminal vessel's last C, shorted when the terminal node is ground
            out.append(Element(e.name, nodes, e.value, ic=0.0 if e.kind in "CL" else None))
    return out


def _rows(path_csv: str) -> list[dict]:
    return list(csv.DictReader(io.StringIO(path_csv)))


def tree_resistance_by_hand(ds: DataSet, options: Options) -> float:
    """Series/parallel reduction from the element table (results/elements.csv rows), in Ohm:
    R_in(v) = sum of v's compartment resistances + (parallel of R_in of its children)."""
    rows = _rows(compartments.element_table_csv(Model(ds, options)))
    r_of: dict[str, float] = {}
    for row in rows:
        if row["kind"] == "vessel":
            r_of[row["vessel"]] = r_of.get(row["vessel"], 0.0) + float(row["R_ohm"])
    children: dict[str, list[str]] = {}
    for v in ds.vessels:
        children.setdefault(v.parent or "", []).append(v.name)

    def r_in(v: str) -> float:
        kids = children.get(v, [])
        return r_of[v] + (1.0 / sum(1.0 / r_in(k) for k in kids) if kids else 0.0)

    return r_in("asc_aorta")


def tree_dc_resistance(ds: DataSet) -> Check:
    options = Options()
    els = [Element("V_in", ("aortic_root", GROUND), value=1.0)] + tree_elements(ds, options, GROUND)
    raw = _run(els, [".op"])
    r_spice = 1.0 / abs(float(raw["i(v_in)"][0]))
    r_hand = tree_resistance_by_hand(ds, options)
    return Check("DC resistance of the arterial tree (.op vs reduction)", abs(r_spice / r_hand - 1), ANALYTIC_TOL,
                 "relative", f"ngspice {r_spice:.9g} Ohm, by hand {r_hand:.9g} Ohm "
                             f"({units.resistance_si_to_pa_s_per_ml(r_hand / units.convention(options.convention).ohm_per_si):.6g} Pa s/ml)")


# --- input impedance ----------------------------------------------------------------

def impedance_by_recursion(ds: DataSet, options: Options, f_hz: np.ndarray) -> np.ndarray:
    """Z_in of the tree with its terminal node at 0 V, from the element table:
    each compartment Z = R + jwL + 1/(jwC + 1/Z_downstream); a terminal vessel's last
    compartment ends on 0 V (its C shorted)."""
    rows = _rows(compartments.element_table_csv(Model(ds, options)))
    parts: dict[str, list[tuple[float, float, float]]] = {}
    for row in rows:
        if row["kind"] == "vessel":
            parts.setdefault(row["vessel"], []).append((float(row["R_ohm"]), float(row["L_H"]), float(row["C_F"])))
    children: dict[str, list[str]] = {}
    for v in ds.vessels:
        children.setdefault(v.parent or "", []).append(v.name)
    w = 2 * np.pi * f_hz

    # the valve-fed root is a pi-section (vessel_block.chain): C/2 at its inlet, C/2 at its outlet
    def z_in(v: str, is_root: bool = False) -> np.ndarray:
        kids = children.get(v, [])
        z_down = 1.0 / sum(1.0 / z_in(k) for k in kids) if kids else None
        comps = parts[v]
        z = z_down
        for k in range(len(comps) - 1, -1, -1):
            r, l, c = comps[k]
            c_out = c / 2 if (is_root and k == 0) else c
            if z is None:  # the terminal outlet is at 0 V: the last C is shorted
                z = r + 1j * w * l
            else:
                z = r + 1j * w * l + 1.0 / (1j * w * c_out + 1.0 / z)
        if is_root:
            z = 1.0 / (1j * w * comps[0][2] / 2 + 1.0 / z)
        return z

    return z_in("asc_aorta", True)


def input_impedance(ds: DataSet, convention: str, points_per_decade: int = 40) -> tuple[Check, dict]:
    options = Options(convention=convention)
    hr = ds.parameters["heart_rate"].value
    els = [Element("V_in", ("aortic_root", GROUND), value=0.0)] + tree_elements(ds, options, GROUND)
    lo, hi = FREQUENCIES_HZ
    text_card = f".ac dec {points_per_decade} {lo:g} {hi:g}"
    c = Circuit("* hemospice input impedance", [], [], [Section("tree", [], els)], (1e-3, 1.0, 1e-3), uic=True)
    check(c)
    raw = _run_text(write(c, [text_card]).replace("V_in aortic_root 0 DC 0", "V_in aortic_root 0 DC 0 AC 1"), "ac")
    f = raw["frequency"].real
    z_spice = -1.0 / raw["i(v_in)"]  # the source current flows into its + terminal
    z_numpy = impedance_by_recursion(ds, options, f)
    rel = float(np.max(np.abs(z_spice / z_numpy - 1)))
    return (Check(f"input impedance of the tree, {convention} (.ac vs numpy)", rel, IMPEDANCE_TOL, "relative",
                  f"{len(f)} frequencies {lo:g}-{hi:g} Hz; |Z| at the heart rate, {hr:g} Hz = "
                  f"{np.interp(hr, f, np.abs(z_spice)):.6g} Ohm"),
            {"f_hz": f, "z_spice": z_spice, "z_numpy": z_numpy})


# --- compartment convergence --------------------------------------------------------

def exact_line_impedance(r: float, l: float, c: float, length: float, z_load: complex, w: np.ndarray) -> np.ndarray:
    """Input impedance of a uniform lossy line (telegrapher's equations), per-length r, l, c."""
    zs, yp = r + 1j * w * l, 1j * w * c
    z0, gamma = np.sqrt(zs / yp), np.sqrt(zs * yp)
    t = np.tanh(gamma * length)
    return z0 * (z_load + z0 * t) / (z0 + z_load * t)


def vessel_convergence(ds: DataSet, vessel: str, convention: str = "consistent",
                       counts=(1, 2, 4, 8, 16, 32, 64)) -> tuple[list[tuple[int, float]], float]:
    """Max relative error of Z_in (heart rate harmonics 1-10) of ``vessel`` in N compartments,
    loaded by its own characteristic resistance at 1 Hz, against the exact line; and the
    fitted order of convergence (slope of log error against log N)."""
    conv = units.convention(convention)
    v = ds.vessel(vessel)
    whole = compartments.vessel_rlc(ds, v)
    R, L, C = conv.ohm(whole.r_pa_s_per_m3), conv.henry(whole.l_pa_s2_per_m3), conv.farad(whole.c_m3_per_pa)
    hr = ds.parameters["heart_rate"].value
    f = hr * np.arange(1, 11)
    w = 2 * np.pi * f
    r_load = float(abs(np.sqrt((R + 1j * 2 * np.pi * L) / (1j * 2 * np.pi * C))))  # |Z0| at 1 Hz
    exact = exact_line_impedance(R, L, C, 1.0, r_load, w)  # per-length values with length 1
    errors = []
    for n in counts:
        els = [Element("V_in", ("in", GROUND), value=0.0)]
        els += vessel_block.chain(vessel, "in", "out", [(R / n, L / n, C / n, 0.0, None)] * n, {})
        els = [Element(e.name, e.nodes, e.value, ic=0.0 if e.kind in "CL" else None) for e in els]
        els.append(Element("R_load", ("out", GROUND), r_load))
        c = Circuit("* convergence", [], [], [Section("v", [], els)], (1e-3, 1.0, 1e-3), uic=True)
        check(c)
        cards = [f".ac lin 10 {f[0]:.10g} {f[-1]:.10g}"]
        raw = _run_text(write(c, cards).replace("V_in in 0 DC 0", "V_in in 0 DC 0 AC 1"), "conv")
        z = -1.0 / raw["i(v_in)"]
        errors.append((n, float(np.max(np.abs(z / exact - 1)))))
    ns, es = np.log([n for n, _ in errors[-4:]]), np.log([e for _, e in errors[-4:]])
    order = float(-np.polyfit(ns, es, 1)[0])
    return errors, order


# --- conservation -------------------------------------------------------------------

def periodic_circuit(ds: DataSet, options: Options = Options(), beats: int = 2):
    """The model started from its periodic steady state: (summary, circuit, layout), the
    .include absolute so the deck runs from any folder."""
    from generator import resources
    from generator.simulation.solution import simulate

    model = Model(ds, options)
    sol = simulate(model)
    summary = sol.summary
    steps = Experiment().steps(model.default_steps_per_beat)
    c, layout = assemble.build(model, Experiment(beats, steps), state=sol.steady.final_state,
                               diode_library=str(resources.DIODE_LIBRARY))
    check(c)
    return summary, c, layout


def periodic_run(ds: DataSet, options: Options = Options(), beats: int = 2):
    """The periodic model with every R and C current saved (.save @x[i]), simulated."""
    summary, c, layout = periodic_circuit(ds, options, beats)
    saves = [".save all"] + [f".save @{e.name.lower()}[i]" for e in c.elements() if e.kind in "RC"]
    raw = _run_text(write(c).replace("\n.end\n", "\n" + "\n".join(saves) + "\n.end\n"), "periodic")
    return summary, c, layout, raw


def _current(raw, e: Element) -> np.ndarray:
    """Current through an element from its first to its second node, in A."""
    return raw[f"i({e.name})"] if e.kind in "LV" else raw[f"i(@{e.name.lower()}[i])"]


def conservation(ds: DataSet) -> list[Check]:
    summary, c, layout, raw = periodic_run(ds)
    conv = units.convention(layout.convention)
    co_amp = conv.amp(summary["cardiac_output_ml_s"])
    elements = c.elements()
    touching: dict[str, list[tuple[Element, float]]] = {}
    for e in elements:
        touching.setdefault(e.nodes[0], []).append((e, 1.0))
        touching.setdefault(e.nodes[1], []).append((e, -1.0))
    worst, worst_node, checked = 0.0, "", 0
    for node, incident in touching.items():
        if node == GROUND or any(e.kind in "DX" for e, _ in incident):
            continue
        net = sum(sign * _current(raw, e) for e, sign in incident)  # current leaving the node
        checked += 1
        m = float(np.max(np.abs(net)))
        if m > worst:
            worst, worst_node = m, node
    checks = [Check(f"KCL at every node of R, L, C and sources ({checked} nodes, every sample)", worst / co_amp,
                    KCL_TOL, "of the output", f"worst {worst:.3g} A at {worst_node}; output {co_amp:.4g} A")]
    T = layout.period_s
    t_end = float(raw["time"][-1])
    for chamber, inflow, outflow in (("left", "mitral", "aortic"), ("right", "tricuspid", "pulmonary")):
        vin = results.volume_ml(raw, layout.valve_meter[inflow], t_end - T, t_end, layout.convention)
        vout = results.volume_ml(raw, layout.valve_meter[outflow], t_end - T, t_end, layout.convention)
        checks.append(Check(f"{chamber} ventricle: volume in = volume out over a steady beat",
                            abs(vin - vout) / vout, VENTRICLE_TOL, "of the stroke volume",
                            f"in {vin:.5f} ml ({inflow}), out {vout:.5f} ml ({outflow})"))
    caps = [e for e in elements if e.kind == "C"]
    total = sum(e.value * (raw[f"v({e.nodes[0]})"] - (0.0 if e.nodes[1] == GROUND else raw[f"v({e.nodes[1]})"]))
                for e in caps)
    total_ml = conv.volume_ml(1.0) * total
    drift = float(np.max(total_ml) - np.min(total_ml))
    checks.append(Check("total stored volume constant over two steady beats", drift / float(np.mean(total_ml)),
                        1e-6, "relative", f"{float(np.mean(total_ml)):.6f} ml, range {drift:.3g} ml"))
    return checks


# --- second engine: gnucap ---------------------------------------------------------

GNUCAP_SITES = {"ascending aorta": "asc_aorta_out", "right femoral": "r_femoral_out", "right atrium": "right_atrium"}
GNUCAP_EXPLAIN_MMHG = 0.5


def gnucap_comparison(ds: DataSet) -> dict:
    """The default model from its periodic state, two beats in ngspice and in gnucap; the
    largest pressure difference over the last beat at GNUCAP_SITES."""
    _, c, layout = periodic_circuit(ds)
    text = write(c)
    raw = _run_text(text, "both")
    nodes = list(GNUCAP_SITES.values())
    t_g, v_g, log = run_gnucap(text, nodes)
    T = layout.period_s
    last = (t_g >= T - 1e-9)
    out = {"sites": {}, "warnings": sorted({l.split("?")[-1].strip() for l in log.splitlines() if "?" in l})}
    for site, node in GNUCAP_SITES.items():
        ng = np.interp(t_g[last], raw["time"], raw[f"v({node})"])
        diff = v_g[node][last] - ng
        out["sites"][site] = {"node": node, "max_abs_mmhg": float(np.max(np.abs(diff))),
                              "mean_mmhg": float(np.mean(diff)),
                              "ngspice_max": float(ng.max()), "ngspice_min": float(ng.min()),
                              "gnucap_max": float(v_g[node][last].max()), "gnucap_min": float(v_g[node][last].min())}
    out["max_valve_current_ma"] = 1e3 * max(float(np.max(np.abs(raw[f"i({m})"]))) for m in layout.valve_meter.values())
    out["t"], out["gnucap"], out["raw"] = t_g, v_g, raw
    return out


# --- the report ---------------------------------------------------------------------

FIGURE_FOLDER = "verification"  # beside the report: docs/verification.md -> docs/verification/
MODEL_COUNTS = (1, 2, 4)  # compartments per vessel in the default-model study (report only)


PHYSIOLOGY_SITES = ("ascending_aorta", "common_carotid", "brachial", "radial", "abdominal_aorta", "common_femoral",
                    "popliteal", "posterior_tibial", "anterior_tibial")  # the sites of metrics.TREE_SITES
CONVERGENCE_TOL_MMHG = 0.5  # issue 12: no reported pressure moves by more than this


def physiological_convergence(model=None) -> dict:
    """The physiological model as built, with every vessel's compartments doubled, and with the
    time step quartered: the reported pressures (systolic, diastolic, mean) at PHYSIOLOGY_SITES
    and their largest change against the model as built."""
    from generator.model.model import Model
    from generator.simulation.solution import simulate

    base = model or Model.physiological()
    steps = Experiment().steps(base.default_steps_per_beat)
    runs = {"as built": simulate(base), "compartments x 2": simulate(base.with_options(compartments=2 * base.options.compartments)),
            "time step / 4": simulate(base, steps_per_beat=4 * steps)}
    reported = {name: {site: tuple(sol.summary["tree_pressure_mmhg"][site][k]
                                   for k in ("systolic_mmhg", "diastolic_mmhg", "mean_mmhg"))
                       for site in PHYSIOLOGY_SITES} for name, sol in runs.items()}
    ref = reported["as built"]
    change = {name: max(abs(a - b) for site in PHYSIOLOGY_SITES for a, b in zip(values[site], ref[site]))
              for name, values in reported.items() if name != "as built"}
    return {"reported": reported, "change": change, "compartments": {n: s.summary["compartment_total"] for n, s in runs.items()},
            "steps": {n: s.summary["steps_per_beat"] for n, s in runs.items()}}


def physiological_convergence_lines(study: dict) -> list[str]:
    lines = ["## Convergence of the physiological model", "",
             "The physiological model (`Model.physiological()`) as built (its compartment criterion, "
             "`data/physiological/model.csv`), with every vessel's compartments doubled, and with the time step",
             f"quartered. Systolic / diastolic / mean pressure (mmHg) at the sites of `docs/physiology.md`'s pressures along "
             f"the tree; the issue's bound is {CONVERGENCE_TOL_MMHG:g} mmHg.", "",
             "| run | compartments | steps per beat | " + " | ".join(PHYSIOLOGY_SITES) + " | largest change (mmHg) |",
             "|---|---|---|" + "---|" * (len(PHYSIOLOGY_SITES) + 1)]
    for name, values in study["reported"].items():
        cells = " | ".join(f"{s:.2f} / {d:.2f} / {m:.2f}" for s, d, m in (values[x] for x in PHYSIOLOGY_SITES))
        change = "-" if name == "as built" else f"{study['change'][name]:.3f}"
        lines.append(f"| {name} | {study['compartments'][name]} | {study['steps'][name]} | {cells} | {change} |")
    return lines + [""]


def default_model_convergence(ds: DataSet, convention: str, counts=MODEL_COUNTS) -> list[dict]:
    """Every vessel in N compartments: steady aortic and femoral waveforms against the
    finest N (largest difference over the beat)."""
    from generator.simulation.solution import simulate

    beats = {}
    for n in counts:
        sol = simulate(Model(ds, Options(convention=convention, compartments=n)))
        grid = np.linspace(0, sol.period_s, 400, endpoint=False)
        beats[n] = (sol.summary, {site: np.interp(grid, sol.time_s, sol.pressure_mmhg(site))
                                  for site in ("asc_aorta", "r_femoral")})
    ref = beats[max(counts)][1]
    return [{"convention": convention, "n": n, "steady": s["steady_state"], "beats": s["beats_simulated"],
             "aorta": f"{s['aorta_systolic_mmhg']:.1f} / {s['aorta_diastolic_mmhg']:.1f}",
             "aorta_diff_mmhg": float(np.max(np.abs(w["asc_aorta"] - ref["asc_aorta"]))),
             "femoral_diff_mmhg": float(np.max(np.abs(w["r_femoral"] - ref["r_femoral"])))}
            for n, (s, w) in beats.items()]


def _impedance_figure(curves: dict, hr: float, path: Path) -> None:
    import matplotlib.pyplot as plt

    from generator.results.plots import save_figure

    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for conv, d in curves.items():
        a1.loglog(d["f_hz"], np.abs(d["z_spice"]) / 1e3, label=f"{conv}: ngspice .ac")
        a1.loglog(d["f_hz"], np.abs(d["z_numpy"]) / 1e3, "k:", lw=1)
        a2.semilogx(d["f_hz"], np.degrees(np.angle(d["z_spice"])), label=conv)
        a2.semilogx(d["f_hz"], np.degrees(np.angle(d["z_numpy"])), "k:", lw=1)
    for k in range(1, 21):
        if hr * k <= FREQUENCIES_HZ[1]:
            for ax in (a1, a2):
                ax.axvline(hr * k, color="0.85", lw=0.6, zorder=0)
    a1.set_ylabel("|Z| (kOhm = Pa s/ml)")
    a1.set_title("tree input impedance at the aortic root\n(dotted: numpy; grey lines: heart-rate harmonics)", fontsize=10)
    a1.legend(fontsize=8)
    a2.set_ylabel("phase (degrees)")
    a2.set_xlabel("frequency (Hz)")
    a2.legend(fontsize=8)
    fig.tight_layout()
    save_figure(fig, path)


def _convergence_figure(results: dict, path: Path) -> None:
    import matplotlib.pyplot as plt

    from generator.results.plots import save_figure

    fig, ax = plt.subplots(figsize=(6, 4))
    for vessel, (errors, order) in results.items():
        ax.loglog([n for n, _ in errors], [e for _, e in errors], "o-", label=f"{vessel} (order {order:.2f})")
    ax.set_xlabel("compartments N")
    ax.set_ylabel("max relative error of Z_in, harmonics 1-10")
    ax.set_title("one vessel in N compartments against the exact line (kH)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, path)


def checks_table(checks: list[Check]) -> list[str]:
    lines = ["| check | measured error | tolerance | pass | detail |", "|---|---|---|---|---|"]
    for c in checks:
        lines.append(f"| {c.name} | {c.measured:.3g} {c.unit} | {c.tolerance:g} | {'yes' if c.ok else 'NO'} | {c.detail} |")
    return lines


def report(ds: DataSet, with_model_study: bool = True, figure_dir: Path | None = None) -> str:
    """The report's text; its figures go into ``figure_dir`` (none when None)."""
    analytic = [rc_step(ds), rlc_step(ds), windkessel_decay(ds), tree_dc_resistance(ds)]
    cons = conservation(ds)
    imp, curves = [], {}
    for conv in ("paper", "consistent"):
        check_, curves[conv] = input_impedance(ds, conv)
        imp.append(check_)
    conv_results = {v: vessel_convergence(ds, v) for v in ("thoracic_aorta", "r_femoral")}
    hr = ds.parameters["heart_rate"].value
    lines = ["# Verification: does each number mean what the circuit means?", "",
             "Generated by `make verification` (`python -m generator verify`). Every check runs the real pipeline",
             "(generator blocks -> netlist -> ngspice -> raw reader -> units) and compares it with a reference that",
             "hemospice's circuit code did not produce. `tests/test_verification.py` asserts each check.", "",
             "## Analytic cases", ""] + checks_table(analytic)
    lines += ["", "The DC reduction is computed from the element table alone (`results/elements.csv`): "
              "R_in(v) = sum of v's compartment resistances + the parallel combination of its children's R_in.", "",
              "## Conservation (default model from its periodic state, two beats)", ""] + checks_table(cons)
    lines += ["", "KCL is checked with ngspice's own device currents (`.save @r_x[i]`, `@c_x[i]`, inductor and source",
              "branch currents) at every node made of resistors, inductors, capacitors and sources; valve nodes "
              "(diodes) are excluded.", "",
              "## Input impedance of the arterial tree", "",
              "Seen from the aortic root with the terminal node held at 0 V (the tree alone; a terminal vessel's last",
              f"capacitor is then shorted), {FREQUENCIES_HZ[0]:g}-{FREQUENCIES_HZ[1]:g} Hz. numpy: each compartment Z = R + jwL + 1/(jwC + 1/Z_downstream),",
              "children in parallel, from the element table.", ""] + checks_table(imp)
    lines += ["", "![input impedance](verification/impedance.png)", "",
              "## Compartment convergence of one vessel", "",
              "Consistent convention; the vessel in N equal compartments (R-L then C), loaded by the modulus of its own",
              "characteristic impedance at 1 Hz, against the exact uniform lossy line",
              "Z_in = Z0 (Z_L + Z0 tanh(gl)) / (Z0 + Z_L tanh(gl)), Z0 = sqrt((R'+jwL')/(jwC')), g = sqrt((R'+jwL') jwC'),",
              f"at the heart-rate harmonics 1-10 ({hr:.2g}-{10 * hr:.3g} Hz). Largest relative error of Z_in:", "",
              "| N | " + " | ".join(str(n) for n, _ in conv_results["thoracic_aorta"][0]) + " | order |",
              "|---|" + "---|" * (len(conv_results["thoracic_aorta"][0]) + 1)]
    for v, (errors, order) in conv_results.items():
        lines.append(f"| {v} | " + " | ".join(f"{e:.3g}" for _, e in errors) + f" | {order:.2f} |")
    lines += ["", "First order, as expected of L-sections (the shunt C at one end of each compartment); a pi or T",
              "section would be second order. ![convergence](verification/convergence.png)", ""]
    if with_model_study:
        study = default_model_convergence(ds, "paper") + default_model_convergence(ds, "consistent")
        lines += ["## Compartments per vessel in the default model", "",
                  f"Every vessel in N compartments; steady beat against N = {max(MODEL_COUNTS)} (the finest run here);",
                  "largest pressure difference over the beat. Select N with `--compartments N` or, per vessel,",
                  "`--compartments-for VESSEL=N`.", "",
                  "| convention | N | steady state | beats | aorta (mmHg) | aorta difference (mmHg) | "
                  "femoral difference (mmHg) |", "|---|---|---|---|---|---|---|"]
        for r in study:
            lines.append(f"| {r['convention']} | {r['n']} | {r['steady']} | {r['beats']} | {r['aorta']} | {r['aorta_diff_mmhg']:.2f} | "
                         f"{r['femoral_diff_mmhg']:.2f} |")
        paper = {r["n"]: r for r in study if r["convention"] == units.DEFAULT_CONVENTION}
        ok = [n for n, r in paper.items() if r["aorta_diff_mmhg"] <= 1 and r["femoral_diff_mmhg"] <= 1]
        coarse = paper[min(MODEL_COUNTS)]
        sensitive = "femoral" if coarse["femoral_diff_mmhg"] > coarse["aorta_diff_mmhg"] else "aorta"
        lines += ["", f"Paper convention: within 1 mmHg of N = {max(MODEL_COUNTS)} at the aorta and the femoral from "
                  f"N = {min(ok) if ok else 'none of the counts run'}; the {sensitive} is the more sensitive of the two "
                  f"(at N = {min(MODEL_COUNTS)}).", "",
                  "Consistent convention: with the paper's single terminal node and inductances in kH the tree is a",
                  "lightly damped resonant network, and refining it adds ringing modes. The finer study of this",
                  "convention (period / 16000, N up to 16, several minutes) is too slow for this report: its own",
                  "script writes it, every number from its run, in [convergence-study.md](convergence-study.md)",
                  "(`scripts/convergence_study.py 16000 4 8 16 --output docs/convergence-study.md`). A damped",
                  "termination of the tree (per-bed Windkessels instead of the paper's single arteriole node) is",
                  "the model change that study points to.", ""]
    if with_model_study:
        lines += physiological_convergence_lines(physiological_convergence())
    g = None
    if gnucap_path():
        g = gnucap_comparison(ds)
        gv = run.package_version("gnucap")
        lines += ["## Second engine: gnucap", "",
                  f"The default model from its periodic state, two beats, in gnucap{f' {gv} (Debian package)' if gv else ''}"
                  f" and {run.ngspice_version()}. The",
                  "adapter (`generator/run/engines.py`, `run_gnucap`) adds `.print tran v(...)` to a copy of the deck. Last beat:", "",
                  "| site | node | ngspice max / min (mmHg) | gnucap max / min (mmHg) | largest difference (mmHg) |",
                  "|---|---|---|---|---|"]
        for site, d in g["sites"].items():
            lines.append(f"| {site} | {d['node']} | {d['ngspice_max']:.2f} / {d['ngspice_min']:.2f} | "
                         f"{d['gnucap_max']:.2f} / {d['gnucap_min']:.2f} | {d['max_abs_mmhg']:.3f} |")
        big = [s for s, d in g["sites"].items() if d["max_abs_mmhg"] > GNUCAP_EXPLAIN_MMHG]
        lines += ["", "gnucap warned: " + "; ".join(g["warnings"]) + ".",
                  (f"No difference exceeds {GNUCAP_EXPLAIN_MMHG:g} mmHg: the ignored PSpice parameters (IKF, high "
                   "injection; ISR and NR, recombination current) matter little at these currents (largest valve "
                   f"current {g['max_valve_current_ma']:.3g} mA), and no valve of the default set reaches breakdown, "
                   "which gnucap does not model." if not big else
                   f"Differences above {GNUCAP_EXPLAIN_MMHG:g} mmHg at: " + ", ".join(big) + "."), ""]
    else:
        lines += ["## Second engine: gnucap", "", "gnucap is not installed here: comparison not run.", ""]
    if figure_dir is not None:
        _impedance_figure(curves, ds.parameters["heart_rate"].value, Path(figure_dir) / "impedance.png")
        _convergence_figure(conv_results, Path(figure_dir) / "convergence.png")
    return "\n".join(lines)
