"""Independent verification: each check runs the real pipeline (generator blocks ->
netlist -> ngspice -> raw reader -> units) and compares it with a reference that
hemospice's circuit code did not produce: a closed form, a series/parallel reduction
by hand, or a numpy computation from the element table.

    .venv/bin/python -m generator verify       (make verification: docs/verification.md)

Checks (``verification_checks``; tests/reports/test_verification.py asserts each, with its own tolerances):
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
from pathlib import Path

import numpy as np

from generator.model import units
from generator.model.data import DataSet
from generator.model.model import Model
from generator.model.options import Experiment, Options
from generator.netlist import compartments
from generator.netlist.circuit import check
from generator.reports import verification_svzerod
from generator.reports.verification_checks import (  # noqa: F401 (named here too)
    ANALYTIC_TOL, Check, conservation, exact_line_impedance, FREQUENCIES_HZ, gnucap_comparison,
    GNUCAP_EXPLAIN_MMHG, GNUCAP_SITES, impedance_by_recursion, IMPEDANCE_TOL, input_impedance, KCL_TOL,
    periodic_circuit, periodic_run, rc_step, rlc_step, tree_dc_resistance, tree_elements, tree_resistance_by_hand,
    VENTRICLE_TOL, vessel_convergence, windkessel_decay,
)
from generator.results import waveforms as results
from generator.run import engines as run
from generator.run.engines import gnucap_path, run_gnucap


# --- the report ---------------------------------------------------------------------

FIGURE_FOLDER = "verification"  # beside the report: docs/verification.md -> docs/verification/
MODEL_COUNTS = (1, 2, 4)  # compartments per vessel in the default-model study (report only)


PHYSIOLOGY_SITES = ("ascending_aorta", "common_carotid", "brachial", "radial", "abdominal_aorta", "common_femoral",
                    "popliteal", "posterior_tibial", "anterior_tibial")  # the sites of metrics.TREE_SITES
CONVERGENCE_TOL_MMHG = 0.5  # issue 12: no reported pressure moves by more than this


TITLE = "# Verification: does each number mean what the circuit means?"  # the first line of what it writes (the command line writes over a file only with it)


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
    for conv in units.CONVENTIONS:
        check_, curves[conv] = input_impedance(ds, conv)
        imp.append(check_)
    conv_results = {v: vessel_convergence(ds, v) for v in ("thoracic_aorta", "r_femoral")}
    hr = ds.parameters["heart_rate"].value
    lines = [TITLE, "",
             "Generated by `make verification` (`python -m generator verify`). Every check runs the real pipeline",
             "(generator blocks -> netlist -> ngspice -> raw reader -> units) and compares it with a reference that",
             "hemospice's circuit code did not produce. `tests/reports/test_verification.py` asserts each check.", "",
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
    lines += _model_study_lines(ds, with_model_study)
    lines += _gnucap_lines(ds)
    if figure_dir is not None:
        _impedance_figure(curves, ds.parameters["heart_rate"].value, Path(figure_dir) / "impedance.png")
        _convergence_figure(conv_results, Path(figure_dir) / "convergence.png")
    return "\n".join(lines)


def _model_study_lines(ds, with_model_study) -> list[str]:
    lines: list[str] = []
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
        lines += verification_svzerod.lines()
        lines += verification_svzerod.cases_lines()
    return lines


def _gnucap_lines(ds) -> list[str]:
    lines: list[str] = []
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
    return lines
