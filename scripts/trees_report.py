"""Write docs/trees.md's measured section and its figure: the ADAN56 tree (data/trees/adan56, converted by
scripts/adan56_tree.py) simulated by the physiological model beside the physiological model of Table 1's
tree; every number of the section comes from the run that writes it.

    PYTHONPATH=. python scripts/trees_report.py            # rewrites the part of docs/trees.md below its marker
"""

from __future__ import annotations

import argparse
import platform
import resource
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from generator.model.model import Model  # noqa: E402
from generator.simulation.solution import simulate  # noqa: E402

ADAN56 = ROOT / "data" / "trees" / "adan56"
MARKER = "<!-- measured: scripts/trees_report.py writes everything below this line -->"
# (label, the site in Table 1's tree, the site in ADAN56): vessel outlets, or the aortic root node
SITES = (("aortic root", "aortic_root", "aortic_root"),
         ("right common carotid (outlet)", "r_common_carotid", "common_carotid_r"),
         ("right brachial (outlet)", "r_brachial", "brachial_r"),
         ("right radial (outlet)", "r_radial", "radial_r"),
         ("abdominal aorta (infrarenal)", "abdominal_aorta_2", "abdominal_aorta_iv"),
         ("right femoral (outlet)", "r_femoral", "femoral_r_ii"),
         ("right anterior tibial (outlet)", "r_ant_tibial", "anterior_tibial_r"))
FIGURE = ROOT / "docs" / "trees" / "adan56_pressures.png"


def _cpu_s() -> float:
    """CPU time of this process and of its finished children (ngspice)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def run(model: Model) -> tuple[object, float, float]:
    t0, c0 = time.perf_counter(), _cpu_s()
    sol = simulate(model)
    return sol, time.perf_counter() - t0, _cpu_s() - c0


def pressures(sol, site: str) -> tuple[float, float, float]:
    w = sol.beat
    p = w.pressure(sol.node_of(site))
    t = w.time_s
    return float(p.max()), float(p.min()), float(np.trapezoid(p, t) / (t[-1] - t[0]))


def figure(table1, adan) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from generator.io.files import atomic_write_bytes
    from generator.results.plots import png_bytes

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=True)
    for ax, sol, title, col in ((axes[0], table1, "physiological model (Table 1's tree)", 1),
                                (axes[1], adan, "physiological model on ADAN56's tree", 2)):
        t = sol.beat.time_s - sol.beat.time_s[0]
        for i, row in enumerate(SITES):
            ax.plot(t, sol.beat.pressure(sol.node_of(row[col])), lw=1.2, label=row[0],
                    color=plt.cm.viridis(i / (len(SITES) - 1)))
        ax.set_title(title)
        ax.set_xlabel("time in the beat (s)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("pressure (mmHg)")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    FIGURE.parent.mkdir(parents=True, exist_ok=True)
    atomic_write_bytes(FIGURE, png_bytes(fig, dpi=80))  # a small file to commit


def section(table1, adan, times) -> str:
    s1, s2 = table1.summary, adan.summary
    lines = [MARKER, "", "## ADAN56 beside the physiological model (measured)", "",
             "`hemospice simulate --model physiological` on each tree: the same heart, lungs and veins; ADAN56's "
             "own geometry, blood and 31 outlet Windkessels (unscaled). One beat at the periodic steady state; "
             "Table 1's tree starts from its stored periodic state, ADAN56's from the mean-flow state.", "",
             "| quantity | Table 1's tree | ADAN56 |", "|---|---|---|",
             f"| vessels (outlets) | {len(table1.model.vessel_names)} ({len(table1.model.data.beds)} beds) | "
             f"{len(adan.model.vessel_names)} ({len(adan.model.data.beds)} beds) |",
             f"| cardiac output (ml/s) | {s1['cardiac_output_ml_s']:.1f} | {s2['cardiac_output_ml_s']:.1f} |",
             f"| peak aortic flow (ml/s) | {s1['peak_aortic_flow_ml_s']:.0f} | {s2['peak_aortic_flow_ml_s']:.0f} |",
             f"| input resistance Z0 (mmHg s/ml) | {s1['aortic_input_impedance']['z0_mmhg_s_per_ml']:.3f} | "
             f"{s2['aortic_input_impedance']['z0_mmhg_s_per_ml']:.3f} |",
             f"| characteristic impedance Zc (mmHg s/ml) | {s1['aortic_input_impedance']['zc_mmhg_s_per_ml']:.3f} | "
             f"{s2['aortic_input_impedance']['zc_mmhg_s_per_ml']:.3f} |",
             f"| steady state (beats, runs, largest beat change) | {s1['steady_state']} ({s1['beats_simulated']}, "
             f"{s1['simulator_runs']}, {s1['max_beat_change_mmhg']:.3f} mmHg) | {s2['steady_state']} "
             f"({s2['beats_simulated']}, {s2['simulator_runs']}, {s2['max_beat_change_mmhg']:.3f} mmHg) |",
             f"| circulation (plausibility) | {s1['plausibility']['plausible']} | {s2['plausibility']['plausible']} |",
             f"| wall time / CPU time, ngspice included (s) | {times[0][0]:.1f} / {times[0][1]:.1f} | "
             f"{times[1][0]:.1f} / {times[1][1]:.1f} |", "",
             "Pressures, systolic / diastolic (mean), mmHg:", "",
             "| site | Table 1's tree | ADAN56 |", "|---|---|---|"]
    for label, a, b in SITES:
        p1, p2 = pressures(table1, a), pressures(adan, b)
        lines.append(f"| {label} (`{a}`, `{b}`) | {p1[0]:.1f} / {p1[1]:.1f} ({p1[2]:.1f}) | "
                     f"{p2[0]:.1f} / {p2[1]:.1f} ({p2[2]:.1f}) |")
    lines += ["", f"![pressures along both trees](trees/{FIGURE.name})", "",
              "Metrics that need a site ADAN56 does not name (summary.json `not_in_this_tree`): "
              + ", ".join(f"`{k}`" for k in sorted(s2.get("not_in_this_tree", {}))) + ".", "",
              f"Measured on {platform.machine()} with {platform.python_version()}, the machine shared with other "
              "work (wall times vary with its load; the CPU time is this process's and its ngspice runs').", ""]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--doc", type=Path, default=ROOT / "docs" / "trees.md")
    args = p.parse_args(argv)
    table1, *t1 = run(Model.physiological())
    adan, *t2 = run(Model.named("physiological", data_dir=ADAN56))
    figure(table1, adan)
    text = args.doc.read_text()
    head = text.split(MARKER)[0].rstrip("\n") + "\n\n"
    args.doc.write_text(head + section(table1, adan, (t1, t2)))
    print(f"{args.doc}: ADAN56 {adan.summary['aortic_root_systolic_mmhg']:.1f} / "
          f"{adan.summary['aortic_root_diastolic_mmhg']:.1f} mmHg, {adan.summary['cardiac_output_ml_s']:.1f} ml/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
