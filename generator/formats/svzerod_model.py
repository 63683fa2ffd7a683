"""svZeroDSolver's configuration read as a hemospice tree (``hemospice import --format svzerod FILE --tree
DIR``, ``hs.from_svzerod``; docs/svzerod.md, "Import into a model"); ``svzerod_tree`` writes its folder.

The network ``svzerod.to_tree`` reads (``BloodVessel``\\ s, junctions, ``RCR`` outlets) becomes the vessels,
topology and beds of a folder that ``Model.load(DIR)`` and ``--data DIR`` take (docs/trees.md):

* a vessel: its geometry inverted from its R, L and C (``svzerod_inversion``): formulas (1) R = 8 pi mu l / A^2
  and (3) C = 3 pi l r^3 / (2 E h) of ``model.physics`` and the inertance law of the file's L (``paper``:
  formula (2), L = 9 rho l / (4 A); ``poiseuille``: rho l / A; ``womersley``: the physiological model's), with
  rho and mu of the shipped ``data/blood.csv`` and E Table 1's modulus of the ascending aorta (0.4 MPa);
* hemospice's own compartments ``<vessel>_1`` ... ``<vessel>_n`` (a chain with no branch between them)
  merge back into one vessel ``<vessel>`` (R, L, C summed); other vessels keep their names, made legal;
* its parent: the vessel that ends where it starts; the root: the vessel at the inflow;
* an ``RCR`` outlet: a bed of ``physiological/beds.csv`` (R1 = Rp, C, R2 = Rd) on the vessel that ends at its
  node, or along a merged vessel (``attach_fraction``: the inverted lengths of its compartments before the
  node over all); an outlet where several terminal vessels end (the paper model's periphery) is left to
  the paper model's own arterioles and capillaries, its values beside theirs in the README;
* ``physiological/model.csv``: the shipped one with both bed scales 1 (the outlets as the file gives them);
* a README naming the file (its SHA-256), what was merged and renamed and what was not imported (the
  inflow, every outlet's Pd, stenosis coefficients).

A hemospice export of a paper-convention model holds its inductances as its deck simulates them (1e-9 of
formula (2)'s, ``open_tree``); the file says so (``hemospice.convention``) and the import undoes the label,
so the geometry is Table 1's again and ``Model.load(DIR)`` in that convention simulates the file's values.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io.files import number
from generator.formats import svzerod, svzerod_shape
from generator.formats.svzerod_inversion import Law, invert
from generator.formats.svzerod_inversion import law as inertance_law
from generator.model import units
from generator.model.tables.overlay import reserved_clash
from generator.netlist import open_tree

MODULUS_VESSEL = "asc_aorta"  # E of every imported vessel: Table 1's modulus of this vessel (data/vessels.csv)
PHYSICAL = "consistent"  # the convention whose inductances are formula (2)'s, as svZeroDSolver files hold them
COMPARTMENT = re.compile(r"^(.+)_([1-9][0-9]*)$")


@dataclass(frozen=True)
class Shipped:
    """The values the inversion takes from the shipped data (SI) and where they are written."""

    density: float
    viscosity: float
    modulus: float
    periphery_c: float  # the paper model's arterioles' C and their and the capillaries' R (blocks.csv)
    periphery_r: float
    heart_rate_hz: float = 0.0  # the shipped model.csv's, which the tree's folder keeps


def shipped() -> Shipped:
    from generator.model import data

    ds = data.load(resources.DATA_DIR)
    blocks = ds.blocks
    return Shipped(ds.density_kg_m3, ds.viscosity_pa_s, ds.vessel(MODULUS_VESSEL).properties.modulus_pa,
                   blocks["arterioles"].c_m3_per_pa, blocks["arterioles"].r_pa_s_per_m3 + blocks["capillaries"].r_pa_s_per_m3,
                   ds.parameters["heart_rate"].value)


@dataclass
class Vessel:
    """One vessel of the tree: its compartments (segments of the file) in order, their sums (SI)."""

    name: str
    parts: list[open_tree.Segment]
    parent: str | None = None
    beds: list[tuple[str, float]] = field(default_factory=list)  # (outlet name, attach fraction)

    @property
    def inlet(self) -> str:
        return self.parts[0].inlet

    @property
    def outlet(self) -> str:
        return self.parts[-1].outlet

    def total(self, attr: str) -> float:
        return sum(getattr(p, attr) for p in self.parts)


def _chains(segments: list[open_tree.Segment]) -> list[tuple[list[open_tree.Segment], bool]]:
    """Segments grouped into vessels, each with whether it is hemospice's compartments of one vessel:
    ``<v>_1`` ... ``<v>_n`` in series through nodes where only they meet (a bed may branch off there)
    merge; every other segment alone, in the file's order."""
    into: dict[str, int] = {}
    out_of: dict[str, int] = {}
    for s in segments:
        into[s.outlet] = into.get(s.outlet, 0) + 1
        out_of[s.inlet] = out_of.get(s.inlet, 0) + 1
    groups: dict[str, dict[int, open_tree.Segment]] = {}
    for s in segments:
        m = COMPARTMENT.match(s.name)
        if m:
            groups.setdefault(m.group(1), {})[int(m.group(2))] = s
    chained: dict[str, list[open_tree.Segment]] = {}
    for base, parts in groups.items():
        order = [parts.get(k) for k in range(1, len(parts) + 1)]
        if None in order:
            continue
        if all(a.outlet == b.inlet and into[a.outlet] == 1 and out_of[a.outlet] == 1 for a, b in zip(order, order[1:])):
            chained[order[0].name] = order
    members = {s.name for chain in chained.values() for s in chain}
    out = []
    for s in segments:
        if s.name in chained:
            out.append((chained[s.name], True))
        elif s.name not in members:
            out.append(([s], False))
    return out


def _legal(name: str, taken: set[str], stems: frozenset[str] = frozenset()) -> tuple[str, str]:
    """``name`` as a hemospice name (lower case, a letter then up to 39 of a-z 0-9 _; not a block's, valve's or
    circuit node's name, nor one its compartments would turn into one: ``tables.overlay.reserved_clash``),
    unique among ``taken`` (which it joins), not ``<stem>_<k>`` of a name among ``stems`` (a bed's name may not be a
    vessel's compartment), and why it changed ('' when it did not)."""
    base = re.sub(r"[^a-z0-9_]", "_", name.lower())
    if not base or not base[0].isalpha():
        base = f"v_{base}"
    base = base[:40]
    why = "" if base == name else "not a hemospice name (lower case, a letter then up to 39 of a-z 0-9 _)"
    candidate, k = base, 2
    def compartment(c: str) -> bool:
        m = COMPARTMENT.match(c)
        return bool(m) and m.group(1) in stems

    while candidate in taken or reserved_clash(candidate) or compartment(candidate):
        why = why or (f"a name of the loop's circuit ({reserved_clash(candidate)})" if reserved_clash(candidate)
                      else "a compartment's name of a vessel" if compartment(candidate)
                      else "the name of another vessel or bed")
        suffix = f"_{k}"
        candidate, k = base[:40 - len(suffix)] + suffix, k + 1
    taken.add(candidate)
    return candidate, why


@dataclass
class Imported:
    """What the import read and makes of it, before anything is written."""

    source: str  # the file's name
    sha256: str
    convention: str
    label: float  # the factor the file's L carry over formula (2)'s (1, or the paper convention's 1e-9)
    config: dict
    tree: open_tree.OpenTree
    vessels: list[Vessel]
    renames: list[tuple[str, str, str]]  # (file's name, hemospice's name, why)
    shared: list[open_tree.Outlet]  # outlets where several terminal vessels end (the paper model's periphery)
    bed_names: dict[str, str]  # outlet -> bed name
    ids: dict[str, int]  # the file's vessel name -> its vessel_id
    blood: Shipped
    law: Law  # the inertance law the vessels are inverted by (svzerod_inversion)


def _zero_problems(tree: open_tree.OpenTree, config: dict, source: str) -> list[Problem]:
    """A vessel whose R, L or C is not > 0 (zero, negative or missing from the file: each said as it is)."""
    written = {v.get("vessel_name"): v.get("zero_d_element_values", {}) for v in config["vessels"]}
    ids = {v.get("vessel_name"): v.get("vessel_id") for v in config["vessels"]}
    out = []
    for s in (s for s in tree.segments if s.name in ids):  # a junction's own segments: _beyond_a_tree
        bad = [(k, key) for k, key, v in (("R", "R_poiseuille", s.r), ("L", "L", s.l), ("C", "C", s.c)) if not v > 0]
        if bad:
            values = written.get(s.name, {})
            said = [f"{k} = {number(values[key])}" if key in values else f"no {key}" for k, key in bad]
            why = "= 0" if all(values.get(key) == 0 for _, key in bad) else "not > 0"
            out.append(Problem(f"svZeroDSolver file {source}, vessel {ids.get(s.name)} ({s.name})",
                               f"{' and '.join(k for k, _ in bad)} {why}: no geometry gives it (formulas (1)-(3) need "
                               "R, L and C > 0); the deck import (without --tree) still works for it",
                               value=", ".join(said), allowed="R_poiseuille, L and C all > 0"))
    return out


def _outlet_problems(tree: open_tree.OpenTree, source: str) -> list[Problem]:
    return [Problem(f"svZeroDSolver file {source}, boundary condition {o.name}",
                    "only RCR outlets become beds (three-element Windkessels) of a tree; the deck import (without --tree) "
                    "still works for it", value=_outlet_kind(o), allowed="RCR with Rp >= 0, C > 0, Rd > 0")
            for o in tree.outlets if not isinstance(o, open_tree.Outlet) or not (o.c > 0 and o.rd > 0)]


def _outlet_kind(o) -> str:
    if isinstance(o, open_tree.Outlet):
        return "RESISTANCE or PRESSURE"
    return "CORONARY" if isinstance(o, open_tree.Coronary) else type(o).__name__


# what a tree folder holds of an OpenTree: every other field of it must be empty (a further source, a
# block, or whatever else a later reader adds: a tree is fed by hemospice's heart at its root; an initial state
# is dropped, listed in the README: hemospice simulates to its own periodic steady state)
TREE_FIELDS = {"model_name", "root", "segments", "outlets", "inflow_time_s", "inflow_m3_s", "approximations",
               "inflow_pressure_pa", "initial"}


def _beyond_a_tree(tree: open_tree.OpenTree, ids: dict[str, int], source: str) -> list[Problem]:
    """A vessel of another layout than svZeroDSolver's BloodVessel (CRL, RC), a further source (a second
    inflow, a time-varying outlet) or any other part of the network a tree folder cannot hold."""
    where = f"svZeroDSolver file {source}"
    out = [Problem(f"{where}, vessel {ids.get(s.name)} ({s.name})", f"a {s.layout} vessel has no tube of formulas "
                   "(1)-(3) (its C is not between its R and L); the deck import (without --tree) still works for it",
                   value=s.layout, allowed="BloodVessel") for s in tree.segments if s.layout]
    out += [Problem(f"{where}, junction {s.vessel} ({s.name})", "a BloodVesselJunction's outlet has its own R and L: a "
                    "tree's junctions have none (each vessel starts where its parent ends); the deck import (without "
                    "--tree) still works for it", value="BloodVesselJunction", allowed="NORMAL_JUNCTION")
            for s in tree.segments if s.name not in ids]
    for f in dataclasses.fields(tree):
        value = getattr(tree, f.name)
        if f.name not in TREE_FIELDS and value:
            names = ", ".join(sorted({getattr(v, "element", getattr(v, "name", str(v))) for v in value}))
            out.append(Problem(f"{where}: {f.name}", "a tree folder is fed by hemospice's heart at its root alone: no "
                               "second inflow, time-varying outlet or other block; the deck import (without --tree) "
                               "still works for it", value=names, allowed="one inflow at the root, RCR outlets"))
    return out


def _convention(config: dict, convention: str | None) -> tuple[str, float]:
    """The convention of the file's inductances (given, else the file's ``hemospice.convention``, else physical)
    and its label: the factor its deck's L carry over formula (2)'s (1; the paper convention's 1e-9)."""
    name = convention if convention is not None else config.get("hemospice", {}).get("convention", PHYSICAL)
    return name, units.convention(name).henry_per_si / units.convention(PHYSICAL).henry_per_si


def convention_hint(config: dict, convention: str, source: str) -> list[Problem]:
    """[] unless the inductances were read in another convention than the file's own (its ``hemospice.convention``,
    else physical): then one problem saying that is the likely cause of the problems after it."""
    given = config.get("hemospice", {}).get("convention") if isinstance(config.get("hemospice"), dict) else None
    own = given if given in units.CONVENTIONS else PHYSICAL
    if convention == own:
        return []
    says = (f"says its L are meant in the {own} convention (hemospice.convention)" if given is not None else
            "holds physical L (it has no hemospice.convention: svZeroDSolver's files hold them so, the consistent "
            "convention)")
    factor = units.convention(own).henry_per_si / units.convention(convention).henry_per_si
    return [Problem(f"svZeroDSolver file {source}", f"its inductances were read in the {convention} convention "
                    f"(--convention {convention}: each L taken as {units.power_of_ten(factor)} times what the file "
                    f"means), but the file {says}: the likely cause of the problems below; import it without "
                    "--convention", value=convention, allowed=f"{own} (the file's), or no --convention")]


def read(config: dict, source: str, sha256: str, convention: str | None = None, law: str | None = None) -> Imported:
    """The tree of a configuration (``svzerod.to_tree``), its vessels merged and named, its problems raised
    together (a zero R, L or C; an outlet no bed can be; a network that is no tree; a vessel the inertance law
    ``law`` (``svzerod_inversion.law``) has no tube for)."""
    if problems := svzerod_shape.problems(config, source):
        raise InputError(problems)
    tree = svzerod.to_tree(config)
    conv, label = _convention(config, convention)
    how = inertance_law(config, law, tree.period_s)
    if label != 1.0:  # the paper label undone: formula (2)'s inductance again
        tree = dataclasses.replace(tree, segments=tuple(dataclasses.replace(s, l=s.l / label) for s in tree.segments))
    ids = {v["vessel_name"]: v["vessel_id"] for v in config["vessels"]}
    problems = _zero_problems(tree, config, source) + _outlet_problems(tree, source) + _beyond_a_tree(tree, ids, source)
    if problems:
        raise InputError(problems)
    taken: set[str] = set()
    vessels, renames = [], []
    for chain, merged in _chains(list(tree.segments)):
        wanted = COMPARTMENT.match(chain[0].name).group(1) if merged else chain[0].name
        name, why = _legal(wanted, taken)
        if why:
            renames.append((wanted, name, why))
        vessels.append(Vessel(name, chain))
    imported = Imported(source, sha256, conv, label, config, tree, vessels, renames, [], {}, ids, shipped(), how)
    if problems := _law_problems(imported):
        raise InputError(convention_hint(config, conv, source) + problems)
    _connect(imported)
    return imported


def _law_problems(imp: Imported) -> list[Problem]:
    """A vessel (or compartment) whose L / R no tube of the inertance law gives (womersley: no root)."""
    out = []
    for v in imp.vessels:
        for name, (r, l, c) in [(v.name, (v.total("r"), v.total("l"), v.total("c")))] + [
                (p.name, (p.r, p.l, p.c)) for p in v.parts if len(v.parts) > 1]:
            try:
                invert(r, l, c, imp.blood, imp.law)
            except ValueError as exc:
                out.append(Problem(f"svZeroDSolver file {imp.source}, vessel {name}", "no tube of the inertance law "
                                   f"{imp.law.name} gives its L / R: {exc}", value=f"L / R = {number(l / r)} s",
                                   allowed="another --inertance-law (paper, poiseuille)"))
    return out


def _connect(imp: Imported) -> None:
    """Parents, the root and the beds' places; every problem in one InputError."""
    ends = {}
    for v in imp.vessels:
        ends.setdefault(v.outlet, []).append(v)
    interior = {p.outlet: (v, k) for v in imp.vessels for k, p in enumerate(v.parts[:-1], start=1)}
    where = f"svZeroDSolver file {imp.source}"
    problems = []
    roots = [v.name for v in imp.vessels if v.inlet == imp.tree.root]
    if len(roots) != 1:
        problems.append(Problem(where, "a tree has one root vessel, the one the inflow feeds", value=", ".join(roots) or "none",
                                allowed="exactly one vessel at the inflow"))
    for v in imp.vessels:
        if v.inlet == imp.tree.root:
            continue
        before = ends.get(v.inlet, [])
        if len(before) == 1:
            v.parent = before[0].name
        else:
            problems.append(Problem(f"{where}, vessel {imp.ids[v.parts[0].name]} ({v.parts[0].name})",
                                    "no one vessel ends where it starts: the network is not a tree",
                                    value=", ".join(b.name for b in before) or "none", allowed="one parent vessel"))
    taken = {v.name for v in imp.vessels}
    for o in imp.tree.outlets:
        at = ends.get(o.node, [])
        if len(at) == 1:
            at[0].beds.append((o.name, 1.0))
        elif o.node in interior:
            v, k = interior[o.node]
            v.beds.append((o.name, _fraction(v, k, imp)))
        elif len(at) > 1 and not any(w.inlet == o.node for w in imp.vessels):
            imp.shared.append(o)
            continue
        else:
            problems.append(Problem(f"{where}, boundary condition {o.name}", "an outlet a tree cannot hold: at no vessel's "
                                    "end", value=o.node, allowed="the end of a vessel, or a node inside a merged one"))
            continue
        name, why = _legal(o.name, taken, frozenset(v.name for v in imp.vessels))
        imp.bed_names[o.name] = name
        if why:
            imp.renames.append((o.name, name, why))
    order = [v for v in imp.vessels if v.inlet == imp.tree.root][:1]
    for v in order:  # parents before children, each vessel's children in the file's order
        order.extend(w for w in imp.vessels if w.parent == v.name)
    cut = [v.name for v in imp.vessels if v not in order]
    if cut and not problems:
        problems.append(Problem(where, "vessels the inflow does not reach (a loop): the network is not a tree",
                                value=", ".join(cut), allowed="every vessel reached from the root"))
    if problems:
        raise InputError(problems)
    imp.vessels[:] = order


def _fraction(v: Vessel, k: int, imp: Imported) -> float:
    """Where along ``v`` its node after compartment ``k`` lies: the inverted lengths of its compartments."""
    lengths = [invert(p.r, p.l, p.c, imp.blood, imp.law).length for p in v.parts]
    return sum(lengths[:k]) / sum(lengths)


def read_source(source: Path | str | dict, convention: str | None,
                law: str | None = None) -> tuple[Imported, Path | None]:
    if isinstance(source, dict):
        text = json.dumps(source, sort_keys=True, allow_nan=False)
        return read(source, "(a configuration given as a dict)", hashlib.sha256(text.encode()).hexdigest(), convention,
                    law), None
    if not isinstance(source, (str, Path)):
        raise InputError(svzerod_shape.problems(source, "(given as a " + type(source).__name__ + ")"))
    config = svzerod.load(source)
    digest = hashlib.sha256(Path(source).read_bytes()).hexdigest()
    return read(config, Path(source).name, digest, convention, law), Path(source)
