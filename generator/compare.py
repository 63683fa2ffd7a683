"""Scenario runs: base against scenario, and parameter sweeps in parallel.

    hemospice compare scenarios/carotid_stenosis_70.toml      (make compare SCENARIO=...)
    hemospice sweep scenarios/carotid_stenosis_70.toml --parameter stenosis.0.area_reduction_percent \\
        --values 0,10,20,30,40,50,60,70,80,90 --jobs 2

compare writes ``results/compare/<scenario>/``: comparison.csv (quantity, unit, base,
scenario, change, relative change %), comparison.png (overlaid waveforms at the
scenario's sites), summary_base.json, summary_scenario.json, expectations.txt.
sweep writes ``results/sweep/<scenario>/``: sweep.csv (one row per point, a failed point
with its error) and sweep.png.
"""

from __future__ import annotations

import copy
import csv
import io
import itertools
import math
import sys
import time
import tomllib
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

from . import metrics, scenario
from .data import load as load_data
from .plots import save_figure
from .data import PROJECT_ROOT, DataSet
from .errors import HemospiceError, InputError, Problem
from .fileio import atomic_write_text
from .simulate import steady_summary

RESULTS_DIR = PROJECT_ROOT / "results"
MAX_SWEEP_POINTS = 1000
SWEEP_METRICS = ("cardiac_output_ml_s", "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg",
                 "lv_max_mmhg", "stroke_volume_ml")


def comparison_rows(sc: scenario.Scenario, base: dict, changed: dict) -> list[tuple[str, str, float, float]]:
    rows = []
    for site in sc.sites:
        for key, label in (("systolic_mmhg", "systolic"), ("diastolic_mmhg", "diastolic"), ("mean_mmhg", "mean"),
                           ("pulse_mmhg", "pulse")):
            rows.append((f"{site} {label} pressure", "mmHg", base["vessels"][site][key], changed["vessels"][site][key]))
    for key, unit in (("cardiac_output_ml_s", "ml/s"), ("stroke_volume_ml", "ml"), ("lv_max_mmhg", "mmHg"),
                      ("lv_min_mmhg", "mmHg"), ("heart_rate_hz", "Hz")):
        rows.append((key, unit, base[key], changed[key]))
    for valve in metrics.VALVES:
        rows.append((f"{valve} regurgitant fraction", "", base["valves"][valve]["regurgitant_fraction"],
                     changed["valves"][valve]["regurgitant_fraction"]))
    for bed in base["terminal_bed_flow_ml_s"]:
        rows.append((f"{bed} bed flow", "ml/s", base["terminal_bed_flow_ml_s"][bed],
                     changed["terminal_bed_flow_ml_s"][bed]))
    return rows


def rows_csv(rows) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["quantity", "unit", "base", "scenario", "change", "relative_change_percent"])
    for q, unit, b, s in rows:
        rel = (s - b) / abs(b) * 100 if b else math.nan
        w.writerow([q, unit, f"{b:.6g}", f"{s:.6g}", f"{s - b:.6g}", f"{rel:.4g}"])
    return out.getvalue()


def overlay_figure(sc, runs: dict, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(sc.sites), figsize=(4.2 * len(sc.sites), 3.6), squeeze=False)
    for ax, site in zip(axes[0], sc.sites):
        for label, (_, keep, ss) in runs.items():
            T = ss.layout.period_s
            beat = keep.window(keep.time_s[-1] - T, keep.time_s[-1])
            ax.plot(beat.time_s - beat.time_s[0], beat.pressure(ss.layout.vessel_node[site]), label=label,
                    lw=1.5, ls="-" if label == "base" else "--")
        ax.set_title(site)
        ax.set_xlabel("time in the beat (s)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("pressure (mmHg)")
    axes[0][0].legend()
    fig.suptitle(sc.name, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


def compare(ds: DataSet, sc: scenario.Scenario, out_dir: Path | None = None, figures: bool = True) -> dict:
    base_run = steady_summary(ds, sc.options)
    changed_run = steady_summary(scenario.apply(ds, sc), sc.options)
    base, changed = base_run[0], changed_run[0]
    checks = scenario.check_expectations(sc, base, changed)
    rows = comparison_rows(sc, base, changed)
    if out_dir is not None:
        out_dir = Path(out_dir)
        atomic_write_text(out_dir / "comparison.csv", rows_csv(rows))
        atomic_write_text(out_dir / "summary_base.json", metrics.summary_json(base))
        atomic_write_text(out_dir / "summary_scenario.json", metrics.summary_json(changed))
        atomic_write_text(out_dir / "expectations.txt", expectations_text(sc, checks))
        if figures:
            overlay_figure(sc, {"base": base_run, "scenario": changed_run}, out_dir / "comparison.png")
    return {"base": base, "scenario": changed, "rows": rows, "checks": checks}


def expectations_text(sc, checks) -> str:
    lines = [f"{sc.name}", ""]
    for e, b, s, ok in checks:
        rel = (s - b) / abs(b) * 100 if b else math.inf
        bound = "".join([f", at least {e.at_least_percent:g} %" if e.at_least_percent is not None else "",
                         f", at most {e.at_most_percent:g} %" if e.at_most_percent is not None else ""])
        lines.append(f"{'met' if ok else 'NOT MET'}: {e.metric} expected to {e.change}{bound}: "
                     f"{b:.5g} -> {s:.5g} ({rel:+.3g} %)")
    return "\n".join(lines) + "\n"


def table(result: dict) -> str:
    """The key rows for the terminal: pressures, output and the changed beds."""
    lines = [f"{'quantity':<40}{'base':>11}{'scenario':>11}{'change':>11}{'rel. %':>9}"]
    for q, unit, b, s in result["rows"]:
        rel = (s - b) / abs(b) * 100 if b else math.nan
        if q.endswith("bed flow") and abs(rel) < 1:
            continue
        lines.append(f"{q + (f' ({unit})' if unit else ''):<40}{b:>11.4g}{s:>11.4g}{s - b:>11.3g}{rel:>9.3g}")
    return "\n".join(lines)


# --- sweeps ------------------------------------------------------------------------

def set_path(raw: dict, path: str, value: float) -> dict:
    """A copy of the scenario dict with ``path`` (e.g. stenosis.0.area_reduction_percent) set."""
    out = copy.deepcopy(raw)
    node = out
    parts = path.split(".")
    try:
        for p in parts[:-1]:
            node = node[int(p)] if isinstance(node, list) else node[p]
        if parts[-1] not in node:
            raise KeyError(parts[-1])
    except (KeyError, IndexError, ValueError, TypeError):
        raise InputError([Problem("option --parameter", "no such entry in the scenario", value=path,
                                  allowed="a key path of the scenario file, e.g. stenosis.0.area_reduction_percent")]
                         ) from None
    node[parts[-1]] = value
    return out


def _point(args) -> dict:
    """One sweep point, in a worker process."""
    data_dir, text, file, raw, label = args
    ds = load_data(data_dir)
    try:
        sc = scenario.from_dict(raw, text, f"{file} ({label})", ds)
        summary = steady_summary(scenario.apply(ds, sc), sc.options)[0]
        return {"label": label, "summary": summary, "error": ""}
    except HemospiceError as exc:
        return {"label": label, "summary": None, "error": str(exc).replace("\n", " ")}
    except Exception as exc:  # a failed point is reported, the rest still completes
        return {"label": label, "summary": None, "error": f"{type(exc).__name__}: {exc}"}


def sweep(data_dir: Path, sc_path: Path, params: list[tuple[str, list[float]]], jobs: int = 2,
          progress: bool = True) -> tuple[list[dict], float]:
    text = Path(sc_path).read_text()
    raw = tomllib.loads(text)
    points = []
    for combo in itertools.product(*[values for _, values in params]):
        r = raw
        for (path, _), value in zip(params, combo):
            r = set_path(r, path, value)
        points.append((combo, r))
    tasks = [(str(data_dir), text, str(sc_path), r, ", ".join(f"{p}={v:g}" for (p, _), v in zip(params, combo)))
             for combo, r in points]
    start = time.perf_counter()
    results: dict[str, dict] = {}
    if jobs <= 1:
        for i, t in enumerate(tasks, 1):
            results[t[4]] = _point(t)
            _bar(i, len(tasks), progress)
    else:
        with ProcessPoolExecutor(max_workers=jobs) as pool:
            futures = [pool.submit(_point, t) for t in tasks]
            for i, f in enumerate(as_completed(futures), 1):
                r = f.result()
                results[r["label"]] = r
                _bar(i, len(tasks), progress)
    elapsed = time.perf_counter() - start
    sites = scenario.from_dict(raw, text, str(sc_path), load_data(data_dir)).sites
    rows = []
    for (combo, _), t in zip(points, tasks):
        r = results[t[4]]
        row = {p: v for (p, _), v in zip(params, combo)}
        row["steady_state"] = r["summary"]["steady_state"] if r["summary"] else ""
        for m in SWEEP_METRICS:
            row[m] = r["summary"][m] if r["summary"] else ""
        for site in sites:
            if r["summary"]:
                row[f"{site}_mean_mmhg"] = r["summary"]["vessels"][site]["mean_mmhg"]
                row[f"{site}_flow_ml_s"] = r["summary"]["vessels"][site].get("mean_flow_ml_s", "")
            else:
                row[f"{site}_mean_mmhg"] = row[f"{site}_flow_ml_s"] = ""
        row["error"] = r["error"]
        rows.append(row)
    return rows, elapsed


def _bar(done: int, total: int, show: bool) -> None:
    if not show:
        return
    width = 30
    filled = int(width * done / total)
    print(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} points", end="", file=sys.stderr, flush=True)
    if done == total:
        print(file=sys.stderr)


def sweep_csv(rows: list[dict]) -> str:
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    return out.getvalue()


def sweep_figure(rows: list[dict], params, path: Path, title: str) -> None:
    import matplotlib.pyplot as plt

    first = params[0][0]
    keys = [k for k in rows[0] if k.endswith(("_mmhg", "_ml_s")) and k != first]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    groups = {}
    for r in rows:
        key = tuple(r[p] for p, _ in params[1:])
        groups.setdefault(key, []).append(r)
    for key, rs in groups.items():
        ok = [r for r in rs if r["error"] == ""]
        suffix = "" if not key else " (" + ", ".join(f"{p.split('.')[-1]}={v:g}" for (p, _), v in zip(params[1:], key)) + ")"
        for k in keys:
            ax = axes[0] if k.endswith("_mmhg") else axes[1]
            ax.plot([r[first] for r in ok], [r[k] for r in ok], "o-", label=k + suffix, ms=3)
    for ax, unit in zip(axes, ("pressure (mmHg)", "flow (ml/s)")):
        ax.set_xlabel(first)
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    failed = [r for r in rows if r["error"]]
    fig.suptitle(title + (f" ({len(failed)} failed points)" if failed else ""), fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)

