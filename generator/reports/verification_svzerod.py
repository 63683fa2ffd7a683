"""docs/verification.md's section "Side by side with svZeroDSolver" (``generator.studies.side_by_side``):
both models' open-loop trees in ngspice and in svZeroDSolver, each solver's step halved until it has
converged, the agreement of the finest runs against the tolerance their convergence gives, and each
solver's CPU time a beat at equal accuracy."""

from __future__ import annotations

from generator import resources
from generator.formats import svzerod
from generator.model.model import Model
from generator.studies import side_by_side as sbs

TITLE = "## Side by side with svZeroDSolver"
START_STEPS = 500  # each ladder's coarsest steps a beat
MAX_RUNS = 6  # 500 ... 16000 steps a beat


def study(models: tuple[Model, ...] | None = None) -> list[sbs.SideBySide]:
    models = models or (Model.default(), Model.physiological())
    return [sbs.compare(svzerod.tree_of(m), {s: START_STEPS for s in sbs.SOLVERS}, sbs.BEATS, MAX_RUNS)
            for m in models]


def _unit(quantity: str) -> str:
    return "mmHg" if quantity == "pressure_mmhg" else "ml/s"


def agreement_lines(result: sbs.SideBySide) -> list[str]:
    ng, sv = result.ladders["ngspice"], result.ladders["svzerod"]
    agree, tol, span = result.agreement, result.tolerance, sbs.pulse(sv.finest)
    lines = [f"**{result.model_name}** (finest runs: ngspice {ng.finest.steps_per_beat}, svZeroDSolver "
             f"{sv.finest.steps_per_beat} steps a beat; converged: ngspice {'yes' if ng.converged() else 'NO'}, "
             f"svZeroDSolver {'yes' if sv.converged() else 'NO'})", "",
             "| site | quantity | pulse | largest difference | tolerance | last halving ngspice / svZeroDSolver | within |",
             "|---|---|---|---|---|---|---|"]
    for (site, q), d in agree.items():
        lines.append(f"| {sbs.SITE_LABELS[site]} ({site}) | {q.split('_')[0]} ({_unit(q)}) | {span[(site, q)]:.4g} | "
                     f"{d:.3g} | {tol[(site, q)]:.3g} | {ng.change[(site, q)]:.3g} / {sv.change[(site, q)]:.3g} | "
                     f"{'yes' if d <= tol[(site, q)] else 'NO'} |")
    return lines + [""]


def timing_lines(results: list[sbs.SideBySide]) -> list[str]:
    lines = ["| model | solver | steps a beat at equal accuracy | CPU s a beat there | ladder (steps a beat) | "
             "CPU s a beat on the ladder |", "|---|---|---|---|---|---|"]
    for r in results:
        for solver in sbs.SOLVERS:
            run, lad = r.equal_accuracy(solver), r.ladders[solver]
            lines.append(f"| {r.model_name} | {solver} | {run.steps_per_beat} | {run.cpu_s_per_beat:.3f} | "
                         + ", ".join(str(x.steps_per_beat) for x in lad.runs) + " | "
                         + ", ".join(f"{x.cpu_s_per_beat:.3f}" for x in lad.runs) + " |")
    return lines + [""]


def lines(results: list[sbs.SideBySide] | None = None) -> list[str]:
    """The section's lines, from a fresh study when ``results`` is None."""
    results = results if results is not None else study()
    out = [TITLE, "",
           "`hemospice export --format svzerod` writes a model's open-loop arterial tree (docs/svzerod.md); here that",
           "network runs in svZeroDSolver (`svzerod` package) and, as a SPICE deck of the same network",
           "(`generator/netlist/open_tree.py`: the inflow a PWL current source at the root, the same RCR outlets,",
           "walls without damping), in ngspice. The inflow is the aortic-valve flow of the model's own periodic",
           f"beat; both start from rest and run {sbs.BEATS} beats; the last beat is compared at {sbs.GRID} points:",
           "the pressure and the inflow at the inlet of each site's vessel.", "",
           f"Tolerance, from convergence alone: each solver's step is halved from period/{START_STEPS} until a",
           f"halving changes every waveform by less than {sbs.CONVERGED:g} of its pulse (its range over the beat).",
           "Both integrators are second order (ngspice's gear-2 with its step held at period/steps: reltol 1e-6,",
           "trtol 1e7; svZeroDSolver's generalized-alpha), so the finest run's own error is about a third of its",
           "last halving's change d, and two solvers of one network differ by at most d_ngspice + d_svZeroDSolver;",
           f"the tolerance is {sbs.MARGIN:g} x that, plus {sbs.FLOOR:g} of the pulse (the prescribed root inflow",
           "agrees to rounding).", ""]
    for r in results:
        out += agreement_lines(r)
    out += ["CPU time a beat at equal accuracy: each solver's coarsest run within the tolerance above of its own",
            "finest run (ngspice: the child process's user + system time, the deck's parsing included;",
            "svZeroDSolver: this process's time in `svzerod.simulate`, its result table included). Measured on",
            "this project's shared 2-core machine: the numbers vary by about half from run to run.", ""]
    return out + timing_lines(results)


CASES_TITLE = "## svZeroDSolver's own test cases"
# the suite's cases as data, in a checkout only (tests/data/svzerod_cases/SOURCE.md)
CASES_DIR = resources.CHECKOUT / "tests" / "data" / "svzerod_cases" if resources.CHECKOUT is not None else None


def cases_lines(cases_dir=None, rows: list[dict] | None = None) -> list[str]:
    """The section on svZeroDSolver's suite (``studies.svzerod_cases``): every case with its verdict."""
    from generator.studies import svzerod_cases

    if rows is None and (cases_dir or CASES_DIR) is None:
        return [CASES_TITLE, "", "Not in an installed package: the cases are data of the checkout's tests/.", ""]
    rows = rows if rows is not None else svzerod_cases.run_all(cases_dir or CASES_DIR)
    ran = [r for r in rows if "ngspice" in r]
    passed = [r for r in ran if r["verdict"] == "pass"]
    out = [CASES_TITLE, "",
           "svZeroDSolver's test suite (`tests/data/svzerod_cases/`: its `tests/cases/*.json` and stored results, BSD-3-Clause,",
           "source commit in `SOURCE.md`). Every case the import reads (`generator.formats.svzerod.to_tree`: `BloodVessel`,",
           "`BloodVesselCRL`, `BloodVesselRC`, `NORMAL_JUNCTION`, `BloodVesselJunction`, `FLOW` and `PRESSURE` inflows,",
           "`RCR`, `RESISTANCE`, `PRESSURE`, `FLOW`, `CORONARY` or `CORONARY_VAR_RES` outlets; valves, chambers and closed",
           "loops: `generator.formats.svzerod_loop`; docs/svzerod.md) runs as hemospice's deck in",
           f"ngspice (at least {svzerod_cases.MIN_STEPS} steps a cycle, five times that with valves or chambers, ten a stored point)",
           "and is compared with the stored result on",
           "its last cycle: the largest difference of each quantity over every vessel, relative to that quantity's largest",
           f"magnitude; pass within {svzerod_cases.TOLERANCE:g}. The last column is svZeroDSolver run here against its own stored",
           f"result. {len(ran)} of {len(rows)} cases run, {len(passed)} pass.", "",
           "| case | blocks | pressure (in / out) | flow (in / out) | svZeroDSolver here | verdict |", "|---|---|---|---|---|---|"]
    for r in rows:
        verdict = r["verdict"]
        if "ngspice" in r and "pressure_in" in r["ngspice"]:
            d = r["ngspice"]
            cells = (f"{d['pressure_in']:.2g} / {d['pressure_out']:.2g} | {d['flow_in']:.2g} / {d['flow_out']:.2g} | "
                     f"{r['svzerod']:.2g}")
        elif "ngspice" in r:  # variable-based: by connection, and the chambers' volumes
            d = r["ngspice"]
            volume = f"; volume {d['Vc']:.2g}" if "Vc" in d else ""
            cells = f"{d['pressure']:.2g} (connections) | {d['flow']:.2g} (connections){volume} | {r['svzerod']:.2g}"
        else:
            cells = " | | "
        if "deck_vs_refined_svzerod" in r:  # vessel-based (in / out) or variable-based (by connection): the worst of each kind
            f = r["deck_vs_refined_svzerod"]
            worst = {kind: max(v for k, v in f.items() if k.startswith(kind)) for kind in ("pressure", "flow")}
            verdict += (f" (svZeroDSolver here at {svzerod_cases.REFINE}x its points, at most "
                        f"{svzerod_cases.REFINED_POINTS} a cycle, against the deck: pressure {worst['pressure']:.2g}, "
                        f"flow {worst['flow']:.2g})")
        out.append(f"| {r['case']} | {r['blocks']} | {cells} | {verdict} |")
    return out + ["", "Where a run case differs (both checked by hand): `pulsatileFlow_bifurcationR_RCR_cycle_error` stores",
                  "svZeroDSolver's run at 5 points a cycle; the same case at 1001 points a cycle in svZeroDSolver agrees with",
                  "the deck to 1e-6. In `pulsatileFlow_CStenosis_steadyPressure*` (a vessel of C and a stenosis alone, R = L = 0,",
                  "its outlet pressure held) the equations make flow_out equal flow_in; the stored flow_out differs from the",
                  "stored flow_in by 2.4 % of it, which is the difference in flow_out here. In `pulsatileFlow_CRL` (a CRL",
                  "vessel, C 1 at its inlet, whose inlet pressure 0.5 sin t is given at 301 points) the deck's flow_in is Q_out",
                  "+ C times the slope of the pressure's linear piece (to 2e-7 away from its points), svZeroDSolver's is",
                  "its integrator's derivative over its own steps: against the exact Q = cos 2t + 0.5 cos t the stored",
                  "flow_in is off by 1.8e-4, the deck's by 3.0e-3 (the pieces' slopes, up to 0.5 x half a piece's 0.021).", ""]
