"""Cost against the vessel count, measured: the "Scale: vessels" section of docs/benchmark.md.

Trees of ``SCALING_VESSELS`` vessels in all: the default tree (``data/topology.csv``) with synthetic
vessels added below ``GRAFT`` (each with its row of ``vessels.csv``), ``wide`` (a binary tree) or
``deep`` (chains as long as ``MAX_DEPTH`` allows, side by side). For each: ``hemospice generate``
in a fresh process (wall and peak resident set, median of ``repeat``), and in another the mean-flow
DC solve alone (``initial_state.dc_solve``: wall, and its peak of traced allocations). The section
is written between markers so that it is regenerable on its own
(``python scripts/benchmark.py --only scaling``); every number in it comes from that run.
"""

from __future__ import annotations

import csv
import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from generator import resources
from generator.model.tables.tree import MAX_DEPTH, MAX_VESSELS

SCALING_VESSELS = (1_000, 3_000, MAX_VESSELS)  # vessels in all, the default tree's among them
SHAPES = ("wide", "deep")
GRAFT = "r_radial"  # the vessel the synthetic ones hang from
PROBE_CALLS = 5  # DC solves timed in each probe process (their median)
BEGIN, END = "<!-- scaling: begin (python scripts/benchmark.py --only scaling) -->", "<!-- scaling: end -->"


def synthetic_tree(folder: Path, total: int, shape: str, data_dir: Path = resources.DATA_DIR) -> Path:
    """``folder`` with vessels.csv and topology.csv of ``total`` vessels (module docstring)."""
    folder.mkdir(parents=True, exist_ok=True)
    with open(data_dir / "vessels.csv", newline="") as fh:
        vessels = list(csv.DictReader(fh))
    with open(data_dir / "topology.csv", newline="") as fh:
        topology = list(csv.DictReader(fh))
    parent = {r["vessel"]: r["parent"] for r in topology}
    depth, node = 0, GRAFT
    while node:
        depth, node = depth + 1, parent[node]
    chain = MAX_DEPTH - depth  # the longest chain below the graft within the depth limit
    template = next(r for r in vessels if r["vessel"] == GRAFT)
    for k in range(total - len(topology)):
        if shape == "wide":
            up = GRAFT if k == 0 else f"x{(k - 1) // 2}"
        else:
            up = GRAFT if k % chain == 0 else f"x{k - 1}"
        vessels.append({**template, "vessel": f"x{k}", "table1_row": "", "paper_name": "", "source": "synthetic"})
        topology.append({"vessel": f"x{k}", "parent": up, "properties_of": f"x{k}", "source": "synthetic"})
    for name, rows in (("vessels.csv", vessels), ("topology.csv", topology)):
        with open(folder / name, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
            w.writeheader()
            w.writerows(rows)
    return folder


def dc_probe(folder: str) -> None:
    """Print (JSON) the mean-flow DC solve of the paper model on ``folder``'s tree: wall s of the
    solve, then its peak of traced allocations (a second, traced call) in MiB, and its unknowns."""
    import time
    import tracemalloc

    from generator.model import variants
    from generator.model.model import Model
    from generator.model.options import Experiment
    from generator.netlist import assemble, initial_state

    solve, seen = initial_state.dc_solve, {}

    def kept(*args, **kwargs):
        seen.update(args=args, kwargs=kwargs)
        return solve(*args, **kwargs)

    initial_state.dc_solve = kept
    model = Model.of_variant(variants.PAPER, resources.DATA_DIR, vessels=Path(folder) / "vessels.csv",
                             topology=Path(folder) / "topology.csv")
    assemble.build(model, Experiment(1), start={})
    walls = []
    for _ in range(PROBE_CALLS):  # again, its imports done
        start = time.perf_counter()
        solve(*seen["args"], **seen["kwargs"])
        walls.append(time.perf_counter() - start)
    seen["wall_s"] = statistics.median(walls)
    tracemalloc.start()
    solve(*seen["args"], **seen["kwargs"])
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    print(json.dumps({"dc_s": seen["wall_s"], "dc_traced_mib": peak / 2 ** 20, "nodes": len(seen["args"][0])}))


def measure(repeat: int = 3, totals: tuple[int, ...] = SCALING_VESSELS) -> list[dict]:
    """One row per shape and vessel count: generate (median wall, largest peak RSS) and the DC solve."""
    from generator.reports.benchmark import _cli, run_measured

    rows = []
    for shape in SHAPES:
        for total in totals:
            with tempfile.TemporaryDirectory(prefix="hemospice-scaling-") as tmp:
                tree = synthetic_tree(Path(tmp) / "tree", total, shape)
                runs = [run_measured(_cli("generate", "--vessels", str(tree / "vessels.csv"), "--topology",
                                          str(tree / "topology.csv"), "--beats", "1", "-o", f"{tmp}/deck.cir"),
                                     Path(tmp)) for _ in range(repeat)]
                if any(code != 0 for _, _, code in runs):
                    raise RuntimeError(f"generate on a {shape} tree of {total} vessels failed")
                probes = [json.loads(subprocess.run(
                    [sys.executable, "-c", f"from generator.reports.scaling import dc_probe; dc_probe({str(tree)!r})"],
                    capture_output=True, text=True, check=True).stdout) for _ in range(repeat)]
                rows.append({"shape": shape, "vessels": total, "generate_s": statistics.median(r[0] for r in runs),
                             "generate_mib": max(r[1] for r in runs),
                             "dc_s": statistics.median(p["dc_s"] for p in probes),
                             "dc_traced_mib": max(p["dc_traced_mib"] for p in probes), "nodes": probes[0]["nodes"]})
    return rows


def section(rows: list[dict], repeat: int) -> str:
    """The section's text, between its markers."""
    import numpy as np

    lines = [BEGIN, "## Scale: vessels", "",
             f"Trees of {', '.join(str(n) for n in dict.fromkeys(r['vessels'] for r in rows))} vessels in all (the limit, `MAX_VESSELS`, is "
             f"{MAX_VESSELS}): the default tree with synthetic vessels below `{GRAFT}`, wide (a binary tree) or deep "
             f"(chains as long as `MAX_DEPTH` = {MAX_DEPTH} allows). `hemospice generate` in a fresh process (median "
             f"wall of {repeat}, largest peak resident set); the mean-flow DC solve (`initial_state.dc_solve`) in "
             f"another (called {PROBE_CALLS} times more after the build, its imports done: median wall; peak of its traced allocations, numpy's arrays and Python's objects). "
             "Written by its own run (`python scripts/benchmark.py --only scaling`).", "",
             "| tree | vessels | DC nodes | generate (s) | generate (MiB) | DC solve (s) | DC solve traced (MiB) |",
             "|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['shape']} | {r['vessels']} | {r['nodes']} | {r['generate_s']:.2f} | {r['generate_mib']:.0f} "
                     f"| {r['dc_s']:.3f} | {r['dc_traced_mib']:.1f} |")
    fits = []
    for shape in SHAPES:
        sub = [r for r in rows if r["shape"] == shape]
        if len(sub) > 1:
            x = np.log([r["vessels"] for r in sub])
            fits.append(f"{shape}: generate {np.polyfit(x, np.log([r['generate_s'] for r in sub]), 1)[0]:.2f}, "
                        f"DC solve {np.polyfit(x, np.log([r['dc_s'] for r in sub]), 1)[0]:.2f}, "
                        f"DC memory {np.polyfit(x, np.log([r['dc_traced_mib'] for r in sub]), 1)[0]:.2f}")
    lines += ["", "Fitted exponents against the vessel count (1 is linear): " + "; ".join(fits) + ".", "",
              "The DC solve is nodal analysis on the nodes that the 0 V branches (inductors, flow meters) join, "
              "its symmetric positive definite matrix factored in a minimum-degree order (little fill-in on a tree); "
              "modified nodal analysis of the same network made SuperLU pivot off its zero diagonal and fill its "
              "factors with the square of the vessel count.", END]
    return "\n".join(lines)


def rewrite(text: str, new_section: str) -> str:
    """``text`` with the section between the markers replaced (appended where there is none)."""
    if BEGIN in text and END in text:
        head, rest = text.split(BEGIN, 1)
        return head + new_section + rest.split(END, 1)[1]
    return text.rstrip("\n") + "\n\n" + new_section + "\n"
