"""The rest of the loop's tables: ``blood.csv`` and ``model.csv`` (parameters with units and ranges),
``blocks.csv`` (heart chambers, arterioles, capillaries, veins, lungs), ``ventricle_sources.csv`` (the
PWL beats), ``valve_sets.csv`` and ``flow_groups.csv``. Records in SI."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from generator.errors import Problem, suggest
from generator.io.frozen import FrozenDict
from generator.io.ranges import Range, closed_range
from generator.io.csvschema import Column, Table, cell_text, check_name, read_table, unique
from generator.model import units, variants


@dataclass(frozen=True)
class Block:
    """A lumped block outside the arterial tree (heart, periphery, lungs), in SI."""

    name: str
    group: str
    r_pa_s_per_m3: float
    l_pa_s2_per_m3: float
    c_m3_per_pa: float
    source: str


@dataclass(frozen=True)
class Parameter:
    name: str
    value: float
    unit: str
    source: str


@dataclass(frozen=True)
class Beat:
    """One beat of a ventricle's PWL source: (t / period, pressure in mmHg) points."""

    chamber: str
    t_fraction: tuple[float, ...]
    pressure_mmhg: tuple[float, ...]
    source: str


@dataclass(frozen=True)
class Valve:
    name: str
    model: str
    source: str


@dataclass(frozen=True)
class FlowGroup:
    """A group of beds whose flows add up to an organ's share of the output (data/flow_groups.csv)."""

    name: str
    members: tuple[str, ...]  # terminal vessels (their bed) or bed names
    reference_share_percent: float
    source: str
PARAMETER_COLUMNS = (Column("parameter", "str"), Column("value"), Column("unit", "str"),
                     Column("source", "str"))
BLOCK_COLUMNS = (
    Column("block", "str"), Column("group", "str"),
    Column("r_pa_s_per_ml", unit="Pa s/ml", minimum=0, minimum_inclusive=True, maximum=1e5),
    Column("l_pa_s2_per_ml", unit="Pa s2/ml", minimum=0, minimum_inclusive=True, maximum=10),
    Column("c_ml_per_pa", unit="ml/Pa", minimum=1e-7, maximum=100),
    Column("source", "str"),
)
# A block's compliance within its group's range where the column's (up to 100 ml/Pa, for the veins) is no
# longer physical: the whole human systemic arterial tree holds 1-2 ml/mmHg (0.0075-0.015 ml/Pa; Westerhof,
# Lankhaar & Westerhof 2009, the arterial Windkessel); a systemic-arterial block of more than 0.1 ml/Pa
# (13 ml/mmHg, about ten times the whole tree's) is no artery. Measured on the paper model: its arterioles at
# 0.1 ml/Pa stay a circulation (aorta 105 / 97 mmHg), at 0.3 ml/Pa the pulmonary inlet falls to -11.5 mmHg and
# the veins hold -591 ml (generator/simulation/plausibility.py), at 100 ml/Pa the left atrium -98 mmHg.
GROUP_COMPLIANCE = {"systemic_arterial": Range(1e-7, 0.1, False, True, "ml/Pa")}
BEAT_COLUMNS = (Column("chamber", "str"),
                Column("t_fraction", unit="of the period", minimum=0, minimum_inclusive=True, maximum=1),
                Column("pressure_mmhg", unit="mmHg", minimum=-100, minimum_inclusive=True, maximum=400),
                Column("source", "str"))
VALVE_COLUMNS = (Column("valve_set", "str"), Column("valve", "str"), Column("model", "str"),
                 Column("source", "str"))

# Known parameters: unit and allowed range (documented in docs/input-checks.md).
BLOOD_PARAMETERS = FrozenDict({"density": closed_range(500.0, 2000.0, "kg/m3"),
                               "viscosity": closed_range(1e-4, 0.1, "Pa s")})
# the parameters (model.csv) and the blocks (blocks.csv) each variant reads: its own (variants.py)
MODEL_PARAMETERS = variants.PAPER.parameters
VENTRICLE_BLOCKS = ("left_ventricle", "right_ventricle")  # their R column is not used
BLOCK_GROUPS = ("systemic_arterial", "systemic_venous", "pulmonary", "heart")
CHAMBERS = ("left", "right")
# points of one ventricle's beat: each is a breakpoint the simulator steps to in every beat, whatever
# the steps per beat (98 000 rows, under the file caps, kept a run of 100 steps a beat going past 120 s);
# the committed template has 15 a beat
MAX_BEAT_POINTS = 1_000
VALVES = ("aortic", "mitral", "tricuspid", "pulmonary")
VALVE_MODELS = ("SD41", "SD41_EWB", "D120NQ045", "D120NQ_EWB", "QSCH5545", "VALVE_IDEAL")


def unknown_choice(table: Table, n: int, column: str, value, choices, what: str, problems: list[Problem]) -> bool:
    """Append "unknown <what> (did you mean ...)" when ``value`` is given and not one of ``choices``."""
    if value is None or value in choices:
        return False
    problems.append(Problem(table.path, f"unknown {what}{suggest(str(value), choices)}", n, column, str(value),
                            allowed=", ".join(choices)))
    return True


def parameter_value(table: Table, row: dict, spec: Range, problems: list[Problem]) -> float | None:
    """The value of a parameter row checked against its Range (and the range's unit), or None with the
    problem noted."""
    name, n = row["parameter"], int(row["_row"])
    if row["unit"] != spec.unit:
        problems.append(Problem(table.path, f"wrong unit for '{name}'", n, "unit", str(row["unit"]), allowed=spec.unit))
        return None
    value = float(row["value"])
    if not spec.contains(value):
        problems.append(Problem(table.path, f"'{name}' out of range", n, "value", cell_text(row, "value"), spec.unit,
                                spec.text()))
        return None
    return value


def load_parameters(path: Path, known: dict[str, Range],
                    problems: list[Problem]) -> dict[str, Parameter]:
    table = read_table(path, PARAMETER_COLUMNS, problems)
    unique(table, "parameter", problems)
    out: dict[str, Parameter] = {}
    for row in table.rows:
        n, name = int(row["_row"]), row["parameter"]
        if name is None or row["value"] is None or row["unit"] is None or row["source"] is None:
            continue
        if name not in known:
            problems.append(Problem(table.path, f"unknown parameter{suggest(str(name), known)}", n,
                                    "parameter", str(name), allowed=", ".join(known)))
            continue
        value = parameter_value(table, row, known[str(name)], problems)
        if value is None:
            continue
        out[str(name)] = Parameter(str(name), value, known[str(name)].unit, str(row["source"]))
    for name in known:
        if name not in out and not any(p.file == table.path for p in problems):
            problems.append(Problem(table.path, f"parameter '{name}' is missing", column="parameter",
                                    allowed=", ".join(known)))
    return out


def group_compliance_problem(name: str, group: str, c_ml_per_pa: float, file: str = "model change",
                             row: int | None = None) -> Problem | None:
    """A block's compliance outside its group's range (``GROUP_COMPLIANCE``), or None."""
    r = GROUP_COMPLIANCE.get(group)
    if r is None or r.contains(c_ml_per_pa):
        return None
    return Problem(file, f"block '{name}': 'c_ml_per_pa' out of range for a {group.replace('_', ' ')} block "
                   "(GROUP_COMPLIANCE in generator/model/tables/circulation.py)", row, "c_ml_per_pa",
                   f"{c_ml_per_pa:g}", r.unit, r.text())


def load_blocks(path: Path, problems: list[Problem], names: tuple[str, ...],
                variant: "variants.Variant | None" = None) -> dict[str, Block]:
    """The blocks of ``names`` (a variant's ``block_rows``), each exactly once; with ``variant``, a
    non-zero value in a column its circuit does not use (``Variant.block_columns_used``) is refused:
    it would be read and change nothing."""
    table = read_table(path, BLOCK_COLUMNS, problems)
    unique(table, "block", problems)
    out: dict[str, Block] = {}
    for row in table.rows:
        n, name, group = int(row["_row"]), row["block"], row["group"]
        if unknown_choice(table, n, "block", name, names, "block", problems) or \
                unknown_choice(table, n, "group", group, BLOCK_GROUPS, "group", problems):
            continue
        if any(row[c] is None for c in ("block", "group", "r_pa_s_per_ml", "l_pa_s2_per_ml",
                                         "c_ml_per_pa", "source")):
            continue
        if name not in VENTRICLE_BLOCKS and float(row["r_pa_s_per_ml"]) == 0:
            problems.append(Problem(table.path, f"block '{name}' needs a resistance: it is a series element of "
                                    "the loop (only the ventricles have none)", n, "r_pa_s_per_ml",
                                    str(row["r_pa_s_per_ml"]), "Pa s/ml", "> 0"))
            continue
        problem = group_compliance_problem(str(name), str(group), float(row["c_ml_per_pa"]), table.path, n)
        if problem:
            problems.append(problem)
            continue
        if variant is not None and _unused_columns(table, row, variant, problems):
            continue
        out[str(name)] = Block(
            str(name), str(group),
            units.resistance_pa_s_per_ml_to_si(float(row["r_pa_s_per_ml"])),
            units.inertance_pa_s2_per_ml_to_si(float(row["l_pa_s2_per_ml"])),
            units.compliance_ml_per_pa_to_si(float(row["c_ml_per_pa"])),
            str(row["source"]))
    if not any(p.file == table.path for p in problems):
        for name in names:
            if name not in out:
                problems.append(Problem(table.path, f"block '{name}' is missing", column="block"))
    return out


def _unused_columns(table: Table, row: dict, variant: "variants.Variant", problems: list[Problem]) -> bool:
    """Note a non-zero value in a block column that the variant's circuit does not use; whether any."""
    used = variant.block_columns_used(str(row["block"]))
    found = False
    for column in ("r_pa_s_per_ml", "l_pa_s2_per_ml", "c_ml_per_pa"):
        if column not in used and float(row[column]) != 0:
            problems.append(Problem(table.path, f"block '{row['block']}' has no {variants.BLOCK_ELEMENT[column]} "
                                    f"element in the {variant.name} model's circuit: '{column}' would change "
                                    "nothing", int(row["_row"]), column, f"{float(row[column]):g}", allowed="0"))
            found = True
    return found


def load_beats(path: Path, problems: list[Problem]) -> dict[str, Beat]:
    table = read_table(path, BEAT_COLUMNS, problems)
    points: dict[str, list[tuple[float, float, int]]] = {}
    sources: dict[str, str] = {}
    for row in table.rows:
        n, chamber = int(row["_row"]), row["chamber"]
        if chamber is not None and chamber not in CHAMBERS:
            problems.append(Problem(table.path, f"unknown chamber{suggest(str(chamber), CHAMBERS)}", n,
                                    "chamber", str(chamber), allowed=", ".join(CHAMBERS)))
            continue
        if chamber is None or row["t_fraction"] is None or row["pressure_mmhg"] is None:
            continue
        points.setdefault(str(chamber), []).append((float(row["t_fraction"]), float(row["pressure_mmhg"]), n))
        sources.setdefault(str(chamber), str(row["source"]))
    out: dict[str, Beat] = {}
    for chamber in CHAMBERS:
        pts = points.get(chamber, [])
        if not pts:
            if not any(p.file == table.path for p in problems):
                problems.append(Problem(table.path, f"no points for the {chamber} ventricle", column="chamber"))
            continue
        if len(pts) > MAX_BEAT_POINTS:
            problems.append(Problem(table.path, f"too many points in the {chamber} beat: each is a breakpoint the "
                                    "simulator steps to in every beat", pts[MAX_BEAT_POINTS][2], "t_fraction",
                                    f"{len(pts)} points", allowed=f"at most {MAX_BEAT_POINTS} a beat (MAX_BEAT_POINTS "
                                    "in generator/model/tables/circulation.py)"))
            continue
        bad = False
        for (t0, _, _), (t1, _, n1) in zip(pts, pts[1:]):
            if t1 <= t0:
                problems.append(Problem(table.path, f"t_fraction must increase within the {chamber} beat",
                                        n1, "t_fraction", f"{t1:g}", allowed=f"> {t0:g}"))
                bad = True
        if pts[0][0] != 0.0 or pts[-1][0] != 1.0:
            problems.append(Problem(table.path, f"the {chamber} beat must start at t_fraction 0 and end at 1",
                                    pts[0][2], "t_fraction", f"{pts[0][0]:g}..{pts[-1][0]:g}", allowed="0 ... 1"))
            bad = True
        elif pts[0][1] != pts[-1][1]:
            problems.append(Problem(table.path, f"the {chamber} beat must end where it starts (periodic)",
                                    pts[-1][2], "pressure_mmhg", f"{pts[-1][1]:g}", "mmHg", f"{pts[0][1]:g}"))
            bad = True
        if not bad:
            out[chamber] = Beat(chamber, tuple(p[0] for p in pts), tuple(p[1] for p in pts), sources[chamber])
    return out


def load_valve_sets(path: Path, problems: list[Problem]) -> dict[str, dict[str, Valve]]:
    table = read_table(path, VALVE_COLUMNS, problems)
    check_name(table, "valve_set", problems)
    out: dict[str, dict[str, Valve]] = {}
    for row in table.rows:
        n, vset, valve, model = int(row["_row"]), row["valve_set"], row["valve"], row["model"]
        if unknown_choice(table, n, "valve", valve, VALVES, "valve", problems) or \
                unknown_choice(table, n, "model", model, VALVE_MODELS, "diode model", problems):
            continue
        if vset is None or valve is None or model is None or row["source"] is None:
            continue
        if valve in out.get(str(vset), {}):
            problems.append(Problem(table.path, f"valve '{valve}' given twice in set '{vset}'", n, "valve",
                                    str(valve)))
            continue
        out.setdefault(str(vset), {})[str(valve)] = Valve(str(valve), str(model), str(row["source"]))
    for vset, valves in out.items():
        missing = [v for v in VALVES if v not in valves]
        if missing:
            problems.append(Problem(table.path, f"valve set '{vset}' lacks {', '.join(missing)}",
                                    column="valve", allowed=", ".join(VALVES)))
    return out
GROUP_COLUMNS = (Column("group", "str"), Column("members", "str"),
                 Column("reference_share_percent", unit="%", minimum=0, maximum=100), Column("source", "str"))


def load_flow_groups(path: Path, names: set[str], problems: list[Problem]) -> tuple[FlowGroup, ...]:
    """Groups of beds (reference data for the flow shares); a group naming a vessel that the tree
    does not have is left out, as it belongs to another tree."""
    table = read_table(path, GROUP_COLUMNS, problems)
    check_name(table, "group", problems)
    unique(table, "group", problems)
    out = []
    for row in table.rows:
        if any(row[c] is None for c in ("group", "members", "reference_share_percent", "source")):
            continue
        members = tuple(str(row["members"]).split())
        # a group whose vessels the tree does not have (another data set's tree) is left out
        if any(m not in names for m in members if not m.endswith("_bed")):
            continue
        out.append(FlowGroup(str(row["group"]), members, float(row["reference_share_percent"]), str(row["source"])))
    return tuple(out)
