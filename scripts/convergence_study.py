#!/usr/bin/env python3
"""Compartments per vessel in the default model, consistent (kH) convention, at a fine step.

    .venv/bin/python scripts/convergence_study.py 16000 4 8 16      (steps per beat, then N ...)

For each N: every vessel in N compartments, periodic steady state at period / steps, and the
steady beat's aortic and femoral pressure; then the largest difference between successive N.
Slow (N = 16 at 16000 steps takes minutes); docs/verification.md quotes its output.
"""

import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from generator import compartments, data, simulate  # noqa: E402


def main() -> int:
    steps, counts = int(sys.argv[1]), [int(a) for a in sys.argv[2:]]
    ds = data.load()
    res = {}
    for n in counts:
        t0 = time.perf_counter()
        s, keep, ss = simulate.steady_summary(ds, compartments.Options(convention="consistent", compartments=n),
                                              steps_per_beat=steps)
        T = ss.layout.period_s
        beat = keep.window(keep.time_s[-1] - T, keep.time_s[-1])
        grid = np.linspace(0, T, 800, endpoint=False)
        res[n] = {site: np.interp(grid, beat.time_s - beat.time_s[0], beat.pressure(ss.layout.vessel_node[site]))
                  for site in ("asc_aorta", "r_femoral")}
        print(f"N = {n}, period/{steps}: {time.perf_counter() - t0:.0f} s, {s['beats_simulated']} beats, steady "
              f"{s['steady_state']} (change {s['max_beat_change_mmhg']:.3f} mmHg), aorta "
              f"{s['aorta_systolic_mmhg']:.1f} / {s['aorta_diastolic_mmhg']:.1f} mmHg, {s['aorta_peaks']} maxima",
              flush=True)
    for a, b in zip(counts, counts[1:]):
        d = {k: float(np.max(np.abs(res[a][k] - res[b][k]))) for k in res[a]}
        print(f"N = {a} against {b}: aorta {d['asc_aorta']:.2f} mmHg, femoral {d['r_femoral']:.2f} mmHg")
    return 0


if __name__ == "__main__":
    sys.exit(main())
