"""The vessel table and the tree: ``vessels.csv`` (Table 1), ``topology.csv``, and the physiological
overlay's changes to the vessel rows (``geometry.csv``: anatomical areas, lengths and tapers;
``wave_speeds.csv``: the modulus that gives each vessel its measured speed). Records in SI."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from generator.errors import Problem, Suggestions, suggest
from generator.io.csvschema import Column, cell_text, check_name, read_table, unique
from generator.io.ranges import count_range
from generator.model import physics, units


RADIUS_TOLERANCE = 0.01  # |r - sqrt(A/pi)| / sqrt(A/pi)
ROOT_VESSEL = "asc_aorta"  # Table 1's root; a tree's root is its one vessel with an empty parent (any name)
# The size of a tree (docs/input-checks.md, measured in docs/benchmark.md, "Scale: vessels"): rows of
# vessels.csv and topology.csv (and the overlay's files by vessel), checked before a cell is parsed;
# the depth (vessels on the longest path from the root; the arterial tree has some 30 generations
# to the arterioles) checked with the tree. Every step of the build is linear in the vessel count.
MAX_VESSELS = 10_000  # a user tree too (docs/trees.md)
MAX_DEPTH = 1_000
VESSEL_LIMIT = "MAX_VESSELS in generator/model/tables/tree.py"


# --- records -----------------------------------------------------------------

@dataclass(frozen=True)
class VesselRow:
    """One row of the vessel table, in SI."""

    vessel: str
    table1_row: int | None
    paper_name: str
    area_m2: float
    length_m: float
    thickness_m: float
    radius_m: float
    modulus_pa: float
    paper_r_kohm: float | None
    paper_c_uf: float | None
    paper_l_uh: float | None
    source: str
    taper_area_ratio: float = 1.0  # outlet area / inlet area (the radius tapers linearly); 1: a uniform tube


@dataclass(frozen=True)
class Vessel:
    """One vessel of the body tree: its properties and its place in the tree.

    ``segments`` describe a vessel whose area changes along it (a stenosis or an
    aneurysm over part of its length): (fraction of the length, area factor) pairs
    summing to 1 in length; R, L and C are the sums of the segments' formulas (1)-(3).
    ``r_factor`` scales the resistance (a bed's peripheral resistance change)."""

    name: str
    parent: str | None
    properties: VesselRow
    mirrored: bool  # True when the properties are borrowed from another vessel's row
    source: str
    segments: tuple[tuple[float, float], ...] = ((1.0, 1.0),)
    r_factor: float = 1.0


VESSEL_COLUMNS = (
    Column("vessel", "str", give="one name a vessel (a lower-case letter, then a-z 0-9 _), as topology.csv names it"),
    # optional: a user tree has no row of Table 1 (blank, or no column); paper_* are Table 1's printed values
    Column("table1_row", "int", required=False, blank_ok=True, minimum=1, minimum_inclusive=True),
    Column("paper_name", "str", required=False, blank_ok=True),
    # physically plausible ranges for a human artery (docs/input-checks.md gives the reasons);
    # area_cm2 and radius_cm: either column, the other derived (A = pi r^2); both: checked against each other
    Column("area_cm2", unit="cm2", required=False, minimum=1e-4, maximum=50),
    Column("length_cm", unit="cm", minimum=0.01, maximum=200, give="each vessel's length in cm"),
    Column("thickness_cm", unit="cm", minimum=1e-4, maximum=1,
           give="each vessel's wall thickness in cm (no default: the compliance, formula (3), is 1 / thickness)"),
    Column("radius_cm", unit="cm", required=False, minimum=0.005, maximum=4),
    Column("youngs_modulus_mpa", unit="MPa", minimum=0.01, minimum_inclusive=True, maximum=50,
           give="each vessel's Young's modulus in MPa (no default: the compliance, formula (3), is 1 / modulus)"),
    Column("paper_r_kohm", unit="kOhm", required=False, blank_ok=True, minimum=0),
    Column("paper_c_uf", unit="uF", required=False, blank_ok=True, minimum=0),
    Column("paper_l_uh", unit="uH", required=False, blank_ok=True, minimum=0),
    Column("source", "str", give="where each row's numbers come from (data is not code)"),
)
TOPOLOGY_COLUMNS = (
    Column("vessel", "str", give="each vessel of vessels.csv, one a row"),
    Column("parent", "str", blank_ok=True, give="the vessel each one branches from (empty for the root, the "
                                                "one vessel fed by the aortic valve)"),
    Column("properties_of", "str", required=False, give=""),  # no column: each vessel its own row of vessels.csv
    Column("source", "str", give="where each row's place in the tree comes from"),
)
AREA_OR_RADIUS = ("area_cm2", "radius_cm")


def load_vessels(path: Path, problems: list[Problem]) -> tuple[dict[str, VesselRow], set[str]]:
    """Valid rows by vessel name, and the names of all rows (valid or not)."""
    table = read_table(path, VESSEL_COLUMNS, problems, MAX_VESSELS, VESSEL_LIMIT, "vessel rows")
    derived = _area_or_radius(path, table, problems)
    check_name(table, "vessel", problems)
    unique(table, "vessel", problems)
    unique(table, "table1_row", problems)
    out: dict[str, VesselRow] = {}
    for row in table.rows:
        n = int(row["_row"])
        area, radius = row["area_cm2"], row["radius_cm"]
        if derived == "radius_cm" and isinstance(area, float):
            radius = math.sqrt(area / math.pi)
        elif derived == "area_cm2" and isinstance(radius, float):
            area = math.pi * radius ** 2
        elif isinstance(area, float) and isinstance(radius, float):
            expected = math.sqrt(area / math.pi)
            if abs(radius - expected) > RADIUS_TOLERANCE * expected:
                problems.append(Problem(
                    table.path, "radius inconsistent with the area", n, "radius_cm", cell_text(row, "radius_cm"),
                    "cm", f"sqrt(area_cm2/pi) = {expected:.6g} cm within {RADIUS_TOLERANCE:.0%}"))
                continue
        needed = ("vessel", "length_cm", "thickness_cm", "youngs_modulus_mpa", "source")
        if any(row[c] is None for c in needed) or area is None or radius is None or row["vessel"] in out:
            continue
        out[str(row["vessel"])] = VesselRow(
            vessel=str(row["vessel"]),
            table1_row=None if row["table1_row"] is None else int(row["table1_row"]),
            paper_name=str(row["paper_name"] or ""),
            area_m2=float(area) * units.M2_PER_CM2,
            length_m=float(row["length_cm"]) * units.M_PER_CM,
            thickness_m=float(row["thickness_cm"]) * units.M_PER_CM,
            radius_m=float(radius) * units.M_PER_CM,
            modulus_pa=float(row["youngs_modulus_mpa"]) * units.PA_PER_MPA,
            paper_r_kohm=row["paper_r_kohm"], paper_c_uf=row["paper_c_uf"],
            paper_l_uh=row["paper_l_uh"], source=str(row["source"]),
        )
    return out, {str(r["vessel"]) for r in table.rows if r["vessel"] is not None}


def _area_or_radius(path: Path, table, problems: list[Problem]) -> str | None:
    """A vessel table gives the lumen by ``area_cm2``, ``radius_cm`` or both: the column it lacks, derived
    from the other (A = pi r^2); neither is one problem, naming both (and the table gives no row)."""
    have = [c for c in AREA_OR_RADIUS if c in table.header]
    if table.header and not have:
        problems.append(Problem(str(path), "missing column 'area_cm2' (or 'radius_cm'): each vessel's lumen, as "
                                           "its area in cm2 or its radius in cm (the other is derived, A = pi r^2)",
                                row=0, column="area_cm2"))
        table.rows.clear()
    return next((c for c in AREA_OR_RADIUS if c not in table.header), None) if have else None


def load_topology(path: Path, rows: dict[str, VesselRow], row_names: set[str], rows_file: str,
                  problems: list[Problem]) -> list[Vessel]:
    """The tree; ``row_names`` are all names of the vessel file, valid rows or not."""
    # When the vessel file itself is broken (truncated, unreadable), rows it lacks are
    # already explained there: do not repeat that as one problem per vessel here.
    rows_clean = not any(p.file == rows_file for p in problems)
    table = read_table(path, TOPOLOGY_COLUMNS, problems, MAX_VESSELS, VESSEL_LIMIT, "vessels")
    check_name(table, "vessel", problems)
    check_name(table, "parent", problems)
    check_name(table, "properties_of", problems)
    unique(table, "vessel", problems)
    names = [str(r["vessel"]) for r in table.rows if r["vessel"] is not None]
    known = set(names)
    parent_like, row_like = Suggestions(names), Suggestions(row_names)
    vessels: list[Vessel] = []
    nodes: dict[str, str | None] = {}  # structure of every usable row, for the tree checks
    first = len(problems)  # where the rows' problems start: another tree's one problem goes before them
    for row in table.rows:
        n = int(row["_row"])
        name, parent, props = row["vessel"], row["parent"], row["properties_of"]
        if "properties_of" not in table.header:
            props = name  # no column: each vessel has its own row of vessels.csv
        if name is None or name in nodes:
            continue
        if parent is not None and parent not in known:
            problems.append(Problem(table.path, f"unknown parent vessel{parent_like(str(parent))}",
                                    n, "parent", str(parent), allowed="a vessel named in this file"))
            continue
        nodes[str(name)] = None if parent is None else str(parent)
        if props is not None and props not in row_names and rows_clean:
            problems.append(Problem(
                table.path, f"properties_of names no row of {rows_file}{row_like(str(props))}",
                n, "properties_of", str(props), allowed=f"a vessel of {rows_file}"))
            continue
        if props is None or props not in rows or row["source"] is None:
            continue  # the problem is already reported
        vessels.append(Vessel(str(name), nodes[str(name)], rows[str(props)],
                              mirrored=(props != name), source=str(row["source"])))
    _other_tree(table, row_names, rows_file, rows_clean, problems, first)
    if nodes:
        _check_tree(nodes, table.path, {str(r["vessel"]): int(r["_row"]) for r in table.rows
                                        if r["vessel"] is not None}, problems)
    return vessels


def _other_tree(table, row_names: set[str], rows_file: str, rows_clean: bool, problems: list[Problem],
                at: int) -> None:
    """A vessel table of another tree given with this topology (``--vessels`` alone: Table 1's topology.csv):
    one problem that says so, at ``at``: before the one a vessel without a row (read first, not after 36 of them)."""
    column = "properties_of" if "properties_of" in table.header else "vessel"
    named = {str(r[column]) for r in table.rows if r[column] is not None}
    lacking, unused = named - row_names, row_names - named
    if rows_clean and len(lacking) > 1 and unused:
        problems.insert(at, Problem(table.path, f"not the tree of {rows_file}: {len(lacking)} rows it names are not "
                                                f"there, and {len(unused)} rows there are in no vessel of it; give the "
                                                "tree's own topology.csv (--topology, or both files in one --data "
                                                "folder; docs/trees.md)", column="vessel"))


def _check_tree(parent: dict[str, str | None], file: str, line: dict[str, int],
                problems: list[Problem]) -> None:
    """One root (the vessel with an empty parent: the one the aortic valve feeds; Table 1's is the
    ascending aorta, a user tree's any name), no cycle, every vessel reachable from the root."""
    roots = [name for name, p in parent.items() if p is None]
    if len(roots) != 1:
        problems.append(Problem(
            file, "the tree must have exactly one root (the vessel the aortic valve feeds: an empty parent); found "
            + (", ".join(f"'{r}'" for r in roots) or "none"), column="parent",
            allowed="one vessel with an empty parent"))
    root = roots[0] if len(roots) == 1 else None
    reported: set[str] = set()
    # each vessel is walked once: a walk up from a vessel stops at the root, at a vessel an earlier
    # walk finished (its way up is known), or on its own path (a cycle); linear in the tree's size
    done: set[str] = set()
    for name in parent:
        path: dict[str, int] = {}  # vessel -> its place on this walk
        node = name
        while node is not None and node not in done and node not in path:
            path[node] = len(path)
            node = parent.get(node)
        if node is not None and node in path:
            cycle = list(path)[path[node]:]
            reported.update(cycle)
            problems.append(Problem(file, "cycle in the tree: " + " -> ".join(cycle + [node]),
                                    line.get(node), "parent", str(parent[node])))
        done.update(path)
    children: dict[str, list[str]] = {}
    for name, p in parent.items():
        if p is not None:
            children.setdefault(p, []).append(name)
    reach, stack = set(), [root] if root is not None else []
    depth = {root: 1}
    while stack:
        node = stack.pop()
        if node not in reach:
            reach.add(node)
            for child in children.get(node, []):
                depth.setdefault(child, depth[node] + 1)
                stack.append(child)
    deepest = max(reach, key=lambda n: (depth[n], -line.get(n, 0)), default=None)
    if deepest is not None and depth[deepest] > MAX_DEPTH:
        problems.append(Problem(file, f"tree too deep: '{deepest}' is {depth[deepest]} vessels from the root",
                                line.get(deepest), "parent",
                                allowed=f"{count_range(1, MAX_DEPTH).text()} vessels on a path from '{root}' "
                                        "(MAX_DEPTH in generator/model/tables/tree.py)"))
    for name in parent:
        if root is not None and name not in reach and name not in reported:
            problems.append(Problem(file, f"vessel cannot be reached from the root '{root}'",
                                    line.get(name), "vessel", name))


GEOMETRY_COLUMNS = (Column("vessel", "str"),
                    Column("length_cm", unit="cm", minimum=0.01, maximum=200),
                    Column("area_in_cm2", unit="cm2", minimum=1e-4, maximum=50),
                    Column("area_out_cm2", unit="cm2", minimum=1e-4, maximum=50),
                    Column("source", "str"))
MAX_TAPER = 10.0  # outlet area at most this many times the inlet's, or its inverse (docs/input-checks.md)


def _rows_naming_vessels(path: Path, columns, rows: dict[str, VesselRow], row_names: set[str] | None,
                         problems: list[Problem]):
    """The table of an overlay file keyed by vessel row, and its complete rows naming a valid row of
    vessels.csv: (line, row, vessel row). A name vessels.csv lacks is a problem (with the closest name);
    a name whose row there is invalid is skipped, that problem being reported in vessels.csv."""
    table = read_table(path, columns, problems, MAX_VESSELS, VESSEL_LIMIT, "vessel rows")
    unique(table, "vessel", problems)
    found, like = [], Suggestions(rows)
    for row in table.rows:
        n, name = int(row["_row"]), row["vessel"]
        if name is not None and name not in (row_names if row_names is not None else rows):
            problems.append(Problem(table.path, f"unknown vessel row{like(str(name))}", n, "vessel", str(name),
                                    allowed="a vessel of vessels.csv"))
        elif name in rows and all(row[c.name] is not None for c in columns if c.required and not c.blank_ok):
            found.append((n, row, rows[str(name)]))
    return table, found


def apply_geometry(path: Path, rows: dict[str, VesselRow], problems: list[Problem],
                   row_names: set[str] | None = None) -> dict[str, VesselRow]:
    """Vessel rows with the anatomical geometry of ``path`` (the physiological model's overlay:
    length, inlet and outlet area; the radius tapers linearly between them, the wall thickness
    is kept)."""
    out = dict(rows)
    table, found = _rows_naming_vessels(path, GEOMETRY_COLUMNS, rows, row_names, problems)
    for n, row, r in found:
        a_in, a_out = float(row["area_in_cm2"]), float(row["area_out_cm2"])
        if not 1 / MAX_TAPER <= a_out / a_in <= MAX_TAPER:
            problems.append(Problem(table.path, "taper too steep for one vessel", n, "area_out_cm2", cell_text(row, "area_out_cm2"), "cm2",
                                    f"{a_in / MAX_TAPER:g} to {a_in * MAX_TAPER:g} cm2 ({MAX_TAPER:g} times the "
                                    "inlet's area or its inverse)"))
            continue
        area = a_in * units.M2_PER_CM2
        out[r.vessel] = VesselRow(**{**r.__dict__, "area_m2": area, "radius_m": math.sqrt(area / math.pi),
                                      "length_m": float(row["length_cm"]) * units.M_PER_CM,
                                      "taper_area_ratio": a_out / a_in,
                                      "source": f"{r.source}; geometry replaced: {row['source']}"})
    return out


WAVE_SPEED_COLUMNS = (Column("vessel", "str"),
                      Column("wave_speed_m_s", unit="m/s", minimum=0.5, maximum=50),
                      Column("source", "str"))


def apply_wave_speeds(path: Path, rows: dict[str, VesselRow], speed_of, problems: list[Problem],
                      row_names: set[str] | None = None) -> dict[str, VesselRow]:
    """Vessel rows whose Young's modulus gives the circuit the wave speed of ``path``:
    ``speed_of(row)`` is the circuit's wave speed length / sqrt(L C) of a row, and L C is
    proportional to 1 / E, so E = E_row x (c_target / speed_of(row))^2 (exact)."""
    out = dict(rows)
    table, found = _rows_naming_vessels(path, WAVE_SPEED_COLUMNS, rows, row_names, problems)
    for n, row, r in found:
        c = float(row["wave_speed_m_s"])
        modulus = r.modulus_pa * (c / speed_of(r)) ** 2
        e_col = next(col for col in VESSEL_COLUMNS if col.name == "youngs_modulus_mpa")
        lo, hi = e_col.minimum * units.PA_PER_MPA, e_col.maximum * units.PA_PER_MPA
        if not lo <= modulus <= hi:
            problems.append(Problem(table.path, "the wave speed needs a Young's modulus outside the vessel table's range",
                                    n, "wave_speed_m_s", cell_text(row, "wave_speed_m_s"), "m/s",
                                    f"a modulus of {lo / units.PA_PER_MPA:g} to {hi / units.PA_PER_MPA:g} MPa "
                                    f"(this one: {modulus / units.PA_PER_MPA:.4g} MPa)"))
            continue
        out[r.vessel] = VesselRow(**{**r.__dict__, "modulus_pa": modulus,
                                      "source": f"{r.source}; Young's modulus {modulus / units.PA_PER_MPA:.6g} MPa "
                                                f"from the wave speed {c:g} m/s: {row['source']}"})
    return out


def row_wave_speed(density_kg_m3: float, viscosity_pa_s: float, heart_rate_hz: float, inertance: str):
    """The circuit's wave speed length / sqrt(L C) of a vessel row alone (its whole length, taper
    included), with the model's inertance: what ``apply_wave_speeds`` sets E from."""
    from generator.model import physics

    omega = 2 * math.pi * heart_rate_hz if inertance == "womersley" else None

    def speed(row: VesselRow) -> float:
        w = physics.tube_rlc(row.length_m, row.area_m2, row.radius_m, row.thickness_m, row.modulus_pa, viscosity_pa_s,
                             density_kg_m3, omega, row.taper_area_ratio)
        return physics.wave_speed_m_s(row.length_m, w)
    return speed


# --- the convention a tree folder's numbers are meant in ----------------------------------------
CONVENTION_FILE = "convention.csv"  # optional, in the data folder itself (never borrowed, never an overlay's)
CONVENTION_COLUMNS = (Column("convention", "str"), Column("source", "str"))


def load_convention(path: Path, problems: list[Problem]) -> str | None:
    """``convention.csv``: the unit convention (``units.CONVENTIONS``) the folder's numbers are meant in, one
    row with its source (docs/trees.md); the model's convention when its caller gives none (``Model.load``)."""
    table = read_table(path, CONVENTION_COLUMNS, problems)
    if not table.rows:  # no row, or a file refused whole: read_table said why
        return None
    for extra in table.rows[1:]:
        problems.append(Problem(table.path, "a second convention", int(extra["_row"]),
                                value=cell_text(extra, "convention"), allowed="one row, the folder's one convention"))
    row = table.rows[0]
    value = row["convention"]
    if value is not None and value not in units.CONVENTIONS:
        problems.append(Problem(table.path, f"unknown unit convention{suggest(str(value), units.CONVENTIONS)}",
                                int(row["_row"]), "convention", str(value), allowed=", ".join(units.CONVENTIONS)))
        return None
    return None if row["source"] is None else value
