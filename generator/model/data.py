"""Data files -> validated records in SI. All input problems are collected here.

Files (``data/`` by default; each row has a ``source``):
    vessels.csv          Table 1 of the paper, verbatim, one row per table row
    topology.csv         the 36-vessel body tree: vessel, parent, properties_of
    blood.csv            density and viscosity
    blocks.csv           heart chambers, arterioles, capillaries, veins, lungs
    model.csv            heart rate, stressed volume, initial-state guesses
    convention.csv       optional: the unit convention the folder's numbers are meant in (a tree folder's)
    ventricle_sources.csv one beat of each ventricle's PWL source
    valve_sets.csv       which diode model each valve uses, per named set
    (physiological overlay, data/physiological/: beds, elastance, choices, geometry, wave_speeds,
    walls, flow_groups, artery_flows, targets: docs/physiological-model.md)

Every loader returns records in SI units (m, m^2, Pa, Pa s/m^3, ...) and raises
one InputError listing every problem found (file, row, column, value, unit and
allowed range), never a partial result. The loaders live by what they read:
``tables/tree.py`` (vessels, topology, geometry, wave speeds), ``tables/circulation.py``
(blood, model parameters, blocks, beats, valve sets, flow groups), ``tables/overlay.py`` (the
physiological overlay's beds, elastance, choices, walls), ``tables/targets.py`` (the paper's
targets), ``periodic_state.py`` (the stored states); this module holds ``DataSet`` and ``load``,
which reads a data folder and its overlay through them (and names them all, for its callers).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io.frozen import frozen
from generator.model import provenance, variants
from generator.model.tables.tree import (  # noqa: F401 (the records and loaders, by what they read)
    RADIUS_TOLERANCE, ROOT_VESSEL, VesselRow, Vessel, VESSEL_COLUMNS, TOPOLOGY_COLUMNS, load_vessels,
    load_topology, GEOMETRY_COLUMNS, MAX_TAPER, apply_geometry, WAVE_SPEED_COLUMNS, apply_wave_speeds,
    row_wave_speed, CONVENTION_FILE, CONVENTION_COLUMNS, load_convention,
)
from generator.model.tables.circulation import (  # noqa: F401 (the records and loaders, by what they read)
    Block, Parameter, Beat, Valve, FlowGroup, PARAMETER_COLUMNS, BLOCK_COLUMNS, BEAT_COLUMNS, VALVE_COLUMNS,
    BLOOD_PARAMETERS, MODEL_PARAMETERS, VENTRICLE_BLOCKS, BLOCK_GROUPS, CHAMBERS, VALVES, VALVE_MODELS,
    unknown_choice, parameter_value, load_parameters, load_blocks, load_beats, load_valve_sets, GROUP_COLUMNS,
    load_flow_groups, GROUP_COMPLIANCE, group_compliance_problem,
)
from generator.model.tables.overlay import (  # noqa: F401 (the records and loaders, by what they read)
    Bed, Elastance, Wall, ELASTANCE_PARAMETERS, BED_COLUMNS, CHOICE_COLUMNS, CHOICES, load_choices,
    WALL_CLASS_COLUMNS, load_walls, RESERVED_NAMES, check_namespaces, load_beds, load_elastance,
)
from generator.model.tables.targets import (  # noqa: F401 (the records and loaders, by what they read)
    Target, TARGET_COLUMNS, load_targets,
)
from generator.model.periodic_state import (  # noqa: F401 (the records and loaders, by what they read)
    STATE_DIR, STATE_UNITS, STATE_COLUMNS, ELEMENT_NAME, load_periodic_states,
)

DATA_DIR = resources.DATA_DIR
# The files of the circulation beyond the arterial tree (blood, heart, lumped blocks, valves, the model's
# parameters and choices): a data folder that lacks one (a tree folder, docs/trees.md: its vessels.csv and
# topology.csv, a physiological/beds.csv) takes the shipped one (the variant's overlay's, else data/'s).
# Files that name vessels or beds (geometry, wave speeds, walls, flow groups, targets, stored states)
# are never taken from elsewhere: they belong to Table 1's tree.
SHARED_FILES = ("blood.csv", "blocks.csv", "model.csv", "valve_sets.csv", "ventricle_sources.csv", "elastance.csv",
                "choices.csv")


@dataclass(frozen=True)
class DataSet:
    """Everything the data files say, validated, in SI; no circuit choices, no scenario.
    Immutable all the way down: its mappings are read-only (``io.frozen.FrozenDict``, made so when
    it is made, whatever it was given), its sequences tuples, its records frozen dataclasses; a
    changed model is a new DataSet (``dataclasses.replace``, through ``Model.with_*``)."""

    vessels: tuple[Vessel, ...]  # anatomical order of topology.csv
    density_kg_m3: float
    viscosity_pa_s: float
    blocks: dict[str, Block]
    parameters: dict[str, Parameter]
    beats: dict[str, Beat]
    valve_sets: dict[str, dict[str, Valve]]
    files: dict[str, str] = field(default_factory=dict)
    variant: variants.Variant = variants.PAPER  # which model these data make (the overlay decides)
    inertance: str = "formula2"  # formula2 (the paper's 9 rho l / 4 A) or womersley (physics.womersley_inertance)
    viscous_loss: str = "poiseuille"  # poiseuille (formula 1 at every frequency) or womersley (physics.viscous_ladder)
    walls: dict[str, Wall] = field(default_factory=dict)  # vessel -> its wall model (none: elastic)
    beds: tuple[Bed, ...] = ()
    elastance: dict[str, Elastance] = field(default_factory=dict)
    flow_groups: tuple[FlowGroup, ...] = ()
    # stored periodic steady states by netlist name (paper, consistent, physiological): element
    # name -> IC (V across a capacitor, A through an inductor, in that netlist's convention)
    periodic_states: dict[str, dict[str, float]] = field(default_factory=dict)
    # (role, SHA-256) of every file read, taken as they were read (``provenance``: the fingerprint's data)
    file_sha256: tuple[tuple[str, str], ...] = ()
    # the unit convention the folder's numbers are meant in (its convention.csv, docs/trees.md; None: it names
    # none): the model's convention where its caller gives none and its variant allows it (``default_convention``)
    convention: str | None = None

    def __post_init__(self) -> None:
        for name in _CONTAINERS:
            value = getattr(self, name)
            fixed = frozen(tuple(value) if isinstance(value, list) else value)
            if fixed is not value:
                object.__setattr__(self, name, fixed)

    @cached_property
    def _tree(self) -> tuple[dict[str, Vessel], dict[str, list[str]], list[str]]:
        """The tree's index, made once (in one pass): vessel by name, children by name, the terminal
        vessels; a lookup per vessel of the build is then constant, not a scan of the tree."""
        by_name = {v.name: v for v in self.vessels}
        children: dict[str, list[str]] = {}
        for v in self.vessels:
            if v.parent is not None:
                children.setdefault(v.parent, []).append(v.name)
        return by_name, children, [v.name for v in self.vessels if v.name not in children]

    @property
    def default_convention(self) -> str:
        """The convention of a model of these data whose caller names none: the folder's (``convention``) where
        the variant allows it, else the variant's own (the physiological model has only ``consistent``)."""
        return self.convention if self.convention in self.variant.conventions else self.variant.default_convention

    def vessel(self, name: str) -> Vessel:
        return self._tree[0][name]  # KeyError for an unknown name

    def children(self, name: str) -> list[str]:
        return list(self._tree[1].get(name, []))

    def terminal_vessels(self) -> list[str]:
        return list(self._tree[2])

    def is_terminal(self, name: str) -> bool:
        return name in self._tree[0] and name not in self._tree[1]

    def root_vessel(self) -> str:
        """The tree's root: its one vessel without a parent (the vessel the aortic valve feeds; Table 1's
        ``asc_aorta``, a user tree's by any name, docs/trees.md)."""
        return next(v.name for v in self.vessels if v.parent is None)

    @cached_property
    def _beds_by_vessel(self) -> dict[str, list[Bed]]:
        out: dict[str, list[Bed]] = {}
        for b in self.beds:
            out.setdefault(b.attach_to, []).append(b)
        return out

    def beds_at(self, vessel: str) -> list[Bed]:
        """The beds attached to ``vessel``, in the order of beds.csv (an index made once)."""
        return list(self._beds_by_vessel.get(vessel, []))


_CONTAINERS = ("vessels", "blocks", "parameters", "beats", "valve_sets", "files", "walls", "beds", "elastance",
               "flow_groups", "periodic_states")  # DataSet's fields that hold more than one value


def _find(name: str, over: Path | None, data_dir: Path, variant: variants.Variant) -> Path:
    """Where a data file is read: the overlay's, else the data folder's; one of ``SHARED_FILES`` that both
    lack, the shipped one (the variant's shipped overlay's, else data/'s); else the data folder's name
    (whose absence the loader reports)."""
    shipped = (variant.overlay_dir(DATA_DIR), DATA_DIR) if name in SHARED_FILES else ()
    for folder in (over, data_dir) + shipped:
        if folder is not None and (folder / name).exists():
            return folder / name
    return data_dir / name


def _beds(path: Path, tree, problems: list[Problem]) -> tuple[Bed, ...]:
    """The physiological model's beds.csv: a bed on every terminal vessel; a tree of one's own without the
    file told what to give (docs/trees.md)."""
    parents = {v.parent for v in tree}
    if not path.exists():
        terminals = sorted({v.name for v in tree} - parents)
        problems.append(Problem(str(path), "no such file: the physiological model needs a three-element "
                                f"Windkessel bed (R1, R2, C) on every terminal vessel ({', '.join(terminals[:5])}"
                                f"{' ...' if len(terminals) > 5 else ''}), in the format of the shipped "
                                "data/physiological/beds.csv (docs/trees.md); or --model paper, which needs none"))
        return ()
    beds = load_beds(path, [v.name for v in tree], problems)
    attached = {b.attach_to for b in beds}
    bare = [v.name for v in tree if v.name not in parents and v.name not in attached]
    if bare and not any(q.file == str(path) for q in problems):  # the first one (one scan)
        problems.append(Problem(str(path), f"terminal vessel '{bare[0]}' has no bed",
                                column="attach_to", allowed="one bed per terminal vessel at least"))
    return beds


def load(data_dir: Path | str = DATA_DIR, *, overlay: Path | str | None = None, vessels: Path | str | None = None,
         topology: Path | str | None = None, variant: variants.Variant | None = None) -> DataSet:
    """Load and validate every data file; raise one InputError listing all problems.

    ``overlay``: a folder whose files replace those of ``data_dir`` of the same name and add
    the physiological model's own (``beds.csv``, ``elastance.csv``, ``choices.csv``, ``geometry.csv``,
    ``wave_speeds.csv``, ``walls.csv``); a folder with ``beds.csv`` makes the physiological model."""
    data_dir = Path(data_dir)
    over = Path(overlay) if overlay is not None else None

    variant = variant or variants.of_overlay(over)

    def find(name: str) -> Path:
        return _find(name, over, data_dir, variant)

    files = {
        "vessels": Path(vessels) if vessels else find("vessels.csv"),
        "topology": Path(topology) if topology else find("topology.csv"),
        "blood": find("blood.csv"),
        "blocks": find("blocks.csv"),
        "model": find("model.csv"),
        "valves": find("valve_sets.csv"),
    }
    if variant.vessel_beds:
        files["beds"] = over / "beds.csv"
    if variant.elastance_ventricles:
        files["elastance"] = find("elastance.csv")
    else:
        files["beats"] = find("ventricle_sources.csv")
    for name in variant.optional_files:  # the variant's own files, where its overlay has them
        if (over / name).exists() or (name in SHARED_FILES and find(name).exists()):
            files[name.removesuffix(".csv")] = find(name)
    problems: list[Problem] = []
    convention = None
    if (data_dir / CONVENTION_FILE).exists():  # the folder's own: never an overlay's, never the shipped data's
        files["convention"] = data_dir / CONVENTION_FILE
        convention = load_convention(files["convention"], problems)
    rows, row_names = load_vessels(files["vessels"], problems)
    blood = load_parameters(files["blood"], BLOOD_PARAMETERS, problems)
    blocks = load_blocks(files["blocks"], problems, variant.block_rows, variant)
    params = load_parameters(files["model"], variant.parameters, problems)
    choices = load_choices(files["choices"], problems) if "choices" in files else {}
    inertance = choices.get("inertance", "formula2")
    viscous_loss = choices.get("viscous_loss", "poiseuille") if inertance == "womersley" else "poiseuille"
    if "geometry" in files:
        rows = apply_geometry(files["geometry"], rows, problems, row_names)
    if "wave_speeds" in files and "density" in blood and "viscosity" in blood and "heart_rate" in params:
        rows = apply_wave_speeds(files["wave_speeds"], rows, row_wave_speed(
            blood["density"].value, blood["viscosity"].value, params["heart_rate"].value, inertance), problems, row_names)
    tree = load_topology(files["topology"], rows, row_names, str(files["vessels"]), problems)
    valve_sets = load_valve_sets(files["valves"], problems)
    beats: dict[str, Beat] = {}
    beds: tuple[Bed, ...] = ()
    elastance: dict[str, Elastance] = {}
    if variant.vessel_beds:
        beds = _beds(files["beds"], tree, problems)
    if variant.elastance_ventricles:
        hr = params["heart_rate"].value if "heart_rate" in params else None
        elastance = load_elastance(files["elastance"], hr, problems)
    else:
        beats = load_beats(files["beats"], problems)
    walls = load_walls(files["walls"], [v.name for v in tree], problems) if "walls" in files else {}
    check_namespaces(tree, beds, str(files["topology"]), str(files.get("beds", "")), problems)
    groups: tuple[FlowGroup, ...] = ()
    if find("flow_groups.csv").exists():
        files["groups"] = find("flow_groups.csv")
        groups = load_flow_groups(files["groups"], {v.name for v in tree} | {b.name for b in beds}, problems)
    states = {}
    if find(STATE_DIR).is_dir():
        files["periodic_state"] = find(STATE_DIR)
        states = load_periodic_states(files["periodic_state"], problems)
    if problems:
        raise InputError(problems)
    return DataSet(tuple(tree), blood["density"].value, blood["viscosity"].value, blocks, params, beats,
                   valve_sets, {k: str(v) for k, v in files.items()},
                   variant, inertance, viscous_loss, walls, beds, elastance, groups,
                   states, tuple((k, provenance.sha256_of(v)) for k, v in sorted(files.items())), convention)


def read_by_pattern(data_dir: Path | str = DATA_DIR) -> dict[Path, str]:
    """The folders of a data folder whose files a model reads by their presence, not by a name it was
    given (folder -> which files and why): its periodic-state folder (every ``*.csv`` in it is a stored
    state), each model's overlay (a ``*.csv`` there named as a data file replaces the data folder's) and
    the overlay's own periodic-state folder (read in place of the data folder's once it exists). A file
    written there becomes an input of the next run on the data folder (``generator.io.outputs``)."""
    data_dir = Path(data_dir)
    state = "every *.csv in it is read as a stored periodic state"
    out = {data_dir / STATE_DIR: ("*.csv", f"the data folder's {STATE_DIR}/ ({state})")}
    for v in variants.VARIANTS.values():
        over = v.overlay_dir(data_dir)
        if over is not None:
            out[over] = ("*.csv", f"the {v.name} model's overlay (a CSV file there named as a data file "
                                  "replaces the data folder's)")
            out[over / STATE_DIR] = ("*.csv", f"the {v.name} model's {STATE_DIR}/ (read in place of the data "
                                              f"folder's once it exists; {state})")
    return out
