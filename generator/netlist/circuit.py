"""A circuit as data: elements with node names, grouped in sections, and its checks.

This module knows SPICE element kinds but no physiology, and writes no text
(``netlist`` does). ``check`` is the one place a circuit is judged:

* names: valid SPICE identifiers, unique without regard to case (SPICE ignores case);
* values: positive and finite (R, L, C), finite (sources, initial conditions);
* nodes: none dangling (a node needs at least two element terminals);
* connectivity: every node is connected to ground. A node without a DC path to
  ground (through R, L, D, X or V) is allowed only when its island is fixed by
  initial conditions: every capacitor of the island has one and the analysis uses
  ``uic``. The closed circulation is such an island: its stored blood volume
  (charge) is set by the initial state, not by a DC operating point.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

from generator.errors import CircuitError

GROUND = "0"
IDENTIFIER = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
KINDS = {"R": 2, "L": 2, "C": 2, "D": 2, "X": 2, "V": 2, "B": 2, "I": 2}  # I: a PWL current source (open_tree)
# A behavioural source's expression: V= or I= then numbers, node voltages v(node), source
# currents i(V_name), the variable time and the functions below; nothing else reaches a deck.
B_EXPRESSION = re.compile(r"^[VI]=[-+*/(). 0-9eEa-zA-Z_,]+$")


@dataclass(frozen=True)
class Element:
    """One SPICE element. Values in SPICE base units (Ohm, H, F, V, s)."""

    name: str  # full SPICE name; its first letter is its kind
    nodes: tuple[str, str]  # (positive/anode/inlet, negative/cathode/outlet)
    value: float | None = None  # R, L, C value; DC value of a V source
    model: str | None = None  # diode model (D) or subcircuit (X)
    pwl: tuple[tuple[float, float], ...] | None = None  # V source: (t_s, v) points
    ic: float | None = None  # initial condition: V across a C, A through an L
    expr: str | None = None  # B source: "V=..." or "I=..." (ngspice, LTspice and Xyce syntax)

    @property
    def kind(self) -> str:
        return self.name[0].upper()


@dataclass
class Section:
    """A titled group of elements (a vessel, a block, a valve) with comment lines."""

    title: str
    comments: list[str] = field(default_factory=list)
    elements: list[Element] = field(default_factory=list)


@dataclass
class Circuit:
    title: str
    header: list[str]  # comment lines at the top
    includes: list[str]  # .include paths, as written
    sections: list[Section]
    tran: tuple[float, float, float]  # (tstep, tstop, tmax) in s
    uic: bool = True
    options: tuple[tuple[str, str], ...] = ()
    # .ic node voltages (V): with uic, the nodes that no capacitor IC fixes (behind a wall
    # resistor, between valve and vessel) start there instead of at 0 V
    node_ic: tuple[tuple[str, float], ...] = ()

    def elements(self) -> list[Element]:
        return [e for s in self.sections for e in s.elements]

    def nodes(self) -> list[str]:
        seen: dict[str, None] = {}
        for e in self.elements():
            for n in e.nodes:
                seen.setdefault(n, None)
        return [n for n in seen if n != GROUND]


def _islands(nodes: list[str], edges: list[tuple[str, str]]) -> dict[str, str]:
    """Union-find: node -> representative of its connected island."""
    root = {n: n for n in nodes + [GROUND]}

    def find(n: str) -> str:
        while root[n] != n:
            root[n] = root[root[n]]
            n = root[n]
        return n

    for a, b in edges:
        ra, rb = find(a), find(b)
        if ra != rb:
            root[ra] = rb
    return {n: find(n) for n in root}


def check(circuit: Circuit) -> None:
    """Raise one CircuitError listing every electrical problem, naming elements and nodes."""
    problems: list[str] = []
    elements = circuit.elements()
    seen: dict[str, str] = {}
    for e in elements:
        if e.kind not in KINDS or not IDENTIFIER.match(e.name):
            problems.append(f"element {e.name!r}: not a valid SPICE element name")
        key = e.name.lower()
        if key in seen:
            problems.append(f"duplicate element name {e.name!r} (SPICE ignores case; also {seen[key]!r})")
        seen[key] = e.name
        for n in e.nodes:
            if n != GROUND and not IDENTIFIER.match(n):
                problems.append(f"element {e.name}: node {n!r} is not a valid SPICE node name")
        if e.nodes[0] == e.nodes[1]:
            problems.append(f"element {e.name}: both terminals on node {e.nodes[0]!r}")
        if e.kind in "RLC":
            if e.value is None or not math.isfinite(e.value) or e.value <= 0:
                problems.append(f"element {e.name}: value {e.value!r} must be positive and finite")
        if e.kind in "VI":
            values = [e.value] if e.pwl is None else [v for _, v in e.pwl] + [t for t, _ in e.pwl]
            if any(v is None or not math.isfinite(v) for v in values):
                problems.append(f"element {e.name}: source values must be finite")
        if e.kind == "I" and not e.pwl:
            problems.append(f"element {e.name}: a current source needs its PWL points")
        if e.kind == "B" and (not e.expr or not B_EXPRESSION.match(e.expr)):
            problems.append(f"element {e.name}: a behavioural source needs an expression V=... or I=...")
        if e.kind in "DX" and not e.model:
            problems.append(f"element {e.name}: needs a model")
        if e.ic is not None and not math.isfinite(e.ic):
            problems.append(f"element {e.name}: initial condition {e.ic!r} must be finite")

    nodes = circuit.nodes()
    terminals: dict[str, int] = {}
    for e in elements:
        for n in e.nodes:
            terminals[n] = terminals.get(n, 0) + 1
    dangling = sorted(n for n in nodes if terminals[n] < 2)
    if dangling:
        problems.append("dangling nodes (one element terminal only): " + ", ".join(dangling))

    anywhere = _islands(nodes, [e.nodes for e in elements])
    floating = sorted(n for n in nodes if anywhere[n] != anywhere[GROUND])
    if floating:
        problems.append("nodes not connected to ground at all: " + ", ".join(floating))
    # DC paths: everything but capacitors and current sources
    dc = _islands(nodes, [e.nodes for e in elements
                          if e.kind != "C" and not (e.kind == "B" and (e.expr or "").startswith("I="))])
    islands: dict[str, list[str]] = {}
    for n in nodes:
        if dc[n] != dc[GROUND] and n not in floating:
            islands.setdefault(dc[n], []).append(n)
    caps_of: dict[str, list[Element]] = {}  # island -> its capacitors, in one pass over the elements
    for e in elements:
        if e.kind == "C":
            for rep in dict.fromkeys(dc[n] for n in e.nodes):
                caps_of.setdefault(rep, []).append(e)
    for rep, members in islands.items():
        unset = [e.name for e in caps_of.get(rep, []) if e.ic is None]
        if not circuit.uic or unset:
            why = "the analysis does not use uic" if not circuit.uic else \
                "capacitors without an initial condition: " + ", ".join(sorted(unset))
            problems.append(f"no DC path to ground and no initial state ({why}) for nodes: "
                            + ", ".join(sorted(members)))
    if problems:
        raise CircuitError("the circuit fails its electrical checks:\n"
                           + "\n".join(f"  - {p}" for p in problems))
