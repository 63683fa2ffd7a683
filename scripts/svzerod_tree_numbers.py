"""The numbers of docs/svzerod.md, "Import into a model": each shipped model exported (a synthetic inflow over
the model's heart period: a vessel's R, L, C and a bed's RCR do not depend on it, the womersley law's heart rate
is 1 / that period), imported into a tree folder (the inertance law by the file's hemospice.model), loaded as
the paper and the physiological variant; how far each variant's R, L, C of the imported tree are from the
file's, and the tree's geometry over the model's (uniform and tapered vessels apart).

    PYTHONPATH=. python scripts/svzerod_tree_numbers.py [--simulate]

``--simulate`` also runs the physiological model and the physiological variant of its imported tree (tens
of seconds) and prints their key numbers side by side (cardiac output, aortic pressure, carotid-femoral PWV).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from generator.formats import svzerod, svzerod_tree
from generator.model import units, variants
from generator.model.model import Model
from generator.netlist import compartments, open_tree

def config_of(model: Model) -> dict:
    period = 1.0 / model.data.parameters["heart_rate"].value
    t = np.linspace(0.0, period, 101)
    q = (100.0 + 300.0 * np.maximum(np.sin(2 * np.pi * t / period), 0.0)) * units.M3_PER_ML
    t, q = open_tree.periodic_inflow(t[:-1], q[:-1], period, 100)
    config = svzerod.to_config(open_tree.build(model, t, q, units.mmhg_to_pa(5.0)))
    config["hemospice"]["convention"] = model.convention  # as svzerod.export notes it
    return config


def totals(model: Model, name: str) -> np.ndarray:
    parts = compartments.parts(model, model.vessel(name), compartments.count(model, name))
    return np.array([sum(p.r_pa_s_per_m3 for p in parts), sum(p.l_pa_s2_per_m3 for p in parts),
                     sum(p.c_m3_per_pa for p in parts)])


def file_totals(config: dict, label: float) -> dict[str, np.ndarray]:
    """name -> R, L (formula (2)'s: the label undone), C of the file's compartments ``<name>_<k>``, SI."""
    out: dict[str, np.ndarray] = {}
    for v in config["vessels"]:
        base, _, k = v["vessel_name"].rpartition("_")
        if not k.isdigit():
            continue
        x = v["zero_d_element_values"]
        cgs = units.CGS_PER_SI
        out[base] = out.get(base, 0) + np.array([x["R_poiseuille"] / cgs["resistance"],
                                                 x["L"] / cgs["inertance"] / label, x["C"] / cgs["compliance"]])
    return out


def geometry(model: Model, tree: Model) -> None:
    """The tree's area, length and E h over the model's, uniform and tapered vessels apart."""
    for kind, uniform in (("uniform", True), ("tapered", False)):
        names = [v for v in model.vessel_names if (model.vessel(v).properties.taper_area_ratio == 1.0) == uniform]
        if not names:
            continue
        ratio = np.array([[getattr(tree.vessel(v).properties, k) / getattr(model.vessel(v).properties, k)
                           for k in ("area_m2", "length_m")] + [
            tree.vessel(v).properties.thickness_m * tree.vessel(v).properties.modulus_pa
            / (model.vessel(v).properties.thickness_m * model.vessel(v).properties.modulus_pa)] for v in names])
        print(f"{kind} ({len(names)}): tree / model's area {ratio[:, 0].min():.6f} to {ratio[:, 0].max():.6f}, length "
              f"{ratio[:, 1].min():.6f} to {ratio[:, 1].max():.6f}, E h {ratio[:, 2].min():.6f} to {ratio[:, 2].max():.6f}"
              + ("" if uniform else " (area over the inlet's: " + ", ".join(
                  f"{v} {r[0]:.3f} (outlet {model.vessel(v).properties.taper_area_ratio:.3f}), length {r[1]:.3f}"
                  for v, r in zip(names, ratio)) + ")"))


def compare(name: str, model: Model, folder: Path, simulate: bool) -> None:
    config = config_of(model)
    label = units.convention(model.convention).henry_per_si / units.convention("consistent").henry_per_si
    tree = svzerod_tree.import_tree(config, folder)
    want = file_totals(config, label)
    paper = np.array([totals(tree, v) / want[v] - 1 for v in tree.vessel_names])
    print(f"## {name}: {len(config['vessels'])} vessels of the file, {len(tree.vessel_names)} of the tree; "
          f"inertance law {(folder / 'README.md').read_text().split('Inertance law: ', 1)[1].split(': each', 1)[0]}")
    geometry(model, tree)
    print("paper variant on the tree, worst relative R, L, C error:", " ".join(f"{x:.2e}" for x in abs(paper).max(0)))
    if not (folder / svzerod_tree.BEDS).exists():
        return
    phys = Model.of_variant(variants.PHYSIOLOGICAL, data_dir=folder)
    rel = np.array([totals(phys, v) / want[v] for v in phys.vessel_names])
    worst = np.argmin(rel[:, 1]), np.argmax(rel[:, 1])
    print("physiological variant on the tree, worst relative R, C error:", f"{abs(rel[:, 0] - 1).max():.2e}",
          f"{abs(rel[:, 2] - 1).max():.2e}; L / file's L from {rel[worst[0], 1]:.3f} ({phys.vessel_names[worst[0]]}) "
          f"to {rel[worst[1], 1]:.3f} ({phys.vessel_names[worst[1]]}), worst relative L error {abs(rel[:, 1] - 1).max():.2e}")
    n_file = sum(compartments.count(model, v) for v in model.vessel_names)
    n_tree = sum(compartments.count(phys, v) for v in phys.vessel_names)
    print(f"compartments: {n_file} in the file, {n_tree} in the physiological variant of the tree")
    r1 = {o.name: o.rp for o in open_tree.build(phys, [0.0, 1.0], [0.0, 0.0], 0.0).outlets}
    file_r1 = {b["bc_name"]: b["bc_values"]["Rp"] / units.CGS_PER_SI["resistance"] for b in config["boundary_conditions"]
               if b["bc_type"] == "RCR"}
    ratio = np.array([r1[k] / file_r1[k] for k in file_r1])
    print(f"beds: R1 as the tree's deck has it / the file's Rp: {ratio.min():.3f} to {ratio.max():.3f} "
          f"(R1 + R2 and C: the file's)")
    if simulate:
        from generator.simulation.solution import simulate as run

        for label_, m in (("original", model), ("imported tree", phys)):
            s = run(m).summary
            print(f"{label_}: cardiac output {s['cardiac_output_ml_s']:.1f} ml/s, aorta {s['aorta_systolic_mmhg']:.1f} / "
                  f"{s['aorta_diastolic_mmhg']:.1f} mmHg, carotid-femoral PWV {s['pwv_cf_m_s']:.2f} m/s "
                  f"({s['pwv_cf_path_m'] * 100:.1f} cm / {s['pwv_cf_delay_s'] * 1000:.1f} ms), "
                  f"steady {s['steady_state']}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--simulate", action="store_true", help="also simulate the physiological model and its tree")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        compare("paper (Model.default())", Model.default(), Path(tmp) / "paper", args.simulate)
        compare("physiological (Model.physiological())", Model.physiological(), Path(tmp) / "physiological", args.simulate)
    return 0


if __name__ == "__main__":
    sys.exit(main())
