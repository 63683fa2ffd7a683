"""Comparisons and sweeps: two models side by side, and one model over a parameter grid.

    hs.compare(model, stiff)                                   # API
    hs.sweep(model, "stenosis.r_int_carotid.area_reduction_percent", [0, 50, 70], jobs=2)
    hemospice compare carotid_stenosis_70                     (a shipped scenario; or its path)
    hemospice sweep carotid_stenosis_70 --parameter stenosis.r_int_carotid.area_reduction_percent \\
        --values 0,10,20,30,40,50,60,70,80,90 --jobs 2

compare writes ``results/compare/<scenario>/``: comparison.csv (quantity, unit, base,
scenario, change, relative change %; its last two rows ``steady_state`` and ``plausible``, "true"
or "false" for each run: a run that is not steady or no circulation is said there and on stdout),
comparison.png (overlaid waveforms at the scenario's sites), summary_base.json,
summary_scenario.json, expectations.txt.
sweep writes ``results/sweep/<scenario>/``: sweep.csv (one row per point, a failed point
with its error; ``steady_state`` and ``plausible`` of each) and sweep.png. Sweep points are models made in the calling process and
simulated in a process pool (a Model is plain picklable data).
"""

from __future__ import annotations

import csv
import io
import itertools
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Mapping, Sequence, Sized

from generator.errors import HemospiceError, InputError, Problem, suggest
from generator.io import tomlfile
from generator.io.files import atomic_write_text, publish
from generator.io.numbers import shown
from generator.io.outputs import check_writable
from generator.io.ranges import count_range
from generator.model import checks, provenance, scenario, scenario_paths, sites as model_sites
from generator.model.model import Model
from generator.model.parameter_paths import FORMS as PARAMETER_FORMS
from generator.results import metrics
from generator.simulation import display, plausibility
from generator.simulation.solution import Solution, metric_paths, simulate
from generator.run import executor
from generator.io.scratch import private_folder

MAX_SWEEP_POINTS = 1000
MAX_JOBS = executor.MAX_JOBS  # worker processes at most (each holds a Python and an ngspice)
SWEEP_METRICS = ("cardiac_output_ml_s", "aorta_systolic_mmhg", "aorta_diastolic_mmhg", "aorta_mean_mmhg",
                 "lv_max_mmhg", "stroke_volume_ml")


def comparison_rows(sites: Sequence[str], base: dict, changed: dict) -> list[tuple[str, str, float, float]]:
    rows = []
    for site in sites:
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


def status_rows(base: dict, changed: dict) -> list[tuple[str, str, str]]:
    """Whether each run reached its periodic steady state and is a circulation
    (``simulation.plausibility``): (quantity, base, scenario), each "true" or "false"."""
    def flags(s: dict) -> tuple[bool, bool]:
        return bool(s["steady_state"]), plausibility.plausible(s)

    (bs, bp), (ss, sp) = flags(base), flags(changed)
    return [("steady_state", str(bs).lower(), str(ss).lower()), ("plausible", str(bp).lower(), str(sp).lower())]


def status_lines(base: dict, changed: dict) -> list[str]:
    """What a comparison's reader must know before its numbers: a run that is not steady, or no
    circulation (the failed checks named)."""
    out = []
    for label, s in (("base", base), ("scenario", changed)):
        failed = plausibility.failures(s)
        if failed:
            out.append(f"the {label} is no circulation: " + "; ".join(failed))
        if not s["steady_state"]:
            out.append(f"the {label} did not reach its periodic steady state (largest beat-to-beat change "
                       f"{s['max_beat_change_mmhg']:.3f} mmHg): its numbers are of the last beat simulated")
    return out


def rows_csv(rows, status: list[tuple[str, str, str]] = ()) -> str:
    out = io.StringIO()
    w = csv.writer(out, lineterminator="\n")
    w.writerow(["quantity", "unit", "base", "scenario", "change", "relative_change_percent"])
    for q, unit, b, s in rows:
        rel = (s - b) / abs(b) * 100 if b else math.nan
        w.writerow([q, unit, f"{b:.6g}", f"{s:.6g}", f"{s - b:.6g}", f"{rel:.4g}"])
    for q, b, s in status:
        w.writerow([q, "", b, s, "", ""])
    return out.getvalue()


def overlay_figure(title: str, sites: Sequence[str], runs: Mapping[str, Solution], path: Path) -> None:
    import matplotlib.pyplot as plt

    from generator.results.plots import save_figure

    fig, axes = plt.subplots(1, len(sites), figsize=(4.2 * len(sites), 3.6), squeeze=False)
    for ax, site in zip(axes[0], sites):
        for label, sol in runs.items():
            ax.plot(sol.time_s, sol.pressure_mmhg(site), label=label, lw=1.5, ls="-" if label == "base" else "--")
        ax.set_title(site)
        ax.set_xlabel("time in the beat (s)")
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel("pressure (mmHg)")
    axes[0][0].legend()
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    save_figure(fig, path)


@dataclass(frozen=True)
class Comparison:
    """Two periodic steady states side by side: ``base`` and ``changed``."""

    base: Solution
    changed: Solution
    sites: tuple[str, ...]
    title: str = ""

    def __repr__(self) -> str:
        """One line (the two solutions' own reprs: their key numbers); ``table()`` is the whole comparison."""
        return f"Comparison({self.title or 'untitled'}: {len(self.rows)} rows; base {self.base!r}; changed {self.changed!r})"

    @property
    def rows(self) -> list[tuple[str, str, float, float]]:
        """(quantity, unit, base, changed) for pressures at the sites, output, valves and beds."""
        return comparison_rows(self.sites, self.base.summary, self.changed.summary)

    def change(self, metric_path: str) -> tuple[float, float, float]:
        """(base, changed, relative change in %) of a summary.json key path."""
        try:
            b = scenario.metric(self.base.summary, metric_path)
            s = scenario.metric(self.changed.summary, metric_path)
        except (KeyError, TypeError, ValueError):
            raise InputError([Problem("comparison", "no such number in summary.json", value=str(metric_path),
                                      allowed="a key path of summary.json, e.g. vessels.r_femoral.mean_mmhg")]) from None
        return b, s, (s - b) / abs(b) * 100 if b else math.inf

    def table(self) -> str:
        return table({"rows": self.rows})

    def to_dataframe(self):
        """comparison.csv's table as a pandas DataFrame by quantity (``display.comparison_dataframe``; needs pandas)."""
        return display.comparison_dataframe(self.rows, self.warnings)

    def _repr_html_(self) -> str | None:
        return display.comparison_html(self)

    @property
    def warnings(self) -> list[str]:
        """A run of the two that is not steady or no circulation, in words (``status_lines``)."""
        return status_lines(self.base.summary, self.changed.summary)

    @property
    def fingerprint(self) -> dict:
        """What made each side (``Solution.fingerprint``): {"base": ..., "scenario": ...}."""
        return {"base": self.base.fingerprint, "scenario": self.changed.fingerprint}

    def save(self, folder: Path | str, figures: bool = True, extra: dict[str, str] | None = None) -> Path:
        """comparison.csv, summary_base.json, summary_scenario.json (and comparison.png), as one unit;
        refused, nothing written, when either solution was changed after it was computed."""
        folder = Path(folder)
        self.base.check_unchanged()
        self.changed.check_unchanged()
        out = {"comparison.csv": rows_csv(self.rows, status_rows(self.base.summary, self.changed.summary)).encode(),
               "summary_base.json": metrics.summary_json(self.base.summary).encode(),
               "summary_scenario.json": metrics.summary_json(self.changed.summary).encode(),
               "provenance.json": provenance.text(self.fingerprint).encode()}
        out.update({k: v.encode() for k, v in (extra or {}).items()})
        if figures:
            with private_folder(prefix="hemospice-") as tmp:
                overlay_figure(self.title, self.sites, {"base": self.base, "scenario": self.changed},
                               Path(tmp) / "comparison.png")
                out["comparison.png"] = (Path(tmp) / "comparison.png").read_bytes()
        publish(folder, out)
        return folder


def check_sites(model: Model, sites=None) -> tuple[str, ...]:
    """Sites of a comparison or sweep: vessels, beds or the periphery and lung blocks (whose
    pressures summary.json reports), each at most once (so no more than the model has); an unknown or
    repeated name raises before anything runs. None: the tree's root alone (Table 1's asc_aorta)."""
    if sites is None:
        return (model.root_vessel,)
    known = model.vessel_names + [b.name for b in model.data.beds] + [
        b for b in model.data.blocks if not b.endswith("ventricle")]  # abbreviations (RA, Ao) resolve: model.sites
    root = model.root_vessel
    sites = [model_sites.resolve(s, known, root) for s in sites] if isinstance(sites, (list, tuple)) else sites
    return tuple(checks.distinct_names("site", sites, known, "sites", "a vessel, a bed or a periphery or lung block"))


def compare(base: Model, changed: Model, sites: Iterable[str] | None = None, title: str = "") -> Comparison:
    """Simulate both models to their periodic steady states and compare them at ``sites``
    (vessels, beds or blocks; by default the tree's root, Table 1's asc_aorta)."""
    for which, given in (("base", base), ("changed", changed)):  # before either run: a scenario is not a model
        if isinstance(given, scenario.Scenario):
            raise InputError([Problem("compare", f"the {which} is a scenario, not a model: a scenario against its "
                                      "base is hs.compare_scenario(model, scenario)", value=f"Scenario({given.name!r})",
                                      allowed="two generator.Model (the base and the changed one)")])
    sites = check_sites(base, sites)
    base_solution = simulate(base)
    return Comparison(base_solution, simulate(changed, start=base_solution.final_state), sites,
                      title or "; ".join(changed.changes))


def compare_scenario(model: Model, sc: scenario.Scenario, out_dir: Path | None = None,
                     figures: bool = True, base_solution: Solution | None = None) -> tuple[Comparison, list]:
    """A scenario against its base (``model`` with the scenario's [model] choices): the
    comparison and its expectation checks; written into ``out_dir`` when given.
    ``base_solution``: the base already simulated (used only when its model is this base)."""
    base = scenario.base_model(model, sc)
    check_expectation_paths(sc, base)
    changed = scenario.apply(base, sc)
    sites = check_sites(base, sc.sites)
    if out_dir is not None:
        check_writable(out_dir)  # before either run, not after both
    if base_solution is None or base_solution.model != base:
        base_solution = simulate(base)
    result = Comparison(base_solution, simulate(changed, start=base_solution.final_state), sites, sc.name)
    checks = scenario.check_expectations(sc, result.base.summary, result.changed.summary)
    if out_dir is not None:
        result.save(out_dir, figures, {"expectations.txt": expectations_text(sc, checks)})
    return result, checks


def check_expectation_paths(sc: scenario.Scenario, model: Model) -> None:
    """Every [[expect]] 'metric' for this model's variant must be a key path to a number of
    summary.json: checked before anything runs (all of them, each with a suggestion)."""
    wanted = [e for e in sc.expectations if model.variant.name in e.models]
    if not wanted:
        return
    paths = sorted(metric_paths(model))
    problems = [Problem(sc.path, f"[[expect]] 'metric' is no number of summary.json for the {model.variant.name} model"
                        f"{suggest(e.metric, paths)}", column="metric", value=e.metric, line=e.line,
                        allowed="a key path to a number, e.g. vessels.r_femoral.mean_mmhg (docs/summary-schema.md)")
                for e in wanted if e.metric not in paths]
    if problems:
        raise InputError(problems)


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
    """A copy of the scenario dict with its own number at ``path`` set (``scenario_paths.set_path``)."""
    return scenario_paths.set_path(raw, path, value)


def _point(model: Model) -> dict:
    """One sweep point, in a worker process: its summary or its error."""
    try:
        sol = simulate(model)
        return {"summary": sol.summary, "error": "", "fingerprint": sol.fingerprint}
    except HemospiceError as exc:
        return {"summary": None, "error": str(exc).replace("\n", " ")}
    except Exception as exc:  # a failed point is reported, the rest still completes
        return {"summary": None, "error": f"{type(exc).__name__}: {exc}"}


@dataclass(frozen=True)
class Sweep:
    """A sweep's points: one row per point (parameters, metrics, site pressures, error)."""

    parameters: tuple[str, ...]
    rows: list[dict]
    elapsed_s: float
    jobs: int
    fingerprints: tuple[dict | None, ...] = ()  # each point's (Solution.fingerprint; None: it did not run)

    def __repr__(self) -> str:
        """One line: what was swept, how many points, how many failed (``rows`` holds every point)."""
        return (f"Sweep({', '.join(self.parameters)}: {len(self.rows)} points, {len(self.failed)} failed, "
                f"{self.elapsed_s:.1f} s on {self.jobs} job{'s' if self.jobs != 1 else ''})")

    @property
    def failed(self) -> list[dict]:
        return [r for r in self.rows if r["error"]]

    def to_csv(self) -> str:
        return sweep_csv(self.rows)

    def to_dataframe(self):
        """The rows as a pandas DataFrame, a failed point's numbers NaN (``display.sweep_dataframe``; needs pandas)."""
        return display.sweep_dataframe(self.rows)

    def _repr_html_(self) -> str | None:
        return display.sweep_html(self)

    def save(self, folder: Path | str, title: str = "") -> Path:
        """sweep.csv and sweep.png, as one unit."""
        folder = Path(folder)
        with private_folder(prefix="hemospice-") as tmp:
            sweep_figure(self.rows, [(p, None) for p in self.parameters], Path(tmp) / "sweep.png", title)
            prov = dict(provenance.shared(list(self.fingerprints)), parameters=list(self.parameters))
            publish(folder, {"sweep.csv": self.to_csv().encode(), "sweep.png": (Path(tmp) / "sweep.png").read_bytes(),
                             "provenance.json": provenance.text(prov).encode()})
        return folder


def run_points(points: list[tuple[tuple[float, ...], "Model | str"]], parameters: Sequence[str],
               sites: Sequence[str], jobs: int = 1, progress: bool = False,
               ex: "executor.Executor | None" = None) -> Sweep:
    """Simulate the points, each (values, model) or (values, error text) for a point whose
    model could not be made, on ``ex`` (default: ``jobs`` local worker processes)."""
    workers = count_range(1, MAX_JOBS)
    if isinstance(jobs, bool) or not isinstance(jobs, int) or not workers.contains(jobs):
        raise InputError([Problem("option --jobs", "worker count out of range", value=shown(jobs),
                                  allowed=f"{workers.text()} (MAX_JOBS in generator/studies/compare.py)")])
    start = time.perf_counter()
    outcome: dict[int, dict] = {i: {"summary": None, "error": m} for i, (_, m) in enumerate(points)
                                if isinstance(m, str)}
    todo = [(i, m) for i, (_, m) in enumerate(points) if not isinstance(m, str)]
    done, failed = len(outcome), len(outcome)
    ex = ex or executor.LocalExecutor(max(1, min(jobs, len(todo))))

    def on_done(k: int, result: dict) -> None:
        nonlocal done, failed
        outcome[todo[k][0]] = result
        done += 1
        failed += bool(result["error"])
        executor.show(executor.progress_line(done, failed, len(points), time.perf_counter() - start), progress)

    try:
        ex.run(_point, [m for _, m in todo], on_done)
    finally:
        if progress:
            print(file=sys.stderr)
    elapsed = time.perf_counter() - start
    rows = []
    for i, (values, _) in enumerate(points):
        r = outcome[i]
        s = r["summary"]
        row: dict = dict(zip(parameters, values))
        row["steady_state"] = s["steady_state"] if s else ""
        row["plausible"] = plausibility.plausible(s) if s else ""
        for m in SWEEP_METRICS:
            row[m] = s[m] if s else ""
        for site in sites:
            row[f"{site}_mean_mmhg"] = s["vessels"][site]["mean_mmhg"] if s else ""
            row[f"{site}_flow_ml_s"] = s["vessels"][site].get("mean_flow_ml_s", "") if s else ""
        row["error"] = r["error"]
        rows.append(row)
    return Sweep(tuple(parameters), rows, elapsed, jobs, tuple(outcome[i].get("fingerprint") for i in range(len(points))))


def _grid(parameters: Mapping[str, Sequence[float]], given: int | str | None = None) -> list[tuple[float, ...]]:
    """Every combination, counted before any is made (``given``: the count to name, when known apart)."""
    count = math.prod(len(v) for v in parameters.values())
    size = count_range(1, MAX_SWEEP_POINTS, "points")
    if not size.contains(count):
        raise InputError([Problem("option --values", "sweep size out of range", value=str(given or count),
                                  allowed=f"{size.text()} (MAX_SWEEP_POINTS in generator/studies/compare.py)")])
    return list(itertools.product(*[list(v) for v in parameters.values()]))


def _sweep_grid(parameter, values) -> dict[str, list]:
    """``sweep``'s grid: a path and its values, or a mapping of paths to values (each any iterable of
    values: a list, a range, a generator, of which at most MAX_SWEEP_POINTS + 1 are read; each value
    checked by ``with_parameter`` point by point); any other shape refused."""
    if not isinstance(parameter, (str, Mapping)):
        raise InputError([Problem("sweep", "the parameter must be a path, or a mapping of paths to their values",
                                  value=shown(parameter), allowed=", ".join(PARAMETER_FORMS))])
    pairs = [(parameter, [] if values is None else values)] if isinstance(parameter, str) else list(parameter.items())
    for path, vals in pairs:
        if isinstance(vals, (str, bytes, bytearray, Mapping)) or not isinstance(vals, Iterable):
            raise InputError([Problem("sweep", f"the values of {shown(path)} must be a list of numbers",
                                      value=shown(vals))])
    grid = {path: list(itertools.islice(vals, MAX_SWEEP_POINTS + 1)) for path, vals in pairs}
    for (path, vals), read in zip(pairs, grid.values()):
        if len(read) > MAX_SWEEP_POINTS:  # read no further: range(10**9) or itertools.count() never listed
            _grid({path: read}, len(vals) if isinstance(vals, Sized) else f"more than {MAX_SWEEP_POINTS}")
    return grid


def sweep(model: Model, parameter: "str | Mapping[str, Iterable[float]]", values: Iterable[float] | None = None, *,
          sites: Iterable[str] | None = None, jobs: int = 1, progress: bool = False) -> Sweep:
    """The model's periodic steady state over a grid: ``parameter`` is a path of
    ``Model.with_parameter`` (for example ``"vessel.thoracic_aorta.youngs_modulus_mpa"``) with
    its ``values``, or a mapping of several paths to their values (every combination); values are
    any iterable of numbers (a list, a range, a generator), at most MAX_SWEEP_POINTS in all; ``sites``
    by default the tree's root (Table 1's asc_aorta).
    A point whose value is refused is a failed point, with the reason."""
    grid = _sweep_grid(parameter, values)
    sites = list(check_sites(model, sites))
    for path in grid:
        model.check_parameter_path(path)
    points = []
    for combo in _grid(grid):
        m: Model | str = model
        try:
            for path, v in zip(grid, combo):
                m = m.with_parameter(path, v)
        except HemospiceError as exc:
            m = str(exc).replace("\n", " ")
        points.append((combo, m))
    return run_points(points, list(grid), sites, jobs, progress)


def sweep_scenario(model: Model, sc_path: Path, params: list[tuple[str, list[float]]], jobs: int = 1,
                   progress: bool = True, ex: "executor.Executor | None" = None) -> tuple[Sweep, scenario.Scenario]:
    """A scenario file over a grid of parameter paths (``model.parameter_paths``): those naming a number of
    its changes (``stenosis.r_int_carotid.area_reduction_percent``) set it, the others apply on top of them."""
    if len({p for p, _ in params}) != len(params):
        raise InputError([Problem("option --parameter2", "the two sweep parameters are the same", value=params[0][0])])
    text, raw = tomlfile.read(sc_path, "scenario", scenario.MAX_SCENARIO_BYTES)  # read once, as scenario.load does
    sc = scenario.from_dict(raw, text, str(sc_path), model.data)
    mine, _ = scenario_paths.split(raw, scenario.base_model(model, sc), [p for p, _ in params])
    points = []
    for combo in _grid(dict(params)):
        r = raw
        for (path, _), value in zip(params, combo):
            r = set_path(r, path, value) if path in mine else r
        label = ", ".join(f"{p}={v:g}" for (p, _), v in zip(params, combo))
        try:
            point_sc = scenario.from_dict(r, text, f"{sc_path} ({label})", model.data)
            m = scenario.apply(scenario.base_model(model, point_sc), point_sc)
            for (path, _), value in zip(params, combo):
                m = m if path in mine else m.with_parameter(path, value)  # on top of the scenario's changes
            points.append((combo, m))
        except HemospiceError as exc:
            points.append((combo, str(exc).replace("\n", " ")))
    return run_points(points, [p for p, _ in params], sc.sites, jobs, progress, ex), sc


def sweep_csv(rows: list[dict], digits: int = 6) -> str:
    """Rows of dicts as CSV, floats to ``digits`` significant digits (sweeps; cohort tables)."""
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.{digits}g}" if isinstance(v, float) else v) for k, v in r.items()})
    return out.getvalue()


def sweep_figure(rows: list[dict], params, path: Path, title: str) -> None:
    """sweep.png: one axis per quantity against the first parameter (``results.study_plots.sweep``)."""
    from generator.results import study_plots
    from generator.results.plots import save_figure

    save_figure(study_plots.sweep(rows, [p for p, _ in params], title), path)
