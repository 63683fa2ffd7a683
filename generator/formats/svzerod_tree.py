"""The hemospice tree folder of an imported svZeroDSolver configuration (``svzerod_model.read``): its
files (vessels.csv, topology.csv, blood.csv, convention.csv, physiological/beds.csv and model.csv, README.md)
and their publishing as one unit (staged beside the folder, checked by loading it, then moved in; docs/svzerod.md,
"Import into a model"). ``import_tree`` is ``hs.from_svzerod``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from generator import resources
from generator._version import __version__
from generator.errors import HemospiceError, InputError, Problem
from generator.formats.svzerod_inversion import BY, FORMULA, INERTANCE
from generator.formats.svzerod_model import (MODULUS_VESSEL, PHYSICAL, Imported, Vessel, convention_hint, invert,
                                             read_source)
from generator.io import outputs
from generator.io.files import number, staging
from generator.model import units, variants
from generator.model.model import Model
from generator.model.tables.tree import CONVENTION_FILE

BEDS = "physiological/beds.csv"
BED_SCALES = ("bed_resistance_scale", "bed_compliance_scale")


def _csv(header: list[str], rows: list[list]) -> str:
    import csv
    import io

    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def _g(x: float) -> str:
    """A geometry's number: 15 significant digits (the file's 10-digit R, L, C come back from it to 1e-14)."""
    return f"{x:.15g}"


def _ids(imp: Imported, v: Vessel) -> str:
    ids = [str(imp.ids[p.name]) for p in v.parts]
    return f"vessel {ids[0]}" if len(ids) == 1 else f"vessels {', '.join(ids)}"


def _vessel_rows(imp: Imported) -> tuple[list[list], list[list]]:
    where = f"svZeroDSolver file {imp.source}"
    vessels, topology = [], []
    for v in imp.vessels:
        g = invert(v.total("r"), v.total("l"), v.total("c"), imp.blood, imp.law)
        by = BY[imp.law.name]
        how = (f"inverted from R, L, C by {by}" if len(v.parts) == 1 else
               f"the R, L, C of its {len(v.parts)} compartments summed, inverted by {by}")
        label = " (L read in the paper convention: x 1e9)" if imp.label != 1.0 else ""
        vessels.append([v.name, _g(g.area / units.M2_PER_CM2), _g(g.length / units.M_PER_CM),
                        _g(g.thickness / units.M_PER_CM), number(imp.blood.modulus / units.PA_PER_MPA),
                        f"{where}, {_ids(imp, v)}: {how}{label}; E: Table 1's modulus of {MODULUS_VESSEL} "
                        f"(data/vessels.csv)"])
        topology.append([v.name, v.parent or "", f"{where}, {_ids(imp, v)}: " + (
            "the vessel at the inflow (the root)" if v.parent is None else f"starts where {v.parent} ends")])
    return vessels, topology


def _bed_rows(imp: Imported) -> list[list]:
    outlets = {o.name: o for o in imp.tree.outlets}
    rows = []
    for v in imp.vessels:
        for name, fraction in v.beds:
            o = outlets[name]
            rows.append([imp.bed_names[name], v.name, "" if fraction >= 1.0 else _g(fraction),
                         _g(units.resistance_si_to_pa_s_per_ml(o.rp)), _g(units.resistance_si_to_pa_s_per_ml(o.rd)),
                         _g(units.compliance_si_to_ml_per_pa(o.c)),
                         f"svZeroDSolver file {imp.source}, RCR boundary condition {name}: R1 = Rp, R2 = Rd, C "
                         f"(dyn s/cm^5 x 0.1, cm^5/dyn x 10)" + ("" if fraction >= 1.0 else
                                                               "; attach_fraction: its node's place by the inverted "
                                                               "lengths of the compartments before it")])
    return rows


def _model_csv(source: str) -> str:
    """The shipped data/physiological/model.csv with both bed scales 1."""
    import csv

    with open(resources.DATA_DIR / "physiological" / "model.csv", newline="") as f:
        rows = list(csv.reader(f))
    for r in rows[1:]:
        if r[0] in BED_SCALES:
            r[1], r[3] = "1", (f"1: the RCR outlets of svZeroDSolver file {source} as the file gives them "
                               "(data/physiological/model.csv calibrates this scale for Table 1's beds)")
    return _csv(rows[0], rows[1:])


def _convention_source(imp: Imported) -> str:
    """convention.csv's source: why the tree's numbers are meant in the convention its inductances were read in."""
    given = imp.config.get("hemospice", {}).get("convention")
    why = (f"the file's hemospice.convention {given}" if given == imp.convention else
           "svZeroDSolver's files hold physical inductances" if given is None and imp.convention == PHYSICAL else
           "as the import was told (--convention)")
    return (f"svZeroDSolver file {imp.source}: its inductances read in the {imp.convention} convention ({why}); "
            "this convention's deck simulates the file's R, L and C (hemospice import --tree, docs/svzerod.md)")


def files(imp: Imported) -> dict[str, str]:
    """The tree folder's files (relative path -> text), deterministic for one configuration."""
    vessels, topology = _vessel_rows(imp)
    out = {"vessels.csv": _csv(["vessel", "area_cm2", "length_cm", "thickness_cm", "youngs_modulus_mpa", "source"], vessels),
           "topology.csv": _csv(["vessel", "parent", "source"], topology),
           "blood.csv": _csv(["parameter", "value", "unit", "source"], [
               ["density", number(imp.blood.density), "kg/m3", "data/blood.csv (shipped): the inversion's rho"],
               ["viscosity", number(imp.blood.viscosity), "Pa s", "data/blood.csv (shipped): the inversion's mu"]])}
    out[CONVENTION_FILE] = _csv(["convention", "source"], [[imp.convention, _convention_source(imp)]])
    beds = _bed_rows(imp)
    if beds:
        out[BEDS] = _csv(["bed", "attach_to", "attach_fraction", "r1_pa_s_per_ml", "r2_pa_s_per_ml",
                                              "c_ml_per_pa", "source"], beds)
        out["physiological/model.csv"] = _model_csv(imp.source)
    out["README.md"] = readme(imp, sorted(out))
    return out


def _cgs(kind: str, value_si: float) -> str:
    return number(value_si * units.CGS_PER_SI[kind])


def _dropped(imp: Imported) -> list[str]:
    """The README's list of what the tree does not hold."""
    t = imp.tree
    kind = "pressure" if t.inflow_pressure_pa else "flow"
    out = [f"- the inflow ({kind} over a period of {number(t.period_s)} s, {len(t.inflow_time_s)} points): hemospice's "
           "heart drives the tree in its closed loop (the heart rate is the shipped model.csv's)",
           "- each outlet's Pd (" + ", ".join(f"{o.name} {_cgs('pressure', o.pd)}" for o in t.outlets) +
           " dyn/cm^2): the beds drain to the venules of the closed loop",
           "- simulation_parameters" + (" and initial_condition" if t.initial else "") +
           ": hemospice simulates to its own periodic steady state"]
    stenoses = [f"{p.name} {_cgs('stenosis_coefficient', p.s)} dyn s^2/cm^8" for v in imp.vessels for p in v.parts if p.s > 0]
    out.append("- stenosis coefficients: " + ("; ".join(stenoses) + ". Not in the tree: a tree folder has no stenosis; "
               "give one as a model change (`Model.with_stenosis`, a scenario's [[stenosis]] table)" if stenoses
               else "none (every one 0)"))
    for o in imp.shared:
        same = (o.rp == 0.0 and math.isclose(o.c, imp.blood.periphery_c, rel_tol=1e-9)
                and math.isclose(o.rd, imp.blood.periphery_r, rel_tol=1e-9))
        out.append(f"- the outlet {o.name} (RCR Rp {_cgs('resistance', o.rp)} dyn s/cm^5, C {_cgs('compliance', o.c)} "
                   f"cm^5/dyn, Rd {_cgs('resistance', o.rd)} dyn s/cm^5), where "
                   f"{sum(v.outlet == o.node for v in imp.vessels)} terminal vessels end: no bed (a bed sits on one "
                   "vessel); the paper model ends every terminal vessel on its own arterioles and capillaries (shipped "
                   f"blocks.csv: C {_cgs('compliance', imp.blood.periphery_c)} cm^5/dyn = "
                   f"{number(units.compliance_si_to_ml_per_pa(imp.blood.periphery_c))} ml/Pa, R "
                   f"{_cgs('resistance', imp.blood.periphery_r)} dyn s/cm^5 = "
                   f"{number(units.resistance_si_to_pa_s_per_ml(imp.blood.periphery_r))} Pa s/ml, the arterioles' and "
                   "capillaries' summed), " + ("the same values" if same else "other values")
                   + "; so this tree is for `--model paper`")
    return out


def _rate_note(imp: Imported) -> str:
    """Under the womersley law at another heart rate than the shipped one the tree keeps: what that does."""
    omega = imp.law.omega_rad_s
    if omega is None or math.isclose(omega / (2 * math.pi), imp.blood.heart_rate_hz, rel_tol=1e-9):
        return ""
    return (f" The tree keeps the shipped heart rate {number(imp.blood.heart_rate_hz)} Hz (model.csv), not the file's "
            f"{number(omega / (2 * math.pi))} Hz: `--model physiological` takes Womersley's inertance at that rate, "
            "so its L is not the file's (R and C are)")


def readme(imp: Imported, names: list[str]) -> str:
    meta = imp.config.get("hemospice", {})
    merged = [v for v in imp.vessels if len(v.parts) > 1 or v.parts[0].name != v.name]
    lines = [f"# {Path(imp.source).stem}: a hemospice tree folder imported from svZeroDSolver", "",
             f"Read from `{imp.source}` (SHA-256 `{imp.sha256}`) by hemospice {__version__}, "
             "`hemospice import --format svzerod FILE --tree DIR` (docs/svzerod.md, \"Import into a model\"): "
             f"{len(imp.tree.segments)} BloodVessels into {len(imp.vessels)} vessels, "
             f"{sum(len(v.beds) for v in imp.vessels)} RCR outlets into beds.", ""]
    if "model" in meta:
        lines += [f"The file is hemospice's export of its `{meta['model']}` model (hemospice {meta.get('version')}).", ""]
    lines += [f"Inductances read in the `{imp.convention}` convention" + (
        ": the file holds them as the paper convention's deck simulates them (Table 1's label, 1e-9 of formula "
        "(2)'s); the import multiplies them by 1e9 before the inversion" if imp.label != 1.0 else
        ": physical, as svZeroDSolver's files hold them") + f". `{CONVENTION_FILE}` says so: `hemospice simulate "
        f"--data DIR` and `Model.load(DIR)` take the {imp.convention} convention, whose deck simulates the file's "
        "values, unless another is given (docs/trees.md)", "",
              f"Inertance law: {imp.law.describe()}: each L is {INERTANCE[imp.law.name]}. Each vessel is a uniform "
              "tube whose formulas (1) R = 8 pi mu l / A^2 and (3) C = 3 pi l r^3 / (2 E h) and that inertance give its "
              f"R, L and C (`generator/model/physics.py`, `generator/formats/svzerod_inversion.py`): {FORMULA[imp.law.name]}, "
              "r = sqrt(A / pi), h = 3 pi l r^3 / (2 E C), with "
              f"rho = {number(imp.blood.density)} kg/m3, mu = {number(imp.blood.viscosity)} Pa s (data/blood.csv) and "
              f"E = {number(imp.blood.modulus / units.PA_PER_MPA)} MPa (Table 1's modulus of {MODULUS_VESSEL}, "
              "data/vessels.csv; only E h enters formula (3)). Files: " + ", ".join(f"`{n}`" for n in names) + "." +
              _rate_note(imp), "",
              "## Merged compartments", ""]
    lines += [f"- `{v.name}`: " + ", ".join(p.name for p in v.parts) for v in merged] or ["none"]
    lines += ["", "## Renamed", ""]
    lines += [f"- `{a}` -> `{b}`: {why}" for a, b, why in imp.renames] or ["none"]
    lines += ["", "## Not imported", ""] + _dropped(imp)
    return "\n".join(lines) + "\n"


# --- writing the folder ------------------------------------------------------------------------------
TREE_SUBFOLDERS = ("physiological", "periodic_state")  # what a tree folder holds besides its .csv and .md files


def _tree_entry(path: Path) -> bool:
    """A file or folder a tree folder holds (docs/trees.md): a .csv or .md file, or physiological/ or periodic_state/
    holding only .csv, .md and .json files."""
    if path.is_symlink():
        return False
    if path.is_dir():
        return path.name in TREE_SUBFOLDERS and all(
            f.is_file() and not f.is_symlink() and f.suffix in (".csv", ".md", ".json") for f in path.rglob("*"))
    return path.is_file() and path.suffix in (".csv", ".md")


def _check_target(folder: Path, source: Path | None, overwrite: bool) -> None:
    """Refuse a path that is no folder, a folder holding the input (always), a repository folder, or a
    non-empty folder without ``overwrite``; with it, a folder holding anything a tree folder does not (replaced
    whole, it would be deleted)."""
    if (folder.exists() or folder.is_symlink()) and not folder.is_dir():
        raise HemospiceError(f"refusing to write the tree folder {folder}: it exists and is not a folder")
    if source is not None and folder.exists() and Path(source).resolve().is_relative_to(folder.resolve()):
        raise HemospiceError(f"refusing to write the tree folder {folder}: it holds the input {source} "
                             "(--overwrite does not lift this); give another path")
    if not folder.exists():
        return
    if overwrite:
        foreign = [f.name for f in sorted(folder.iterdir()) if not _tree_entry(f)]
        if foreign:  # --overwrite replaces the folder whole: it would delete them
            raise HemospiceError(f"refusing to replace the folder {folder}: it holds " + ", ".join(foreign[:5]) + (
                f" and {len(foreign) - 5} more" if len(foreign) > 5 else "") + ", which no tree folder holds, and "
                "--overwrite replaces a tree folder whole (deleting them); give another path, or move them out first")
        return
    part = outputs.repository_part(folder)
    held = sorted(f.name for f in folder.iterdir())
    if part is not None or held:
        why = f"it is one of hemospice's own folders ({part})" if part else (
            "it is not empty (it holds " + ", ".join(held[:5]) + (f" and {len(held) - 5} more" if len(held) > 5 else "") + ")")
        raise HemospiceError(f"refusing to write the tree folder {folder}: {why}; {outputs.ASK}")


def _validated(stage: Path, folder: Path, imp: Imported) -> None:
    """The staged folder loaded (the paper model; with beds the physiological model too): its problems
    named at the folder's own path."""
    try:
        Model.load(stage)  # in the convention of its convention.csv
        if (stage / BEDS).exists():
            Model.of_variant(variants.PHYSIOLOGICAL, data_dir=stage)
    except InputError as exc:
        moved = [Problem(p.file.replace(str(stage), str(folder)), p.message, p.row, p.column, p.value, p.unit, p.allowed)
                 for p in exc.problems]
        hint = convention_hint(imp.config, imp.convention, imp.source)
        raise InputError(hint + [Problem(f"svZeroDSolver file {imp.source}", "the tree inverted from it is refused by "
                                  "hemospice's checks (below); the deck import (without --tree) still works")] + moved) from None


def write(imp: Imported, folder: Path | str, source: Path | None = None, overwrite: bool = False) -> Model:
    """The tree folder written as one unit (staged beside it, checked by loading it, then moved in; an
    existing folder replaced only with ``overwrite``); the model of the folder (``Model.load``)."""
    folder = Path(folder)
    _check_target(folder, source, overwrite)
    texts = files(imp)
    parent = folder.absolute().parent
    with staging(parent, "folder") as stage:
        tree = stage / "tree"
        for name, text in texts.items():
            (tree / name).parent.mkdir(parents=True, exist_ok=True)
            (tree / name).write_text(text, encoding="utf-8")
        _validated(tree, folder, imp)
        if folder.exists() and any(folder.iterdir()):
            os.replace(folder, stage / "replaced")
        os.replace(tree, folder)
    return Model.load(folder)  # in the convention of its convention.csv


def import_tree(source: Path | str | dict, tree: Path | str, convention: str | None = None,
                overwrite: bool = False, inertance_law: str | None = None) -> Model:
    """``hs.from_svzerod``: an svZeroDSolver configuration (a file, or its dict) as a hemospice tree folder
    ``tree``; returns its model (``Model.load(tree)``: the convention of the file's inductances, which the folder's
    convention.csv names). The deck of
    the same file: ``svzerod.to_tree`` and ``open_tree.circuit`` (docs/svzerod.md). ``inertance_law``: the law
    the file's L were made by (``svzerod_inversion.LAWS``; default: by the file's ``hemospice.model``, else
    ``poiseuille``)."""
    imp, path = read_source(source, convention, inertance_law)
    return write(imp, tree, path, overwrite)


def describe(imp: Imported, folder: Path | str) -> list[str]:
    """What the command prints: what it wrote and how to simulate it."""
    beds = sum(len(v.beds) for v in imp.vessels)
    return [f"wrote the tree folder {folder}: {len(imp.vessels)} vessels from {len(imp.tree.segments)} BloodVessels, "
            f"{beds} beds, README.md (what was read, merged, renamed and not imported)",
            f"inertance law: {imp.law.describe()}",
            f"convention: {imp.convention} ({CONVENTION_FILE}: the folder's default, whose deck simulates the file's "
            "R, L and C)",
            f"simulate it: hemospice simulate --data {folder}" + (
                f"; with its beds: hemospice simulate --data {folder} --model physiological" if beds else "")]
