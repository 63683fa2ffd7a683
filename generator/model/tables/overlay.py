"""The physiological overlay's own tables (``data/physiological/``): ``beds.csv`` (a Windkessel per
bed), ``elastance.csv`` (the ventricles), ``choices.csv`` (inertance and viscous loss), ``walls.csv``
(Kelvin-Voigt walls), and the names beds may not take. Records in SI."""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from generator.errors import Problem, Suggestions
from generator.io.frozen import FrozenDict
from generator.io.ranges import closed_range
from generator.io.csvschema import Column, check_name, read_table, unique
from generator.model import physics, units, variants
from generator.model.tables.circulation import CHAMBERS, PARAMETER_COLUMNS, VALVES, parameter_value, unknown_choice


@dataclass(frozen=True)
class Bed:
    """A peripheral bed of the physiological model: a three-element Windkessel at the distal
    node of ``attach_to``, published values in SI (the model applies its calibrated scales)."""

    name: str
    attach_to: str
    r1_pa_s_per_m3: float
    r2_pa_s_per_m3: float
    c_m3_per_pa: float
    source: str
    attach_fraction: float = 1.0  # where along attach_to (of its length) the bed branches off; 1: its outlet


@dataclass(frozen=True)
class Elastance:
    """A time-varying elastance ventricle, P = E(t) (V - V0), SI. E(t) is Mynard et al.'s (2012)
    double-Hill curve between ``emin`` and ``ees``; the time constants are in seconds at the
    model's heart rate."""

    chamber: str
    ees_pa_per_m3: float
    emin_pa_per_m3: float
    v0_m3: float
    tau1_s: float
    tau2_s: float
    m1: float
    m2: float
    source: str


@dataclass(frozen=True)
class Wall:
    """A class of vessel walls (physiological model, data/physiological/walls.csv): Kelvin-Voigt,
    viscous pressure Gamma / A^(3/2) dA/dt with Gamma = b1 / D + b0 (SI: kg/s, kg m/s);
    ``physics.kelvin_voigt_relaxation_time`` turns it into each compartment's relaxation time."""

    wall_class: str
    gamma_b0_kg_s: float
    gamma_b1_kg_m_s: float
    source: str
ELASTANCE_PARAMETERS = FrozenDict({  # parameter: its allowed values (io/ranges.py)
    "Ees": closed_range(0.05, 20.0, "mmHg/ml"), "Emin": closed_range(0.001, 2.0, "mmHg/ml"),
    "V0": closed_range(0.0, 200.0, "ml"), "tau1": closed_range(0.01, 1.0, "of the period"),
    "tau2": closed_range(0.01, 1.5, "of the period"), "m1": closed_range(0.1, 50.0, "1"),
    "m2": closed_range(0.1, 100.0, "1"),
})


BED_COLUMNS = (Column("bed", "str", give="one name a bed (a lower-case letter, then a-z 0-9 _)"),
               Column("attach_to", "str", give="the vessel of topology.csv the bed sits on (at its outlet; "
                      "attach_fraction places it along the vessel)"),
               Column("attach_fraction", unit="of the length", required=False, blank_ok=True, minimum=0, maximum=1),
               Column("r1_pa_s_per_ml", unit="Pa s/ml", minimum=0, maximum=1e6),
               Column("r2_pa_s_per_ml", unit="Pa s/ml", minimum=0, maximum=1e6),
               Column("c_ml_per_pa", unit="ml/Pa", minimum=1e-9, maximum=1), Column("source", "str"))


CHOICE_COLUMNS = (Column("choice", "str"), Column("value", "str"), Column("source", "str"))
CHOICES = FrozenDict({"inertance": ("formula2", "womersley"),  # choice -> its values (physics.INERTANCES)
                     "viscous_loss": ("poiseuille", "womersley")})  # womersley: the R || L ladder (physics.viscous_ladder)


def load_choices(path: Path, problems: list[Problem]) -> dict[str, str]:
    """``choices.csv``: named choices of a model's physics (which inertance, which viscous loss),
    each with its reason; Womersley's viscous loss needs his inertance (its ladder matches his
    impedance at the heart rate)."""
    table = read_table(path, CHOICE_COLUMNS, problems)
    unique(table, "choice", problems)
    out: dict[str, str] = {}
    line: dict[str, int] = {}
    for row in table.rows:
        n, name, value = int(row["_row"]), row["choice"], row["value"]
        if unknown_choice(table, n, "choice", name, tuple(CHOICES), "choice", problems) or name is None:
            continue
        if unknown_choice(table, n, "value", value, CHOICES[str(name)], f"value of '{name}'", problems):
            continue
        if value is not None and row["source"] is not None:
            out[str(name)], line[str(name)] = str(value), n
    if out.get("viscous_loss") == "womersley" and out.get("inertance", "formula2") != "womersley" and (
            "inertance" in out or not any(p.file == table.path for p in problems)):
        problems.append(Problem(table.path, "Womersley's viscous loss needs Womersley's inertance (its ladder matches "
                                "his impedance at the heart rate)", line["viscous_loss"], "value", "womersley",
                                allowed=f"poiseuille, or inertance womersley (now {out.get('inertance', 'formula2')})"))
    return out


WALL_CLASS_COLUMNS = (Column("wall_class", "str"), Column("vessels", "str"),
                      Column("gamma_b0_g_per_s", unit="g/s", minimum=0, minimum_inclusive=True, maximum=1e5),
                      Column("gamma_b1_g_cm_per_s", unit="g cm/s", minimum=0, minimum_inclusive=True, maximum=1e5),
                      Column("source", "str"))

def load_walls(path: Path, vessel_names: list[str], problems: list[Problem]) -> dict[str, Wall]:
    """``walls.csv``: wall classes, each naming its vessels (space-separated); every vessel of the
    tree in exactly one class."""
    table = read_table(path, WALL_CLASS_COLUMNS, problems)
    check_name(table, "wall_class", problems)
    unique(table, "wall_class", problems)
    out: dict[str, Wall] = {}
    first: dict[str, int] = {}
    known, like = set(vessel_names), Suggestions(vessel_names)
    for row in table.rows:
        n = int(row["_row"])
        complete = all(row[c] is not None for c in ("wall_class", "gamma_b0_g_per_s", "gamma_b1_g_cm_per_s", "source"))
        wall = Wall(str(row["wall_class"]), float(row["gamma_b0_g_per_s"]) * units.KG_PER_G,
                    float(row["gamma_b1_g_cm_per_s"]) * units.KG_PER_G * units.M_PER_CM, str(row["source"])) \
            if complete else None
        for name in str(row["vessels"] or "").split():
            if known and name not in known:  # no tree read (its problems said already): no vessel is known
                problems.append(Problem(table.path, f"unknown vessel{like(name)}", n, "vessels", name,
                                        allowed="a vessel of the topology"))
            elif name in first:
                problems.append(Problem(table.path, f"vessel '{name}' is in two wall classes (first on row {first[name]})",
                                        n, "vessels", name, allowed="each vessel in one class"))
            else:
                first[name] = n
                if wall is not None:
                    out[name] = wall
    if not any(p.file == table.path for p in problems):
        missing = [v for v in vessel_names if v not in out]
        if missing:
            problems.append(Problem(table.path, "vessels in no wall class: " + ", ".join(missing), column="vessels",
                                    allowed="every vessel of the topology in one class"))
    return out



# Names the circuit gives its own nodes and elements: a vessel or bed may not take one of them,
# nor one that its compartments would turn into one (vessel "veins" has a node "veins_1_mid",
# a node of block veins_1), or its nodes would merge silently with the block's.
RESERVED_NAMES = frozenset(variants.ALL_BLOCK_ROWS + VALVES + (
    "aortic_root", "pulm_root", "arterioles_in", "venules", "left_ventricle_volume", "right_ventricle_volume"))


def reserved_clash(name: str) -> str | None:
    """The block, valve or circuit node name that ``name`` is, or that its compartments would name (None: free)."""
    for r in sorted(RESERVED_NAMES):
        if name == r:
            return r
        if r.startswith(name + "_") and r[len(name) + 1:].split("_")[0].isdigit():
            return r
    return None


def check_namespaces(tree, beds, topology_file: str, beds_file: str, problems: list[Problem]) -> None:
    for v in tree:
        clash = reserved_clash(v.name)
        if clash:
            problems.append(Problem(topology_file, f"vessel name clashes with the circuit's own '{clash}' (its nodes "
                                    "would merge with that block's or valve's)", column="vessel", value=v.name,
                                    allowed="a name that is not a block, valve or circuit node name"))
    names = {v.name for v in tree}
    for b in beds:
        # a vessel's compartments are named <vessel>_<k>: a bed may not take such a name either
        stem = re.match(r"^(.*)_\d+$", b.name)
        clash = reserved_clash(b.name) or (b.name if b.name in names else None) or (
            b.name if stem and stem.group(1) in names else None)
        if clash:
            problems.append(Problem(beds_file, f"bed name clashes with '{clash}'", column="bed", value=b.name,
                                    allowed="a name that is no vessel, block, valve or circuit node name"))


def load_beds(path: Path, vessel_names: list[str], problems: list[Problem]) -> tuple[Bed, ...]:
    table = read_table(path, BED_COLUMNS, problems)
    check_name(table, "bed", problems)
    unique(table, "bed", problems)
    out = []
    known, like = set(vessel_names), Suggestions(vessel_names)
    for row in table.rows:
        n = int(row["_row"])
        if known and row["attach_to"] is not None and row["attach_to"] not in known:  # no tree read: said already
            problems.append(Problem(table.path, f"unknown vessel{like(str(row['attach_to']))}", n,
                                    "attach_to", str(row["attach_to"]), allowed="a vessel of the topology"))
            continue
        if any(row[c] is None for c in ("bed", "attach_to", "r1_pa_s_per_ml", "r2_pa_s_per_ml", "c_ml_per_pa", "source")):
            continue
        out.append(Bed(str(row["bed"]), str(row["attach_to"]),
                       units.resistance_pa_s_per_ml_to_si(float(row["r1_pa_s_per_ml"])),
                       units.resistance_pa_s_per_ml_to_si(float(row["r2_pa_s_per_ml"])),
                       units.compliance_ml_per_pa_to_si(float(row["c_ml_per_pa"])), str(row["source"]),
                       1.0 if row.get("attach_fraction") is None else float(row["attach_fraction"])))
    return tuple(out)


def load_elastance(path: Path, heart_rate_hz: float | None, problems: list[Problem]) -> dict[str, Elastance]:
    table = read_table(path, PARAMETER_COLUMNS[:0] + (Column("chamber", "str"),) + PARAMETER_COLUMNS, problems)
    values: dict[str, dict[str, float]] = {}
    sources: dict[str, list[str]] = {}
    for row in table.rows:
        n, chamber, name = int(row["_row"]), row["chamber"], row["parameter"]
        if unknown_choice(table, n, "chamber", chamber, CHAMBERS, "chamber", problems) or \
                unknown_choice(table, n, "parameter", name, tuple(ELASTANCE_PARAMETERS), "parameter", problems):
            continue
        if any(row[c] is None for c in ("chamber", "parameter", "value", "unit", "source")):
            continue
        v = parameter_value(table, row, ELASTANCE_PARAMETERS[str(name)], problems)
        if v is None:
            continue
        if name in values.setdefault(str(chamber), {}):
            problems.append(Problem(table.path, f"'{name}' given twice for the {chamber} ventricle", n, "parameter",
                                    str(name)))
            continue
        values[str(chamber)][str(name)] = v
        sources.setdefault(str(chamber), []).append(f"{name}: {row['source']}")
    out: dict[str, Elastance] = {}
    for chamber in CHAMBERS:
        got = values.get(chamber, {})
        missing = [k for k in ELASTANCE_PARAMETERS if k not in got]
        if missing:
            if not any(p.file == table.path for p in problems):
                problems.append(Problem(table.path, f"the {chamber} ventricle lacks {', '.join(missing)}",
                                        column="parameter", allowed=", ".join(ELASTANCE_PARAMETERS)))
            continue
        if heart_rate_hz is None:
            continue
        period = 1.0 / heart_rate_hz
        out[chamber] = Elastance(chamber, units.elastance_mmhg_per_ml_to_si(got["Ees"]),
                                 units.elastance_mmhg_per_ml_to_si(got["Emin"]), got["V0"] * units.M3_PER_ML,
                                 got["tau1"] * period, got["tau2"] * period, got["m1"], got["m2"],
                                 "; ".join(sources[chamber]))
    return out
