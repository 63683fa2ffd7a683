"""The physiological model against physiology: docs/physiology.md and its figures.

The targets, flow shares and artery flows it shows, and how a summary is read against them, are
``generator.studies.physiological_targets`` (the calibration fits the same).

    hemospice physiology        (make physiology: docs/physiology.md and its figures)
"""

from __future__ import annotations

from pathlib import Path

from generator.io.files import atomic_write_text
from generator.model import units
from generator.studies.physiological_targets import (  # noqa: F401 (the targets, read here and by the fit)
    ARTERY_FLOW_COLUMNS, ARTERY_FLOW_FILE, FLAT_BAND_HZ, FLOW_BAND, ROOT_SITE, SHARE_BAND, TARGET_COLUMNS,
    TARGETS_FILE, VALUES, ArteryFlow, Band, artery_flow_rows, impedance_band, load_artery_flows, load_targets,
    rows, share_rows, value,
)

FIGURE_FOLDER = "physiology"  # beside the report: docs/physiology.md -> docs/physiology/


TITLE = "# The physiological model against physiology"  # the first line of what it writes (the command line writes over a file only with it)


def _fmt(x: float | None) -> str:
    return "-" if x is None else f"{x:.4g}"


# references along the tree beside which the report shows the model's pressures: site -> (text, source)
TREE_LABELS = {"ascending_aorta": "ascending aorta (root)", "common_carotid": "common carotid (bifurcation)",
               "brachial": "brachial (elbow)", "radial": "radial (wrist)", "abdominal_aorta": "abdominal aorta (bifurcation)",
               "common_femoral": "common femoral (groin)", "popliteal": "popliteal (knee)",
               "posterior_tibial": "posterior tibial (ankle)", "anterior_tibial": "anterior tibial (ankle)"}
TREE_REFERENCES = {
    "ascending_aorta": ("115-125 / 65-75, mean 85-95 (targets); ACCT 20-29 y men 105 +- 8 systolic, PP 30 +- 6",
                               "targets.csv; McEniery et al. 2005 Table 1 (non-invasive), as transcribed in pwdb export_pwdb.m"),
    "brachial": ("systolic root + 5 to + 20; ACCT 20-29 y men 124 +- 10 / 75 +- 10, mean 89 +- 8",
                         "targets.csv; McEniery et al. 2005 (cuff), as transcribed in pwdb"),
    "radial": ("mean at least root - 5; intra-arterial: pulse 146 % and mean 94 % of the central",
                       "targets.csv; Kroeker & Wood 1955 (abstract)"),
    "common_femoral": ("systolic at most root + 25", "targets.csv (issue 19)"),
    "posterior_tibial": ("ankle / brachial systolic 1.00-1.40; mean at least root - 8",
                                 "AHA 2012 via Watanabe et al. 2015 (second-hand); targets.csv"),
    "anterior_tibial": ("as the posterior tibial", "as above"),
}


def womersley_rows(model) -> list[tuple[str, float, float, float]]:
    """(vessel, mean radius cm, Womersley number at the heart rate, L_eff / (rho l / A)) of every vessel
    row of the model (the mirrored left rows share their right twin's)."""
    import math

    from generator.model import physics

    ds = model.data
    omega = 2 * math.pi * ds.parameters["heart_rate"].value
    out, seen = [], set()
    for v in ds.vessels:
        p = v.properties
        if p.vessel in seen:
            continue
        seen.add(p.vessel)
        r_mean = p.radius_m * (1 + p.taper_area_ratio ** 0.5) / 2
        alpha = physics.womersley_number(r_mean, omega, ds.density_kg_m3, ds.viscosity_pa_s)
        out.append((p.vessel, r_mean * units.CM_PER_M, alpha, physics.womersley_impedance_factor(alpha).real))
    return out


WOMERSLEY_BEGIN = "<!-- begin: Womersley table, written by make physiology -->"
WOMERSLEY_END = "<!-- end: Womersley table -->"


def womersley_block(model) -> str:
    """The table of alpha and L_eff by vessel for docs/physiological-model.md."""
    hr = model.data.parameters["heart_rate"].value
    lines = [WOMERSLEY_BEGIN, "",
             f"At the model's heart rate ({hr:g} Hz; radius: the mean of inlet and outlet, blood "
             f"{model.data.density_kg_m3:g} kg/m3, {model.data.viscosity_pa_s:g} Pa s):", "",
             "| vessel row | mean radius (cm) | alpha | L_eff / (rho l / A) |", "|---|---|---|---|"]
    for name, r, alpha, k in womersley_rows(model):
        lines.append(f"| {name} | {r:.3f} | {alpha:.2f} | {k:.4f} |")
    return "\n".join(lines + ["", WOMERSLEY_END])


def with_womersley_block(text: str, model) -> str:
    """``text`` (docs/physiological-model.md) with its Womersley table replaced by a fresh one."""
    a, b = text.index(WOMERSLEY_BEGIN), text.index(WOMERSLEY_END) + len(WOMERSLEY_END)
    return text[:a] + womersley_block(model) + text[b:]


def report(sol, bands: list[Band], paper_summary: dict | None = None, variants: dict[str, dict] | None = None) -> str:
    """docs/physiology.md: every target with its band, citation and simulated value; the input
    impedance, pressures along the tree, flows at named arteries, flow shares, waves, ventricles."""
    s = sol.summary
    model = sol.model
    groups = model.data.flow_groups
    z = s["aortic_input_impedance"]
    lines = [TITLE, "",
             "Generated by `make physiology` (`python -m generator physiology`) from a fresh periodic steady state of",
             "the physiological model (`Model.physiological()`, `--model physiological`; data in `data/physiological/`,",
             "how it is built: `docs/physiological-model.md`); `tests/reports/test_physiology.py` checks that this file matches a",
             "fresh run and that every target is met.",
             f"Steady state: {s['steady_state']} after {s['beats_simulated']} beats (largest beat-to-beat change "
             f"{s['max_beat_change_mmhg']:.3f} mmHg); {len(model.data.vessels)} vessels in "
             f"{s['compartment_total']} compartments, {len(model.data.beds)} beds, period / {s['steps_per_beat']}; "
             f"inertance: {model.data.inertance}.", "",
             "## Targets", "", "Every target of `data/physiological/targets.csv`, met or not:", "",
             "| quantity | band | simulated | met | source |", "|---|---|---|---|---|"]
    for b, v, ok in rows(s, bands):
        lines.append(f"| {b.name} | {b.low:g} to {b.high:g} {b.unit} | {_fmt(v)} | {'yes' if ok else 'NO'} | {b.source} |")
    lines += _impedance_lines(z)
    lines += _tree_lines(s)
    lines += _artery_lines(s)
    lines += _share_lines(s, groups, paper_summary)
    lines += _wave_and_ventricle_lines(s, bands, groups, variants)
    return "\n".join(lines) + "\n"


def _impedance_lines(z) -> list[str]:
    lines: list[str] = []
    lines += ["", "## Aortic input impedance", "",
              "Pressure at the aortic root over the aortic valve flow, harmonic by harmonic of one steady beat "
              "(`summary.json`: `aortic_input_impedance`).",
              f"Z0 = {z['z0_mmhg_s_per_ml']:.3f} mmHg s/ml (Murgo et al. 1980: 0.853 +- 0.029 SEM); Zc (mean modulus of "
              f"harmonics {z['zc_harmonics'][0]}-{z['zc_harmonics'][1]}) = {z['zc_mmhg_s_per_ml']:.4f} mmHg s/ml (Murgo: "
              "0.035 +- 0.003 SEM; Nichols et al., normal group: 0.040); the phase first crosses zero at "
              + (f"{z['phase_zero_crossing_hz']:.2f} Hz" if z["phase_zero_crossing_hz"] is not None else "no frequency")
              + " (about 3-5 Hz in man: Li, Dynamics of the Vascular System, second-hand). Murgo's modulus and phase by "
              "harmonic were not found in a readable source (only his abstract): the figure shows his Z0 and Zc with "
              "their spread (SEM x sqrt(18)) and the measured phase's zero crossing as a band.", "",
              "| harmonic | frequency (Hz) | modulus (mmHg s/ml) | phase (deg) |", "|---|---|---|---|"]
    for k, f, m, ph in zip(z["harmonic"], z["frequency_hz"], z["modulus_mmhg_s_per_ml"], z["phase_deg"]):
        lines.append(f"| {k} | {f:.2f} | {m:.4f} | {ph:+.1f} |")
    return lines


def _tree_lines(s) -> list[str]:
    lines: list[str] = []
    lines += ["", "![input impedance](physiology/impedance.png)", "",
              "## Pressures along the tree", "",
              "Systolic / diastolic (mean) in mmHg at the sites the clinic measures, each at the outlet of the vessel "
              "named (the aortic root is the valve's outlet node). No simulated adult values of the pulse wave database, "
              "Reymond et al. 2009 or Mynard & Smolich 2015 could be read at their source (their tables and the "
              "database's files are not in the stored material); the references shown are those read, with their "
              "status.", "",
              "| site | node | simulated | reference | source |", "|---|---|---|---|---|"]
    for name, e in s["tree_pressure_mmhg"].items():
        ref, src = TREE_REFERENCES.get(name, ("-", "no adult value read at a source"))
        lines.append(f"| {TREE_LABELS.get(name, name)} | {e['site']} | {e['systolic_mmhg']:.1f} / {e['diastolic_mmhg']:.1f} "
                     f"({e['mean_mmhg']:.1f}) | {ref} | {src} |")
    return lines


def _artery_lines(s) -> list[str]:
    lines: list[str] = []
    lines += ["", f"Ankle-brachial index {s['ankle_brachial_index']:.2f} (the higher tibial over the higher brachial "
              "systolic).", "", "![pressures along the tree](physiology/tree_pressures.png)", "",
              "## Flows at named arteries", "",
              f"Measured resting flows (`data/physiological/artery_flows.csv`) against the simulated; a mean passes "
              f"within {FLOW_BAND:.0%} of the measured one, and an artery whose measured flow stays forward must not "
              "reverse.", "",
              "| artery | vessels | simulated mean (min, max) ml/s | measured mean ml/s | within 30 % | forward | source |",
              "|---|---|---|---|---|---|---|"]
    for r, sim, within, forward in artery_flow_rows(s, load_artery_flows()):
        spread = f" +- {r.spread_ml_s:g} ({r.spread})" if r.spread_ml_s is not None else ""
        if sim is None:
            lines.append(f"| {r.artery} | - | not in this tree | {r.mean_ml_s:g}{spread} | - | - | {r.source} |")
            continue
        fwd = ("yes" if forward else "NO") if r.stays_forward else "(not measured)"
        lines.append(f"| {r.artery} | {' '.join(sim['vessels'])} | {sim['mean_ml_s']:.2f} ({sim['min_ml_s']:.2f}, "
                     f"{sim['max_ml_s']:.1f}) | {r.mean_ml_s:g}{spread} | {'yes' if within else 'NO'} | {fwd} | {r.source} |")
    return lines


def _share_lines(s, groups, paper_summary) -> list[str]:
    lines: list[str] = []
    lines += ["", "## Flow into the beds, as shares of the output", "",
              f"Reference shares: `data/physiological/flow_groups.csv`; a group passes within {SHARE_BAND:.0%} (relative) "
              "of it. The trunk beds (`trunk_1_bed` ... along the thoracic aorta) have no reference: they take what "
              f"the others leave ({sum(v for k, v in s['bed_flow_share_percent'].items() if k.startswith('trunk')):.1f} "
              "% here).", "",
              "| group | beds | simulated (%) | reference (%) | band (%) | met | reference source |",
              "|---|---|---|---|---|---|---|"]
    members = {g.name: g for g in groups}
    for name, sim, ref, ok in share_rows(s, groups):
        g = members[name]
        lines.append(f"| {name} | {' '.join(g.members)} | {sim:.2f} | {ref:g} | {ref * (1 - SHARE_BAND):.2f} to "
                     f"{ref * (1 + SHARE_BAND):.2f} | {'yes' if ok else 'NO'} | {g.source} |")
    if paper_summary is not None:
        lines += ["", "The paper model, for comparison (one arteriole node for all 21 terminal vessels; its own groups, "
                  "data/flow_groups.csv): " + ", ".join(f"{n} {v:.1f} %" for n, v in
                                                       paper_summary["flow_share_percent"].items()) + "."]
    return lines


def _wave_and_ventricle_lines(s, bands, groups, variants) -> list[str]:
    lines: list[str] = []
    amp = s["amplification_mmhg"]
    lines += ["", "## Waves", "",
              f"Carotid-femoral pulse wave velocity {_fmt(s['pwv_cf_m_s'])} m/s: foot-to-foot delay "
              f"{s['pwv_cf_delay_s'] * units.MS_PER_S:.1f} ms between the outlets of {s['pwv_cf_sites'][0]} and "
              f"{s['pwv_cf_sites'][1]}, path {s['pwv_cf_path_m'] * units.CM_PER_M:.1f} cm (the difference of their distances from "
              "the aortic valve along the tree). Regional, foot to foot (intersecting tangents):", "",
              "| region | from | to | path (cm) | delay (ms) | PWV (m/s) |", "|---|---|---|---|---|---|"]
    for region, r in s["regional_pwv"].items():
        delay = "-" if r["delay_s"] is None else f"{r['delay_s'] * units.MS_PER_S:.1f}"
        lines.append(f"| {region} | {r['from']} | {r['to']} | {r['path_m'] * units.CM_PER_M:.1f} | {delay} | {_fmt(r['pwv_m_s'])} |")
    lines += ["", "Systolic amplification from the ascending aorta's outlet: " + "; ".join(
                  f"{k} ({a['site']}) {a['systolic_mmhg']:+.1f} mmHg systolic, {a['mean_mmhg']:+.1f} mmHg mean"
                  for k, a in amp.items()) + ".",
              f"Local maxima of the aortic root pressure in one beat: {s['aortic_root_peaks']}; incisura "
              + (f"{s['incisura']['depth_mmhg']:.2f} mmHg deep at {s['incisura']['time_s'] * units.MS_PER_S:.0f} ms."
                 if s["incisura"]["depth_mmhg"] is not None else "none."), "",
              "![aortic root](physiology/aortic_root.png)", "", "![pressure along the paths](physiology/paths.png)", "",
              "![flow shares](physiology/flow_shares.png)", "", "![PV loop](physiology/pv_loop.png)", "",
              "## The ventricles", "",
              f"LV: EDV {_fmt(s['lv_edv_ml'])} ml, ESV {_fmt(s['lv_esv_ml'])} ml, EF {_fmt(s['lv_ejection_fraction'])}, "
              f"stroke volume {s['stroke_volume_ml']:.1f} ml, peak aortic flow {s['peak_aortic_flow_ml_s']:.0f} ml/s, "
              f"ejection time {s['ejection_time_s'] * units.MS_PER_S:.0f} ms. RV: EDV {_fmt(s['rv_edv_ml'])} ml, ESV "
              f"{_fmt(s['rv_esv_ml'])} ml, EF {_fmt(value(s, 'rv_ejection_fraction'))}; RV {s['rv_max_mmhg']:.1f} / "
              f"{s['rv_min_mmhg']:.1f} mmHg.", ""]
    if variants:
        lines += choice_lines(variants)
    missed = [b.name for b, v, ok in rows(s, bands) if not ok] + [n for n, _, _, ok in share_rows(s, groups) if not ok]
    missed += [f"{r.artery} flow" for r, sim, within, forward in artery_flow_rows(s, load_artery_flows())
               if sim is not None and not forward]
    lines += ["## Not reached", "", ("Every target above is within its band." if not missed else
              "Outside their bands: " + ", ".join(missed) + ".")]
    return lines


EARLIER_WALL_TAU_S = 0.015  # the earlier model's one Kelvin-Voigt relaxation time on every capacitor


def choice_variants(model) -> dict[str, object]:
    """The model with one of its choices undone each: Poiseuille's resistance at every frequency (no
    ladder); formula (2)'s inertance as well (the moduli stay those the wave speeds gave with
    Womersley's inertance, so the circuit's wave speed falls with it); the earlier wall (one
    relaxation time of 15 ms on every capacitor); elastic walls."""
    import dataclasses
    import math

    ds = model.data

    def changed(**kw):
        return dataclasses.replace(model, data=dataclasses.replace(ds, **kw))

    def constant_tau(tau: float):
        # Gamma = b0 with b0 = tau 2 sqrt(pi) E h / 3: physics.kelvin_voigt_relaxation_time gives tau back
        walls = {}
        for v in ds.vessels:
            p = v.properties
            walls[v.name] = dataclasses.replace(ds.walls[v.name], wall_class=f"constant {tau * units.MS_PER_S:g} ms",
                                                gamma_b0_kg_s=tau * 2 * math.sqrt(math.pi) * p.modulus_pa * p.thickness_m / 3,
                                                gamma_b1_kg_m_s=0.0)
        return walls

    return {"as built": model,
            "Poiseuille's resistance at every frequency (no viscous ladder)": changed(viscous_loss="poiseuille"),
            "formula (2)'s inertance 9 rho l / 4 A, Poiseuille's resistance": changed(viscous_loss="poiseuille",
                                                                                   inertance="formula2"),
            "the earlier wall: Kelvin-Voigt, 15 ms on every capacitor": changed(walls=constant_tau(EARLIER_WALL_TAU_S)),
            "elastic walls (no viscosity)": changed(walls={})}


CHOICE_COLUMNS = (("root systolic / diastolic", lambda s: f"{value(s, 'aortic_root_systolic_mmhg'):.1f} / "
                   f"{value(s, 'aortic_root_diastolic_mmhg'):.1f}"),
                  ("Zc", lambda s: f"{value(s, 'characteristic_impedance_mmhg_s_per_ml'):.4f}"),
                  ("max phase 5-12 Hz (deg)", lambda s: f"{value(s, 'impedance_max_abs_phase_5_12_hz_deg'):.1f}"),
                  ("modulus spread", lambda s: f"{value(s, 'impedance_modulus_spread_5_12_hz'):.2f}"),
                  ("arch / thoracic / abdominal PWV", lambda s: " / ".join(
                      _fmt(value(s, k)) for k in ("pwv_arch_m_s", "pwv_thoracic_m_s", "pwv_abdominal_m_s"))),
                  ("cf-PWV", lambda s: f"{value(s, 'pwv_cf_m_s'):.2f}"),
                  ("femoral - root systolic", lambda s: f"{value(s, 'femoral_minus_root_systolic_mmhg'):+.1f}"),
                  ("ABI", lambda s: f"{value(s, 'ankle_brachial_index'):.2f}"),
                  ("peak aortic flow", lambda s: f"{value(s, 'peak_aortic_flow_ml_s'):.0f}"))


def choice_lines(results: dict[str, dict]) -> list[str]:
    """The table of what each choice does: the summaries of ``choice_variants`` (same data otherwise)."""
    lines = ["## What each choice does", "",
             "The same model with one choice undone at a time (`physiology.choice_variants`), simulated in this run; "
             "nothing refitted. Pressures mmHg, impedance mmHg s/ml, speeds m/s, flow ml/s.", "",
             "| model | " + " | ".join(c for c, _ in CHOICE_COLUMNS) + " |", "|---|" + "---|" * len(CHOICE_COLUMNS)]
    for name, s in results.items():
        lines.append(f"| {name} | " + " | ".join(f(s) for _, f in CHOICE_COLUMNS) + " |")
    return lines + [""]


def figures(sol, out_dir: Path) -> list[Path]:
    """The report's figures: those of every physiological results set
    (``generator.results.plots.physiology_figures``), the input impedance beside Murgo's numbers
    and the pressures along the tree."""
    from generator.results import plots

    out = plots.physiology_figures(sol.beat, sol.layout, sol.summary, sol.model.data.flow_groups, out_dir)
    out.append(impedance_figure(sol.summary, out_dir / "impedance.png"))
    out.append(tree_figure(sol.summary, out_dir / "tree_pressures.png"))
    return out


# Murgo et al. 1980 (abstract): Z0 1137 +- 39, Zc 47 +- 4 dyn s cm-5 (mean +- SEM, n = 18)
MURGO = {"n": 18, "z0": (1137, 39), "zc": (47, 4)}
DYN_S_CM5_PER_MMHG_S_ML = 1333.22387415
PHASE_ZERO_BAND_HZ = (3.0, 5.0)  # Li, Dynamics of the Vascular System (second-hand)


def impedance_figure(summary: dict, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from generator.results.plots import save_figure

    z = summary["aortic_input_impedance"]
    f, m, ph = z["frequency_hz"], z["modulus_mmhg_s_per_ml"], z["phase_deg"]
    to = 1 / DYN_S_CM5_PER_MMHG_S_ML
    sd = MURGO["n"] ** 0.5
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    a1.plot([0], [z["z0_mmhg_s_per_ml"]], "o", color="C3", label="model Z0")
    a1.plot(f, m, "o-", color="C3", label="model |Z|")
    zc, e = MURGO["zc"][0] * to, MURGO["zc"][1] * sd * to
    a1.axhspan(zc - e, zc + e, color="0.85", label="Murgo 1980 Zc, mean +- SD")
    a1.axhline(zc, color="0.4", lw=0.8)
    z0, e0 = MURGO["z0"][0] * to, MURGO["z0"][1] * sd * to
    a1.errorbar([0.15], [z0], yerr=[e0], fmt="s", color="0.3", capsize=3, label="Murgo 1980 Z0, mean +- SD")
    a1.axvspan(5, 12, color="C0", alpha=0.06, label="5-12 Hz: flat within 20 %")
    a1.set_yscale("log")
    a1.set_ylabel("modulus (mmHg s/ml)")
    a1.set_title("aortic input impedance, physiological model")
    a1.legend(fontsize=7)
    a1.grid(alpha=0.3, which="both")
    a2.plot(f, ph, "o-", color="C3", label="model phase")
    a2.axhspan(-15, 15, xmin=0, xmax=1, color="C0", alpha=0.06, label="+-15 deg (5-12 Hz target)")
    a2.axvspan(*PHASE_ZERO_BAND_HZ, color="0.85", label="measured zero crossing, 3-5 Hz (Li)")
    a2.axhline(0, color="0.4", lw=0.8)
    a2.set_xlabel("frequency (Hz)")
    a2.set_ylabel("phase (deg)")
    a2.legend(fontsize=7)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out)


def tree_figure(summary: dict, out: Path) -> Path:
    import matplotlib.pyplot as plt

    from generator.results.plots import outside_legend, save_figure

    sites = list(summary["tree_pressure_mmhg"].items())
    fig, ax = plt.subplots(figsize=(11, 4))
    for i, (name, e) in enumerate(sites):
        ax.plot([i, i], [e["diastolic_mmhg"], e["systolic_mmhg"]], color="C3", lw=6, solid_capstyle="butt",
                label="simulated systolic to diastolic" if i == 0 else None)
        ax.plot([i], [e["mean_mmhg"]], "k_", ms=14, label="simulated mean" if i == 0 else None)
    root = summary["tree_pressure_mmhg"][ROOT_SITE]
    bands = {b.name: b for b in load_targets()}
    sys_b, dia_b = bands["aortic_root_systolic_mmhg"], bands["aortic_root_diastolic_mmhg"]
    ax.axhspan(sys_b.low, sys_b.high, color="C0", alpha=0.1,
               label=f"root target systolic {sys_b.low:g}-{sys_b.high:g}, diastolic {dia_b.low:g}-{dia_b.high:g} mmHg")
    ax.axhspan(dia_b.low, dia_b.high, color="C0", alpha=0.1)
    femoral = bands["femoral_minus_root_systolic_mmhg"].high
    ax.axhline(root["systolic_mmhg"] + femoral, color="C1", ls="--", lw=1,
               label=f"root systolic + {femoral:g} mmHg (femoral at most)")
    ax.set_xticks(range(len(sites)))
    ax.set_xticklabels([TREE_LABELS.get(n, n) for n, _ in sites], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("pressure (mmHg)")
    ax.set_title("pressures along the tree, physiological model")
    outside_legend(ax, fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, out)


def run(model=None):
    """The physiological model's steady state (and the paper model's, for the share comparison)."""
    from generator.model.model import Model
    from generator.simulation.solution import simulate

    return simulate(model or Model.physiological()), simulate(Model.default())


def run_variants(model) -> dict[str, dict]:
    """The summaries of ``choice_variants`` (the first, the model itself, included)."""
    from generator.simulation.solution import simulate

    return {name: simulate(m).summary for name, m in choice_variants(model).items()}


def main(output: Path, with_figures: bool = True) -> str:
    sol, paper = run()
    bands = load_targets()
    text = report(sol, bands, paper.summary, run_variants(sol.model))
    atomic_write_text(output, text)
    doc = Path(output).parent / "physiological-model.md"
    if doc.exists():
        atomic_write_text(doc, with_womersley_block(doc.read_text(), sol.model))
    if with_figures:
        figures(sol, Path(output).parent / FIGURE_FOLDER)
    return text
