"""The checks of the verification, each against a reference hemospice's circuit code did not produce (a closed form, a reduction by hand, a numpy computation from the element table, a second engine); docs/verification.md is written from them by ``verification.report``."""

from __future__ import annotations

import csv
import io
import math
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
from generator.run.engines import run_gnucap
from generator.io.scratch import private_folder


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
    with private_folder(prefix="hemospice-verify-") as tmp:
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
