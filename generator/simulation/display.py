"""How a solution, comparison or sweep shows itself: the key table the command line prints
(``key_table``), a notebook's HTML views (``solution_html``: the key numbers beside the model's
reference bands; ``comparison_html``, ``sweep_html``: their tables through pandas' ``to_html``) and the
DataFrames of ``Comparison.to_dataframe`` and ``Sweep.to_dataframe``. Every text shown as HTML is escaped."""

from __future__ import annotations

import math
from functools import lru_cache
from html import escape
from pathlib import Path

from generator import extras, resources
from generator.model import variants
from generator.model.tables.targets import load_bands, load_targets, on_table1_tree
from generator.results import metrics, target_values
from generator.simulation import plausibility


# The key numbers, one list for the notebook's view (``solution_html``) and the interactive page
# (``app.numbers``): (target name, label, unit, shown for every model). A name is a key of
# ``results.target_values.VALUES`` (how it is read from summary.json) and of the targets files; a row
# not shown for every model is shown where the model has a band for it (``reference_bands``).
KEY_NUMBERS = (
    ("aorta_systolic_mmhg", "aortic pressure, systolic", "mmHg", True),
    ("aorta_diastolic_mmhg", "aortic pressure, diastolic", "mmHg", True),
    ("aorta_mean_mmhg", "aortic pressure, mean", "mmHg", True),
    ("aortic_root_systolic_mmhg", "aortic root, systolic", "mmHg", False),
    ("aortic_root_diastolic_mmhg", "aortic root, diastolic", "mmHg", False),
    ("aortic_root_mean_mmhg", "aortic root, mean", "mmHg", False),
    ("lv_max_mmhg", "left ventricle, max", "mmHg", True),
    ("lv_min_mmhg", "left ventricle, min", "mmHg", True),
    ("rv_max_mmhg", "right ventricle, max", "mmHg", True),
    ("rv_min_mmhg", "right ventricle, min", "mmHg", True),
    ("cardiac_output_ml_s", "cardiac output", "ml/s", True),
    ("stroke_volume_ml", "stroke volume", "ml", True),
    ("heart_rate_hz", "heart rate", "Hz", True),
    ("lv_edv_ml", "LV end-diastolic volume", "ml", False),
    ("lv_ejection_fraction", "LV ejection fraction", "", False),
    ("peak_aortic_flow_ml_s", "peak aortic flow", "ml/s", False),
    ("ejection_time_s", "ejection time", "s", False),
    ("pwv_cf_m_s", "carotid-femoral PWV", "m/s", False),
    ("characteristic_impedance_mmhg_s_per_ml", "characteristic impedance Zc", "mmHg s/ml", False),
    ("input_resistance_mmhg_s_per_ml", "input resistance Z0", "mmHg s/ml", False),
    ("brachial_minus_root_systolic_mmhg", "brachial minus aortic root, systolic", "mmHg", False),
    ("ankle_brachial_index", "ankle-brachial index", "", False),
    ("right_atrium_mean_mmhg", "right atrium, mean", "mmHg", False),
    ("left_atrium_mean_mmhg", "left atrium, mean", "mmHg", False),
    ("pulmonary_artery_mean_mmhg", "pulmonary artery, mean", "mmHg", False),
)


def key_rows(variant: variants.Variant) -> list[tuple[str, str, str, tuple[float, float, str] | None]]:
    """The key numbers a model shows, in ``KEY_NUMBERS``' order: (name, label, unit, its band (low, high,
    source) or None); a row shown only beside a band is left out where the model has none for it."""
    bands = reference_bands(variant)
    return [(name, label, unit, bands.get(name)) for name, label, unit, always in KEY_NUMBERS
            if always or name in bands]


def require_pandas(what: str):
    """pandas, or ``extras.MissingExtra`` naming the pip line of the extra that installs it."""
    extras.require(["pandas"], what)
    import pandas as pd

    return pd


@lru_cache(maxsize=8)
def _bands_of_file(path: Path, paper: bool) -> dict[str, tuple[float, float, str]]:
    if paper:  # the paper's numbers with their tolerances (data/paper_targets.csv)
        return {t.name: (*t.band(), t.source) for t in load_targets(path)}
    return {b.name: (b.low, b.high, b.source) for b in load_bands(path)}  # the variant's own target bands


def reference_bands(variant: variants.Variant) -> dict[str, tuple[float, float, str]]:
    """summary key -> (low, high, source) of the variant's references: the paper's numbers within their
    tolerances (a variant drawn beside the paper's figures), or its target bands; {} for neither."""
    if variant.targets:
        return _bands_of_file(variant.overlay_dir(resources.DATA_DIR) / variant.targets, False)
    return _bands_of_file(resources.TARGETS_FILE, True) if variant.paper_figures else {}


# Below a key table or view of another tree (docs/trees.md): whose numbers its bands are. They were set and
# fitted on Table 1's tree (the paper's results; data/physiological/targets.csv's bands, reached with Table 1's
# beds): shown for orientation, a healthy adult's numbers beside the tree's, but no verdict on it.
OTHER_TREE_NOTE = "{what}: set on Table 1's tree, not on this one; shown as a guide, not a check (docs/trees.md)"


def _cell(value) -> str:
    if isinstance(value, bool) or value is None:
        return escape(str(value))
    return f"{value:.4g}" if isinstance(value, float) and math.isfinite(value) else escape(str(value))


def solution_html(sol) -> str:
    """The key numbers of a solution as a small HTML table: value, unit, the model's reference band
    (its source as the cell's tooltip) and whether the value lies in it; then steady state and circulation.
    A tree other than Table 1's: the bands marked as Table 1's tree's, and no verdict (``OTHER_TREE_NOTE``)."""
    s, bands = sol.summary, reference_bands(sol.model.variant)
    table1 = on_table1_tree(s)
    head = "".join(f"<th>{h}</th>" for h in ("quantity", "value", "unit", "reference" if table1 else
                                              "reference (Table 1's tree)", "in band"))
    rows = []
    for key, text, unit, band in key_rows(sol.model.variant):
        value = target_values.shown(s, key)
        if value is None:
            continue
        ref, met = ("", "")
        if band is not None:
            ref = f"<td title='{escape(band[2], quote=True)}'>{band[0]:.4g} to {band[1]:.4g}</td>"
            met = "" if not table1 else "yes" if band[0] <= value <= band[1] else "<strong>no</strong>"
        rows.append(f"<tr><td style='text-align:left'>{escape(text)}</td><td>{_cell(value)}</td><td>{escape(unit)}</td>"
                    f"{ref or '<td></td>'}<td>{met}</td></tr>")
    failed = plausibility.failures(s) if "plausibility" in s else []
    status = (f"steady state: {escape(str(s.get('steady_state')))} after {escape(str(s.get('beats_simulated')))} beats; "
              + ("circulation: <strong>NO</strong>, " + escape("; ".join(failed)) if failed else "circulation: yes"))
    return (f"<div><strong>hemospice Solution</strong> of {escape(repr(sol.model))}"
            f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(rows)}</tbody></table>"
            + ("" if table1 or not bands else f"<p>{escape(OTHER_TREE_NOTE.format(what='The references'), quote=False)}.</p>")
            + f"<p>{status}. Every number: <code>sol.metrics</code>; the waveforms: <code>sol.to_dataframe()</code>.</p></div>")


def model_title(model) -> str:
    """A figure's title for one model: its convention and changes."""
    return f"{model.convention} convention" + (f"; {'; '.join(model.changes)}" if model.changes else "")


def comparison_dataframe(rows, warnings: list[str]):
    """(quantity, unit, base, changed) rows as comparison.csv's columns, indexed by quantity (every row,
    the bed flows that hardly change too); ``attrs["warnings"]``: a run that is not steady or no circulation."""
    pd = require_pandas("Comparison.to_dataframe")
    data = [(q, unit, b, s, s - b, (s - b) / abs(b) * 100 if b else math.nan) for q, unit, b, s in rows]
    df = pd.DataFrame(data, columns=["quantity", "unit", "base", "scenario", "change", "relative_change_percent"])
    df = df.set_index("quantity")
    df.attrs["warnings"] = list(warnings)
    return df


def sweep_dataframe(rows: list[dict]):
    """A sweep's rows (sweep.csv's columns, one row per point): a failed point's missing numbers are
    NaN (in sweep.csv: empty cells), so every number column stays numeric."""
    pd = require_pandas("Sweep.to_dataframe")
    return pd.DataFrame([{k: (None if v == "" and k != "error" else v) for k, v in r.items()} for r in rows])


def _pandas_or_none():
    try:
        import pandas
    except ImportError:
        return None
    return pandas


def comparison_html(comparison) -> str | None:
    """The comparison's table through pandas' ``to_html`` (escaped), its warnings above it; None without
    pandas (a notebook then shows the one-line repr)."""
    if _pandas_or_none() is None:
        return None
    df = comparison.to_dataframe()
    warn = "".join(f"<p><strong>warning:</strong> {escape(w)}</p>" for w in comparison.warnings)
    return (f"<div><strong>hemospice Comparison</strong> {escape(comparison.title or '')}{warn}"
            f"{df.to_html(float_format=lambda v: f'{v:.4g}', na_rep='', escape=True)}</div>")


def sweep_html(sweep) -> str | None:
    """The sweep's points through pandas' ``to_html`` (escaped); None without pandas."""
    if _pandas_or_none() is None:
        return None
    return (f"<div><strong>hemospice</strong> {escape(repr(sweep))}"
            f"{sweep.to_dataframe().to_html(float_format=lambda v: f'{v:.4g}', na_rep='', escape=True, index=False)}</div>")


KEY_ROWS = (
    ("aortic pressure (mmHg)", "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "120 / 68"),
    ("left ventricle (mmHg)", "lv_max_mmhg", "lv_min_mmhg", "120 / 11"),
    ("right ventricle (mmHg)", "rv_max_mmhg", "rv_min_mmhg", "29 / 7"),
)


def key_table(summary: dict, bands: dict[str, tuple[float, float]] | None = None) -> str:
    """The short table ``make simulate`` prints: the paper model beside the paper's numbers; the
    physiological model beside its target bands (``bands``: target -> (low, high), from
    data/physiological/targets.csv; the caller loads them). On a tree other than Table 1's they are marked
    as Table 1's tree's (``OTHER_TREE_NOTE``)."""
    variant = variants.VARIANTS.get(summary.get("model"))
    if variant is not None and not variant.paper_figures:  # no paper numbers to stand beside: its target bands
        return _physiological_key_table(summary, bands or {})
    other = not on_table1_tree(summary)
    lines = [f"{'quantity':<30}{'hemospice':>18}{'paper*' if other else 'paper':>12}"]
    for label, a, b, paper in KEY_ROWS:
        lines.append(f"{label:<30}{summary[a]:>8.1f} / {summary[b]:<7.1f}{paper:>12}")
    lines.append(f"{'cardiac output (ml/s)':<30}{summary['cardiac_output_ml_s']:>12.1f}{'100':>18}")
    lines.append(f"{'stroke volume (ml)':<30}{summary['stroke_volume_ml']:>12.1f}")
    lines.append(f"{'aortic pressure two peaks':<30}{str(summary['aorta_two_peaks']):>12}{'yes':>18}")
    rf = ", ".join(f"{v} {summary['valves'][v]['regurgitant_fraction'] * 100:.2f} %" for v in metrics.VALVES)
    lines.append(f"regurgitant fractions: {rf}")
    lines.append(_steady_line(summary))
    if other:
        lines.append("* " + OTHER_TREE_NOTE.format(what="the paper's numbers"))
    return "\n".join(lines)


def _steady_line(summary: dict) -> str:
    line = (f"steady state: {summary['steady_state']} after {summary['beats_simulated']} beats in "
            f"{summary['simulator_runs']} runs (largest beat-to-beat change {summary['max_beat_change_mmhg']:.3f} mmHg)")
    if "plausibility" not in summary:  # a results set from before the checks
        return line
    failed = plausibility.failures(summary)
    checks = len(summary["plausibility"]["checks"])
    return line + ("\ncirculation: NO, " + "; ".join(failed) if failed else
                   f"\ncirculation: yes ({checks} plausibility checks, summary.json 'plausibility')")


def _physiological_key_table(s: dict, bands: dict[str, tuple[float, float]]) -> str:
    other = not on_table1_tree(s) and bool(bands)

    def band(*names: str) -> str:
        got = [bands[n] for n in names if n in bands]
        return " / ".join(f"{lo:g}-{hi:g}" for lo, hi in got) if len(got) == len(names) else "-"

    z, mp = s["aortic_input_impedance"], s["mean_pressure_mmhg"]
    rv_ef = (s["rv_edv_ml"] - s["rv_esv_ml"]) / s["rv_edv_ml"]
    rows = [("aortic root (mmHg)", f"{s['aortic_root_systolic_mmhg']:.1f} / {s['aortic_root_diastolic_mmhg']:.1f}",
             band("aortic_root_systolic_mmhg", "aortic_root_diastolic_mmhg")),
            ("aortic root mean (mmHg)", f"{s['aortic_root_mean_mmhg']:.1f}", band("aortic_root_mean_mmhg")),
            ("Zc / Z0 (mmHg s/ml)", f"{z['zc_mmhg_s_per_ml']:.3f} / {z['z0_mmhg_s_per_ml']:.3f}",
             band("characteristic_impedance_mmhg_s_per_ml", "input_resistance_mmhg_s_per_ml")),
            ("carotid-femoral PWV (m/s)", f"{s['pwv_cf_m_s']:.2f}" if s.get("pwv_cf_m_s") else "not in this tree",
             band("pwv_cf_m_s") if s.get("pwv_cf_m_s") else "-"),
            ("cardiac output (ml/s)", f"{s['cardiac_output_ml_s']:.1f}", band("cardiac_output_ml_s")),
            ("LV EDV (ml) / EF", f"{s['lv_edv_ml']:.0f} / {s['lv_ejection_fraction']:.2f}",
             band("lv_edv_ml", "lv_ejection_fraction")),
            ("RV EDV (ml) / EF", f"{s['rv_edv_ml']:.0f} / {rv_ef:.2f}", band("rv_edv_ml", "rv_ejection_fraction")),
            ("peak aortic flow (ml/s)", f"{s['peak_aortic_flow_ml_s']:.0f}", band("peak_aortic_flow_ml_s")),
            ("RA / LA / PA mean (mmHg)", f"{mp['right_atrium']:.1f} / {mp['left_atrium']:.1f} / "
             f"{mp['pulmonary_artery']:.1f}", band("right_atrium_mean_mmhg", "left_atrium_mean_mmhg",
                                                   "pulmonary_artery_mean_mmhg"))]
    lines = [f"{'quantity':<30}{'hemospice':>18}   target band{'*' if other else ''}"]
    lines += [f"{label:<30}{value:>18}   {b}" for label, value, b in rows]
    rf = ", ".join(f"{v} {s['valves'][v]['regurgitant_fraction'] * 100:.2f} %" for v in metrics.VALVES)
    lines.append(f"regurgitant fractions: {rf}")
    if s["flow_share_percent"]:  # a tree of other vessels has no flow groups (docs/trees.md): no empty line
        lines.append("output to: " + ", ".join(f"{g} {v:.1f} %" for g, v in s["flow_share_percent"].items()))
    lines.append(_steady_line(s))
    if other:
        lines.append("* " + OTHER_TREE_NOTE.format(what="the target bands"))
    return "\n".join(lines)
