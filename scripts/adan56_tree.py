"""Convert openBF's ADAN56 network into a hemospice tree folder (docs/trees.md).

Source: the INSIGNEO/openBF repository (https://github.com/INSIGNEO/openBF), file
``models/boileau2015/adan56/adan56.yaml``, as stored at commit 45e5e38cd0b178bbe5a617fa6c2aa4d671796081
(Boileau et al. 2015, Int J Numer Method Biomed Eng 31:e02732, the 56-artery ADAN network of Blanco et al.,
in 77 segments). openBF is licensed under the Apache License 2.0 (its LICENSE: "Copyright 2023 INSIGNEO
Institute for in silico Medicine"). Only the numbers of that file are used: no code or prose of openBF is
copied, and this script does not download anything; give it the file:

    python scripts/adan56_tree.py adan56.yaml data/trees/adan56

What it writes (every row with a ``source`` column naming the file, the segment and the field):
    vessels.csv               one row a segment: the radius at the middle of the segment, (Rp + Rd) / 2; the
                              length L; Young's modulus E; the wall thickness of openBF's default for a file
                              without h0, h = r (a exp(b r) + c exp(d r)), a = 0.2802, b = -505.3 /m, c = 0.1324,
                              d = -11.14 /m (the empirical fit openBF applies, after Avolio 1980), at that radius;
                              the area is derived by hemospice (A = pi r^2)
    (names: openBF's labels in lower case, as hemospice's names are)
    topology.csv              the tree from the node numbers (a segment's parent ends where it starts: tn = sn);
                              the root is the segment that starts at node 1 (aortic_arch_I)
    blood.csv                 rho and mu of the file
    physiological/beds.csv    the three-element Windkessel of every outlet (R1, R2, Cc; SI -> Pa s/ml, ml/Pa)
    physiological/geometry.csv the taper of every segment: inlet and outlet area from Rp and Rd, its length
    physiological/model.csv   the shipped data/physiological/model.csv with bed_resistance_scale and
                              bed_compliance_scale 1 (those were calibrated for Table 1's beds): the outlets
                              as the file gives them
Not converted (no place for them in this model; docs/trees.md): Pext (openBF's reference pressure), the mesh
(M), gamma_profile, the inlet flow file (hemospice's own heart drives the tree).
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from pathlib import Path

import yaml

REPOSITORY = "INSIGNEO/openBF"
PATH = "models/boileau2015/adan56/adan56.yaml"
COMMIT = "45e5e38cd0b178bbe5a617fa6c2aa4d671796081"
SOURCE = f"{REPOSITORY} {PATH} (commit {COMMIT[:7]}, Apache-2.0)"
# openBF's wall thickness for a vessel without h0: h = r (a exp(b r) + c exp(d r)), r in m
THICKNESS_FIT = (0.2802, -505.3, 0.1324, -11.14)


def thickness_m(radius_m: float) -> float:
    a, b, c, d = THICKNESS_FIT
    return radius_m * (a * math.exp(b * radius_m) + c * math.exp(d * radius_m))


def _write(path: Path, header: list[str], rows: list[list]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def _g(x: float) -> str:
    return f"{x:.10g}"


def convert(network: dict, out: Path) -> dict[str, int]:
    """The tree folder of an openBF network (the parsed YAML); returns the counts written."""
    segments = network["network"]
    by_end = {s["tn"]: s["label"].lower() for s in segments}  # hemospice's names are lower case
    if len(by_end) != len(segments):
        raise SystemExit("two segments end at one node: not a tree")
    vessels, topology, beds, geometry = [], [], [], []
    for s in segments:
        name, rp, rd, length = s["label"].lower(), float(s["Rp"]), float(s["Rd"]), float(s["L"])
        r = (rp + rd) / 2
        where = f"{SOURCE}, segment {s['label']}"
        vessels.append([name, _g(length * 100), _g(thickness_m(r) * 100), _g(r * 100), _g(float(s["E"]) / 1e6),
                        f"{where}: L, E, the mean of Rp and Rd; thickness by openBF's default fit at that radius"])
        parent = by_end.get(s["sn"], "")
        topology.append([name, parent, f"{where}: sn {s['sn']}, tn {s['tn']}" + ("" if parent else " (the root)")])
        geometry.append([name, _g(length * 100), _g(math.pi * rp ** 2 * 1e4), _g(math.pi * rd ** 2 * 1e4),
                         f"{where}: L, pi Rp^2, pi Rd^2"])
        if s.get("outlet") == "wk3":
            beds.append([f"{name}_bed", name, "", _g(float(s["R1"]) * 1e-6), _g(float(s["R2"]) * 1e-6),
                         _g(float(s["Cc"]) * 1e6), f"{where}: R1, R2 (Pa s/m3 x 1e-6), Cc (m3/Pa x 1e6)"])
    _write(out / "vessels.csv", ["vessel", "length_cm", "thickness_cm", "radius_cm", "youngs_modulus_mpa", "source"],
           vessels)
    _write(out / "topology.csv", ["vessel", "parent", "source"], topology)
    blood = network["blood"]
    _write(out / "blood.csv", ["parameter", "value", "unit", "source"],
           [["density", _g(float(blood["rho"])), "kg/m3", f"{SOURCE}: blood rho"],
            ["viscosity", _g(float(blood["mu"])), "Pa s", f"{SOURCE}: blood mu"]])
    _write(out / "physiological" / "beds.csv",
           ["bed", "attach_to", "attach_fraction", "r1_pa_s_per_ml", "r2_pa_s_per_ml", "c_ml_per_pa", "source"], beds)
    _write(out / "physiological" / "geometry.csv", ["vessel", "length_cm", "area_in_cm2", "area_out_cm2", "source"],
           geometry)
    return {"vessels": len(vessels), "beds": len(beds)}


SHIPPED_MODEL = Path(__file__).resolve().parents[1] / "data" / "physiological" / "model.csv"
UNSCALED = ("bed_resistance_scale", "bed_compliance_scale")


def unscaled_model_csv(out: Path) -> None:
    """The physiological model's parameters with the bed scales 1 (ADAN56's Windkessels as the file gives them)."""
    with open(SHIPPED_MODEL, newline="") as f:
        rows = list(csv.reader(f))
    for r in rows[1:]:
        if r[0] in UNSCALED:
            r[1], r[3] = "1", (f"1: ADAN56's outlet Windkessels as {SOURCE} gives them (data/physiological/model.csv "
                               "calibrates this scale for Table 1's beds)")
    _write(out / "physiological" / "model.csv", rows[0], rows[1:])


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("yaml", type=Path, help=f"openBF's {PATH} (commit {COMMIT[:7]})")
    p.add_argument("out", type=Path, help="the tree folder to write (e.g. data/trees/adan56)")
    args = p.parse_args(argv)
    counts = convert(yaml.safe_load(args.yaml.read_text()), args.out)
    unscaled_model_csv(args.out)
    print(f"{args.out}: {counts['vessels']} vessels, {counts['beds']} outlet Windkessels")
    return 0


if __name__ == "__main__":
    sys.exit(main())
