"""Figures (PNG): the paper's Fig. 2, 4 and 6 counterparts, the pressure path, the beds."""

from __future__ import annotations

import io
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from generator import resources  # noqa: E402
from generator.io.files import atomic_write_bytes  # noqa: E402
from generator.model import units  # noqa: E402
from generator.model.tables.targets import load_bands  # noqa: E402
from generator.results.labels import words  # noqa: E402
from generator.results.metrics import SHARE_BAND, root_vessel  # noqa: E402
from generator.results.waveforms import Waveforms  # noqa: E402

# Ascending aorta to the anterior tibial artery, right leg (Table 1 rows 1-7, 27).
PATH = ("asc_aorta", "thoracic_aorta", "abdominal_aorta_1", "abdominal_aorta_2", "r_common_iliac",
        "r_femoral", "r_ant_tibial_prox", "r_ant_tibial")
FIGURES = ("right_ventricle.png", "left_ventricle.png", "ascending_aorta.png", "pressure_path.png",
           "terminal_flows.png")
PHYSIOLOGY_FIGURES = ("aortic_root.png", "paths.png", "flow_shares.png", "pv_loop.png")  # physiological model
LEG = ("asc_aorta", "thoracic_aorta", "abdominal_aorta_2", "r_common_iliac", "r_femoral", "r_ant_tibial")
ARM = ("asc_aorta", "brachiocephalic", "r_brachial", "r_radial")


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


def outside_legend(ax, **kwargs):
    """The axes' legend beside it, right of the data (never over the curves)."""
    return ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **kwargs)


def target_bands(variant) -> dict:
    """The variant's own target bands by name (its overlay's targets file, ``data/physiological/targets.csv``);
    none for a variant without (the paper model: its figures carry the paper's levels instead)."""
    if not variant.targets:
        return {}
    return {b.name: b for b in load_bands(variant.overlay_dir(resources.DATA_DIR) / variant.targets)}


def shade_bands(ax, bands: dict, names: tuple[str, ...], vertical: bool = False, color: str = "C0") -> None:
    """The named target bands as shaded spans (horizontal: a pressure; ``vertical``: on the x axis),
    each in the legend in words with its range and unit."""
    for name in names:
        b = bands.get(name)
        if b is None:
            continue
        span = ax.axvspan if vertical else ax.axhspan
        span(b.low, b.high, color=color, alpha=0.12, lw=0, label=f"target {words(name)}: {b.low:g}-{b.high:g} {b.unit}")


def draw_pressure(w: Waveforms, node: str, title: str, paper: str | None = None, lo: float | None = None,
                  hi: float | None = None, model: str = "paper", bands: dict | None = None,
                  band_names: tuple[str, ...] = ()):
    """One pressure over the kept beats; the paper's levels as dashed lines only for the paper
    model (``paper``: its figure, ``lo``/``hi``: its printed minimum and maximum); the model's own
    target bands (``bands``, ``band_names``) shaded for the other. Returns the Figure."""
    fig, ax = plt.subplots(figsize=(7, 3.6) if not band_names else (9, 3.6))
    t = w.time_s - w.time_s[0]
    p = w.pressure(node)
    ax.plot(t, p, color="C3" if "left" in node or "aort" in node else "C0", lw=1.6, label="simulated")
    if paper is not None:
        for level in (lo, hi):
            ax.axhline(level, color="0.6", lw=0.8, ls="--")
        ax.set_title(f"{title}: {p.max():.1f} / {p.min():.1f} mmHg (paper {paper}: {hi:g} / {lo:g})")
    else:
        ax.set_title(f"{title}: {p.max():.1f} / {p.min():.1f} mmHg ({model} model)")
    if band_names and bands:
        shade_bands(ax, bands, band_names)
        outside_legend(ax, fontsize=8, title=f"{model} model's targets", title_fontsize=8)
    ax.set_xlabel("time in the last beats (s)")
    ax.set_ylabel("pressure (mmHg = V)")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


ROOT_BANDS = ("aortic_root_systolic_mmhg", "aortic_root_diastolic_mmhg")


def heart_figures(w: Waveforms, layout, out_dir: Path) -> list[Path]:
    """Right and left ventricle and ascending aorta: beside the paper's Fig. 2, 4 and 6 for the
    paper model; the physiological model's own, without the paper's lines, with its target bands."""
    paths = [out_dir / n for n in FIGURES[:3]]
    if layout.variant.paper_figures:
        save_figure(draw_pressure(w, "right_ventricle", "Right ventricle", "Fig. 2", 7, 29), paths[0])
        save_figure(draw_pressure(w, "left_ventricle", "Left ventricle", "Fig. 4", 11, 120), paths[1])
        save_figure(draw_pressure(w, layout.vessel_node[root_vessel(layout)], "Ascending aorta", "Fig. 6", 68, 120), paths[2])
    else:
        bands = target_bands(layout.variant)
        save_figure(draw_pressure(w, "right_ventricle", "Right ventricle", model=layout.model), paths[0])
        save_figure(draw_pressure(w, "left_ventricle", "Left ventricle", model=layout.model), paths[1])
        save_figure(draw_pressure(w, "aortic_root", "Aortic root", model=layout.model, bands=bands,
                                  band_names=ROOT_BANDS), paths[2])
    return paths


def path_distances_cm(lengths_cm: dict[str, float], path: tuple[str, ...] = PATH) -> list[float]:
    """Each path vessel's outlet, in cm from the aortic valve along the path."""
    x, dist = [], 0.0
    for v in path:
        dist += lengths_cm[v]
        x.append(dist)
    return x


def draw_path(w: Waveforms, layout, summary: dict, lengths_cm: dict[str, float], path: tuple[str, ...] = PATH):
    """The pressure from the ascending aorta to the tibial artery (or a tree's own ``path``) over one
    beat: a small panel a vessel (the first in grey in each, for comparison), beside the systolic, mean
    and diastolic pressure along the path. Returns the Figure."""
    fig = plt.figure(figsize=(14, 5.2), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=(1.6, 1.0))
    columns = min(4, len(path))
    panels = np.atleast_1d(left.subplots(-(-len(path) // columns), columns, sharex=True, sharey=True))
    for ax in panels.flat[len(path):]:
        ax.set_visible(False)
    t = w.time_s - w.time_s[0]
    x = path_distances_cm(lengths_cm, path)
    first = w.pressure(layout.vessel_node[path[0]])
    for i, (ax, v) in enumerate(zip(panels.flat, path)):
        if i:
            ax.plot(t, first, color="0.7", lw=1.0)
        ax.plot(t, w.pressure(layout.vessel_node[v]), lw=1.4, color=plt.cm.viridis(i / max(1, len(path) - 1)))
        ax.set_title(f"{v} ({x[i]:.0f} cm)", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    left.supxlabel("time in the beat (s)", fontsize=9)
    left.supylabel("pressure (mmHg)", fontsize=9)
    where = "the ascending aorta to the tibial artery" if path == PATH else f"{path[0]} to {path[-1]}"
    left.suptitle(f"pressure from {where} (grey: {path[0]}; "
                  "in brackets: outlet distance from the aortic valve)", fontsize=9)
    a2 = right.subplots()
    vs = summary["vessels"]
    for key, style in (("systolic_mmhg", "^-"), ("mean_mmhg", "o-"), ("diastolic_mmhg", "v-")):
        a2.plot(x, [vs[v][key] for v in path], style, label=key.split("_")[0])
    a2.set_xlabel("distance from the aortic valve along the path (cm)")
    a2.set_ylabel("pressure (mmHg)")
    a2.set_title("systolic, mean and diastolic pressure along the path", fontsize=9)
    outside_legend(a2, fontsize=8)
    a2.grid(alpha=0.3)
    return fig


def path_figure(w: Waveforms, layout, summary: dict, lengths_cm: dict[str, float], out: Path,
                path: tuple[str, ...] = PATH) -> Path:
    return save_figure(draw_path(w, layout, summary, lengths_cm, path), out)


def write_figures(w: Waveforms, layout, summary: dict, ds, out_dir: Path) -> list[Path]:
    """The figure set of a results folder (FIGURES) from its kept beats ``w``: the three
    pressure figures over all of them, the path figure over the last beat, the beds."""
    paths = heart_figures(w, layout, out_dir)
    beat = w.window(w.time_s[-1] - layout.period_s, w.time_s[-1])
    lengths_cm = {v.name: v.properties.length_m * units.CM_PER_M for v in ds.vessels}
    paths.append(path_figure(beat, layout, summary, lengths_cm, out_dir / "pressure_path.png", tree_path(ds)))
    paths.append(beds_figure(summary, layout, out_dir / "terminal_flows.png"))
    if layout.variant.tree_metrics:
        paths += physiology_figures(beat, layout, summary, ds.flow_groups, out_dir, tree_path(ds, LEG),
                                    tree_path(ds, ARM))
    return paths


def _pressure_of(beat: Waveforms, layout):
    return lambda site: beat.pressure(layout.vessel_node.get(site, site))


def draw_root(beat: Waveforms, layout, summary: dict):
    """The aortic root and left ventricle over one beat, the incisura marked, the root's target bands."""
    t, p = beat.time_s - beat.time_s[0], _pressure_of(beat, layout)
    fig, ax = plt.subplots(figsize=(9, 3.6))
    ax.plot(t, p("aortic_root"), label="aortic root", color="C3")
    ax.plot(t, p("left_ventricle"), label="left ventricle", color="0.5", lw=1)
    if summary.get("incisura", {}).get("depth_mmhg") is not None:
        ax.plot([summary["incisura"]["time_s"]], [summary["incisura"]["pressure_mmhg"]], "kv", label="incisura")
    ax.set_xlabel("time in the beat (s)")
    ax.set_ylabel("pressure (mmHg)")
    shade_bands(ax, target_bands(layout.variant), ROOT_BANDS)
    ax.set_title(f"aortic root pressure and the incisura ({layout.model} model)")
    outside_legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def draw_paths(beat: Waveforms, layout, leg: tuple[str, ...] = LEG, arm: tuple[str, ...] = ARM):
    """Pressure along the leg and along the right arm over one beat (a tree of other vessels: its own
    longest ways, ``tree_path``), a legend beside each."""
    t, p = beat.time_s - beat.time_s[0], _pressure_of(beat, layout)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 4), sharey=True)
    titles = ("aorta - femoral - tibial" if leg == LEG else f"{leg[0]} - {leg[-1]}",
              "the right arm" if arm == ARM else f"{arm[0]} - {arm[-1]} (the tree's longest way, as on the left)")
    for ax, path, title in ((a1, leg, titles[0]), (a2, arm, titles[1])):
        for i, site in enumerate(path):
            ax.plot(t, p(site), color=plt.cm.viridis(i / max(1, len(path) - 1)), label=site, lw=1.3)
        ax.set_title(f"pressure along {title}")
        ax.set_xlabel("time in the beat (s)")
        outside_legend(ax, fontsize=7)
        ax.grid(alpha=0.3)
    a1.set_ylabel("pressure (mmHg)")
    fig.tight_layout()
    return fig


def draw_shares(summary: dict, groups):
    """Each flow group's share of the output beside its reference share and band."""

    fig, ax = plt.subplots(figsize=(9, 4))
    x = np.arange(len(groups))
    ax.bar(x - 0.2, [summary["flow_share_percent"][g.name] for g in groups], 0.4, label="simulated")
    ax.bar(x + 0.2, [g.reference_share_percent for g in groups], 0.4,
           label=f"reference share (flow_groups.csv), ±{100 * SHARE_BAND:g} %",
           yerr=[SHARE_BAND * g.reference_share_percent for g in groups], capsize=3)
    ax.set_xticks(x)
    ax.set_xticklabels([g.name for g in groups], rotation=40, ha="right", fontsize=8)
    ax.set_ylabel("share of the cardiac output (%)")
    ax.legend()
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def draw_pv_loop(beat: Waveforms, layout):
    """Both ventricles' pressure-volume loops, the end-diastolic volume target bands behind them."""
    p, bands = _pressure_of(beat, layout), target_bands(layout.variant)
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for chamber, color in (("left_ventricle", "C3"), ("right_ventricle", "C0")):
        ax.plot(beat[f"volume:{chamber}"], p(chamber), color=color, label=chamber.replace("_", " "))
    shade_bands(ax, bands, ("lv_edv_ml",), vertical=True, color="C3")
    shade_bands(ax, bands, ("rv_edv_ml",), vertical=True, color="C0")
    ax.set_xlabel("volume (ml)")
    ax.set_ylabel("pressure (mmHg)")
    ax.set_title(f"pressure-volume loops ({layout.model} model)")
    outside_legend(ax, fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def physiology_figures(beat: Waveforms, layout, summary: dict, groups, out_dir: Path,
                       leg: tuple[str, ...] = LEG, arm: tuple[str, ...] = ARM) -> list[Path]:
    """Aortic root with the incisura, pressure along the leg and the arm, flow shares against
    their references, pressure-volume loops: from one steady beat (PHYSIOLOGY_FIGURES)."""
    figures = (draw_root(beat, layout, summary), draw_paths(beat, layout, leg, arm), draw_shares(summary, groups),
               draw_pv_loop(beat, layout))
    return [save_figure(fig, out_dir / name) for fig, name in zip(figures, PHYSIOLOGY_FIGURES)]


def bed_flows(summary: dict, layout) -> tuple[dict[str, float], dict[str, tuple[str, float]]]:
    """Where the output leaves the arteries: the mean flow of each terminal vessel, and each bed that
    sits on a vessel that is not terminal (the physiological model's trunk, internal iliac, vertebral
    and thigh beds) as (that vessel, its mean flow); the paper model's arteriole blocks are all at
    terminal vessels."""
    flows, beds = summary["terminal_bed_flow_ml_s"], summary.get("bed_flow_ml_s", {})
    terminal = {v: flows[v] for v in layout.terminal_vessels if v in flows}  # in the tree's order
    others = {bed: (vessel, beds[bed]) for bed, vessel in layout.bed_attach.items()
              if vessel not in terminal and bed in beds}
    return terminal, others


def bed_lines(summary: dict, layout) -> list[str]:
    """The figure's account of the output: what the terminal vessels take, what the beds on other
    vessels take (by vessel), and what is left of the output (the parts add up to the total shown).
    What is left is a few hundredths of a ml/s: in the physiological model what the arteries'
    compliances still take up over the beat (measured: +0.026 ml/s against +0.024 left)."""
    terminal, others = bed_flows(summary, layout)
    co = summary["cardiac_output_ml_s"]
    tv, ov = sum(terminal.values()), sum(f for _, f in others.values())
    rest = f"output minus these {co - tv - ov:+.2f} ml/s ({100 * (co - tv - ov) / co:+.2f} %)"
    if not others:
        return [f"terminal vessels {tv:.1f} ml/s: every bed sits at a terminal vessel",
                f"cardiac output {co:.1f} ml/s; {rest}"]
    by_vessel: dict[str, float] = {}
    for vessel, f in others.values():
        by_vessel[vessel] = by_vessel.get(vessel, 0.0) + f
    return [f"terminal vessels {tv:.1f} ml/s + beds on vessels that are not terminal {ov:.1f} ml/s = {tv + ov:.1f} ml/s",
            f"cardiac output {co:.1f} ml/s; {rest}",
            "beds on vessels that are not terminal, by vessel (ml/s): "
            + ", ".join(f"{v} {f:.1f}" for v, f in sorted(by_vessel.items(), key=lambda kv: -kv[1]))]


def draw_beds(summary: dict, layout):
    """Mean flow into each terminal vessel, and into each bed on another vessel; the title adds them
    up against the cardiac output (``bed_lines``). Returns the Figure."""
    terminal, others = bed_flows(summary, layout)
    names = list(terminal) + [f"{bed.removesuffix('_bed')} (on {vessel})" for bed, (vessel, _) in others.items()]
    fig, ax = plt.subplots(figsize=(12 if others else 9, 5.4 if others else 4.4))
    ax.bar(range(len(terminal)), list(terminal.values()), color="C2", label="terminal vessel")
    if others:
        ax.bar(range(len(terminal), len(names)), [f for _, f in others.values()], color="C1",
               label="bed on a vessel that\nis not terminal")
        outside_legend(ax, fontsize=8)
    ax.set_xticks(range(len(names)))
    ax.set_xticklabels(names, rotation=70, ha="right", fontsize=7)
    ax.set_xlim(-0.6, len(names) - 0.4)
    ax.set_ylabel("mean flow (ml/s)")
    ax.set_title("\n".join(bed_lines(summary, layout)), fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def beds_figure(summary: dict, layout, out: Path) -> Path:
    return save_figure(draw_beds(summary, layout), out)
