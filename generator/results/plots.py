"""Figures (PNG): the paper's Fig. 2, 4 and 6 counterparts, the pressure path, the beds."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from generator.io.files import atomic_write_bytes  # noqa: E402
from generator.model import units  # noqa: E402
from generator.results.metrics import SHARE_BAND, root_vessel  # noqa: E402
from generator.results.waveforms import Waveforms  # noqa: E402

# Ascending aorta to the anterior tibial artery, right leg (Table 1 rows 1-7, 27).
PATH = ("asc_aorta", "thoracic_aorta", "abdominal_aorta_1", "abdominal_aorta_2", "r_common_iliac",
        "r_femoral", "r_ant_tibial_prox", "r_ant_tibial")
LEG_PATH = ("asc_aorta", "thoracic_aorta", "abdominal_aorta_2", "r_common_iliac", "r_femoral", "r_ant_tibial")
ARM_PATH = ("asc_aorta", "brachiocephalic", "r_brachial", "r_radial")
FIGURES = ("right_ventricle.png", "left_ventricle.png", "ascending_aorta.png", "pressure_path.png",
           "terminal_flows.png")
PHYSIOLOGY_FIGURES = ("aortic_root.png", "paths.png", "flow_shares.png", "pv_loop.png")  # physiological model



def png_bytes(fig, dpi: int = 110) -> bytes:
    """The figure as PNG without metadata that changes between runs; the figure is closed."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()


def save_figure(fig, path: Path) -> Path:
    """``png_bytes`` written atomically to ``path``; returns the path."""
    atomic_write_bytes(path, png_bytes(fig))
    return path


def _pressure_figure(w: Waveforms, node: str, title: str, paper: str | None, lo: float | None, hi: float | None,
                     path: Path, model: str = "paper") -> None:
    """One pressure over the kept beats; the paper's levels as dashed lines only for the paper
    model (``paper``: its figure, ``lo``/``hi``: its printed minimum and maximum)."""
    fig, ax = plt.subplots(figsize=(7, 3.6))
    t = w.time_s - w.time_s[0]
    p = w.pressure(node)
    ax.plot(t, p, color="C3" if "left" in node or "aort" in node else "C0", lw=1.6)
    if paper is not None:
        for level in (lo, hi):
            ax.axhline(level, color="0.6", lw=0.8, ls="--")
        ax.set_title(f"{title}: {p.max():.1f} / {p.min():.1f} mmHg (paper {paper}: {hi:g} / {lo:g})")
    else:
        ax.set_title(f"{title}: {p.max():.1f} / {p.min():.1f} mmHg ({model} model)")
    ax.set_xlabel("time in the last beats (s)")
    ax.set_ylabel("pressure (mmHg = V)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, path)


def tree_path(ds, path: tuple[str, ...] = PATH) -> tuple[str, ...]:
    """``path`` where the tree has all its vessels, else the tree's longest way from the root to a terminal
    vessel (a tree of other vessels, docs/trees.md)."""
    names = {v.name for v in ds.vessels}
    if all(v in names for v in path):
        return path
    length = {v.name: v.properties.length_m for v in ds.vessels}
    by_name = {v.name: v for v in ds.vessels}

    def way(name: str) -> list[str]:
        out = [name]
        while by_name[out[-1]].parent is not None:
            out.append(by_name[out[-1]].parent)
        return out[::-1]
    ends = [way(t) for t in ds.terminal_vessels()]
    return tuple(max(ends, key=lambda w: (sum(length[v] for v in w), w)))


def heart_figures(w: Waveforms, layout, out_dir: Path) -> list[Path]:
    """Right and left ventricle and ascending aorta: beside the paper's Fig. 2, 4 and 6 for the
    paper model; the physiological model's own, without the paper's lines."""
    paths = [out_dir / n for n in FIGURES[:3]]
    if layout.variant.paper_figures:
        _pressure_figure(w, "right_ventricle", "Right ventricle", "Fig. 2", 7, 29, paths[0])
        _pressure_figure(w, "left_ventricle", "Left ventricle", "Fig. 4", 11, 120, paths[1])
        _pressure_figure(w, layout.vessel_node[root_vessel(layout)], "Ascending aorta", "Fig. 6", 68, 120, paths[2])
    else:
        _pressure_figure(w, "right_ventricle", "Right ventricle", None, None, None, paths[0], layout.model)
        _pressure_figure(w, "left_ventricle", "Left ventricle", None, None, None, paths[1], layout.model)
        _pressure_figure(w, "aortic_root", "Aortic root", None, None, None, paths[2], layout.model)
    return paths


def path_figure(w: Waveforms, layout, summary: dict, lengths_cm: dict[str, float], out: Path,
                path: tuple[str, ...] = PATH) -> Path:
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4))
    t = w.time_s - w.time_s[0]
    for i, v in enumerate(path):
        a1.plot(t, w.pressure(layout.vessel_node[v]), lw=1.2, color=plt.cm.viridis(i / max(1, len(path) - 1)), label=v)
    a1.set_xlabel("time (s)")
    a1.set_ylabel("pressure (mmHg)")
    a1.set_title("pressure from the ascending aorta to the tibial artery" if path == PATH
                 else f"pressure from {path[0]} to {path[-1]}")
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3)
    x, dist = [], 0.0
    for v in path:
        dist += lengths_cm[v]
        x.append(dist)
    vs = summary["vessels"]
    for key, style in (("systolic_mmhg", "^-"), ("mean_mmhg", "o-"), ("diastolic_mmhg", "v-")):
        a2.plot(x, [vs[v][key] for v in path], style, label=key.split("_")[0])
    a2.set_xlabel("distance from the aortic valve along the path (cm)")
    a2.set_ylabel("pressure (mmHg)")
    a2.set_title("systolic, mean and diastolic pressure along the path")
    a2.legend()
    a2.grid(alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out)
    return out


def write_figures(w: Waveforms, layout, summary: dict, ds, out_dir: Path) -> list[Path]:
    """The figure set of a results folder (FIGURES) from its kept beats ``w``: the three
    pressure figures over all of them, the path figure over the last beat, the beds."""
    paths = heart_figures(w, layout, out_dir)
    beat = w.window(w.time_s[-1] - layout.period_s, w.time_s[-1])
    lengths_cm = {v.name: v.properties.length_m * units.CM_PER_M for v in ds.vessels}
    paths.append(path_figure(beat, layout, summary, lengths_cm, out_dir / "pressure_path.png", tree_path(ds)))
    paths.append(beds_figure(summary, out_dir / "terminal_flows.png"))
    if layout.variant.tree_metrics:
        paths += physiology_figures(beat, layout, summary, ds.flow_groups, out_dir, tree_path(ds, LEG_PATH),
                                    tree_path(ds, ARM_PATH))
    return paths


def physiology_figures(beat: Waveforms, layout, summary: dict, groups, out_dir: Path,
                       leg: tuple[str, ...] = (), arm: tuple[str, ...] = ()) -> list[Path]:
    """Aortic root with the incisura, pressure along the leg and the arm, flow shares against
    their references, pressure-volume loops: from one steady beat."""
    import numpy as np

    t = beat.time_s - beat.time_s[0]

    def p(site: str):
        return beat.pressure(layout.vessel_node.get(site, site))

    out = []
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.plot(t, p("aortic_root"), label="aortic root", color="C3")
    ax.plot(t, p("left_ventricle"), label="left ventricle", color="0.5", lw=1)
    if summary.get("incisura", {}).get("depth_mmhg") is not None:
        ax.plot([summary["incisura"]["time_s"]], [summary["incisura"]["pressure_mmhg"]], "kv", label="incisura")
    ax.set_xlabel("time in the beat (s)")
    ax.set_ylabel("pressure (mmHg)")
    ax.set_title("aortic root pressure and the incisura")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out.append(save_figure(fig, out_dir / PHYSIOLOGY_FIGURES[0]))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, path, title in ((a1, leg or LEG_PATH, "aorta - femoral - tibial" if (leg or LEG_PATH) == LEG_PATH else
                             f"{leg[0]} - {leg[-1]}"),
                            (a2, arm or ARM_PATH, "the right arm" if (arm or ARM_PATH) == ARM_PATH else
                             f"{arm[0]} - {arm[-1]} (the tree's longest way, as on the left)")):
        for i, site in enumerate(path):
            ax.plot(t, p(site), color=plt.cm.viridis(i / max(1, len(path) - 1)), label=site, lw=1.3)
        ax.set_title(f"pressure along {title}")
        ax.set_xlabel("time in the beat (s)")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    a1.set_ylabel("pressure (mmHg)")
    fig.tight_layout()
    out.append(save_figure(fig, out_dir / PHYSIOLOGY_FIGURES[1]))
    fig, ax = plt.subplots(figsize=(9, 4))
    x = np.arange(len(groups))
    ax.bar(x - 0.2, [summary["flow_share_percent"][g.name] for g in groups], 0.4, label="simulated")
    ax.bar(x + 0.2, [g.reference_share_percent for g in groups], 0.4, label="reference",
           yerr=[SHARE_BAND * g.reference_share_percent for g in groups], capsize=3)
    ax.set_xticks(x)
    ax.set_xticklabels([g.name for g in groups], rotation=40, ha="right", fontsize=8)
    ax.set_ylabel("share of the cardiac output (%)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    out.append(save_figure(fig, out_dir / PHYSIOLOGY_FIGURES[2]))
    fig, ax = plt.subplots(figsize=(5, 4.5))
    for chamber, color in (("left_ventricle", "C3"), ("right_ventricle", "C0")):
        ax.plot(beat[f"volume:{chamber}"], p(chamber), color=color, label=chamber)
    ax.set_xlabel("volume (ml)")
    ax.set_ylabel("pressure (mmHg)")
    ax.set_title("pressure-volume loops")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    out.append(save_figure(fig, out_dir / PHYSIOLOGY_FIGURES[3]))
    return out


def beds_figure(summary: dict, out: Path) -> Path:
    beds = summary["terminal_bed_flow_ml_s"]
    names = list(beds)
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.bar(range(len(names)), [beds[n] for n in names], color="C2")
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=70, ha="right", fontsize=8)
    ax.set_ylabel("mean flow (ml/s)")
    ax.set_title(f"mean flow into each terminal bed (total {sum(beds.values()):.1f} ml/s)")
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_figure(fig, out)
    return out
