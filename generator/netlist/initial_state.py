"""The initial state: node pressures and vessel flows of the mean circulation.

Started from zero charge, this circuit needs tens of beats to fill its veins
(paper-findings 5). We start it from the state of the *mean* circulation instead:

1. Remove the heart (valves, ventricles). Drive the systemic side with the mean
   cardiac output Q0 (``initial_flow``) into ``aortic_root`` and out at
   ``right_atrium`` held at 0 V; likewise the lungs, from ``pulm_root`` to
   ``left_atrium`` held at ``initial_la_minus_ra``. Solve the DC network: resistors
   conduct, inductors are shorts (0 V branches), capacitors are open. This gives
   every node's mean pressure and every inductor's mean flow.
2. Ventricles start at end-diastole: their pressure equals their atrium's, so the
   series capacitor holds P_atrium - P_act(0).
3. Add one pressure offset to every capacitor so the stored volume equals
   ``stressed_volume``. The closed loop conserves that volume exactly; it sets the
   mean filling pressure of the steady state.

The result is deterministic (pure numpy linear algebra) and is written into the
netlist as IC= values; the harness refines it to the periodic steady state.

A netlist of a named model does not start there: ``make netlists`` stores each named
model's periodic steady state (``data/periodic_state/<name>.csv``, the physiological
model's in ``data/physiological/periodic_state/``) and ``start_state`` starts every
circuit from it where the element names match (the volume matched to the model's), so a
committed netlist shows the steady beat from its first beat, and a changed model (a
stenosis, a stiffer aorta) starts next to its answer. The mean-flow state fills in
elements the stored state lacks (other compartment counts).
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from generator.model import heart
from generator.model import units
from generator.netlist.circuit import GROUND, Circuit
from generator.errors import CircuitError


def dc_solve(nodes: list[str], resistors: list[tuple[str, str, float]], shorts: list[tuple[str, str, str]],
             fixed: dict[str, float], injections: dict[str, float]) -> tuple[dict[str, float], dict[str, float]]:
    """Nodal analysis of a DC network, in time and memory linear in its size on a tree.

    resistors: (a, b, ohm); shorts: (name, a, b) 0 V branches whose current a -> b is
    returned; fixed: node -> volts (ideal sources to ground); injections: node -> amps in.
    A node that ``nodes`` does not name is ground.

    The shorts first merge the nodes they join into one unknown each (``_short_groups``); the
    conductance matrix of those groups, the fixed ones moved to the right-hand side, is
    symmetric positive definite, and a minimum-degree ordering factors it with little fill-in on
    a tree, even one whose leaves all meet at one node (the arterioles). Modified nodal analysis of the same network
    (an unknown per short, zeros on the diagonal) made SuperLU pivot off the diagonal and fill
    its factors with the square of the vessel count (docs/benchmark.md, "Scale: vessels").
    The current of each short then follows from Kirchhoff's current law along the forest of
    shorts (``_short_currents``)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components
    from scipy.sparse.linalg import splu

    index = {n: i for i, n in enumerate(nodes)}
    ground = len(nodes)  # one index for every node that ``nodes`` does not name
    anchors = [ground] + [index.get(node, ground) for node in fixed]
    group, n_groups, forest = _short_groups(len(nodes) + 1, [(index.get(x, ground), index.get(y, ground))
                                                             for _, x, y in shorts], anchors)
    if forest is None:
        raise CircuitError(SINGULAR + " (a loop of 0 V branches: inductors or flow meters)")
    held: dict[int, float] = {}
    for i, volts in zip(anchors, [0.0, *fixed.values()]):
        if int(group[i]) in held:
            raise CircuitError(SINGULAR + " (two fixed pressures joined by 0 V branches)")
        held[int(group[i])] = volts
    ia = np.array([index.get(x, ground) for x, _, _ in resistors], dtype=np.int64)
    ib = np.array([index.get(y, ground) for _, y, _ in resistors], dtype=np.int64)
    cond = 1.0 / np.array([r for _, _, r in resistors], dtype=float)
    ga, gb = group[ia], group[ib]
    link = ga != gb  # a resistor inside one group carries no current
    lap = coo_matrix((np.concatenate([cond[link], cond[link], -cond[link], -cond[link]]),
                      (np.concatenate([ga[link], gb[link], ga[link], gb[link]]),
                       np.concatenate([ga[link], gb[link], gb[link], ga[link]]))),
                     shape=(n_groups, n_groups)).tocsr()  # duplicates add up
    # every group needs a resistive path to a fixed one
    _, component = connected_components(lap, directed=False)
    anchored = np.zeros(n_groups, dtype=bool)
    anchored[component[list(held)]] = True
    if not np.all(anchored[component]):
        raise CircuitError(SINGULAR + ": some node has no resistive path to the atria (check the periphery blocks)")
    known = np.zeros(n_groups, dtype=bool)
    known[list(held)] = True
    v = np.zeros(n_groups)
    v[list(held)] = list(held.values())
    inj = np.zeros(len(nodes) + 1)
    for node, amps in injections.items():
        inj[index[node]] += amps
    rhs = np.bincount(group, weights=inj, minlength=n_groups) - lap[:, known] @ v[known]
    free = np.flatnonzero(~known)
    if len(free):
        a = lap[free][:, free].tocsc()
        v[free] = splu(a, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0,
                       options={"SymmetricMode": True}).solve(rhs[free])
    if not np.all(np.isfinite(v)):
        raise CircuitError(SINGULAR + ": some node has no resistive path to the atria (check the periphery blocks)")
    node_v = v[group]
    residual = inj.copy()  # the current into each node from everything but the shorts
    through = (node_v[ia] - node_v[ib]) * cond
    np.add.at(residual, ib, through)
    np.subtract.at(residual, ia, through)
    volts = {n: float(node_v[i]) for n, i in index.items()}
    flows = _short_currents(forest, residual)
    return volts, {name: float(flows[k]) for k, (name, _, _) in enumerate(shorts)}


SINGULAR = "the mean-flow network is singular"


def _short_groups(size: int, edges: list[tuple[int, int]], roots: list[int]):
    """The nodes 0..size-1 joined by the 0 V branches ``edges`` into groups: (group of each node,
    number of groups, the forest of the branches: (breadth-first order, the branch to each node's
    parent, -1 at a root)); the forest is None when the branches close a loop. Each group grows from
    the first of ``roots`` it holds (a fixed node), else from its lowest node. Linear in size."""
    adjacent: list[list[tuple[int, int]]] = [[] for _ in range(size)]
    for k, (a, b) in enumerate(edges):
        if a == b:
            return np.zeros(size, dtype=np.int64), 1, None
        adjacent[a].append((k, b))
        adjacent[b].append((k, a))
    group = np.full(size, -1, dtype=np.int64)
    up = [-1] * size
    order: list[int] = []
    count = 0
    for start in list(roots) + list(range(size)):
        if group[start] >= 0:
            continue
        group[start] = count
        order.append(start)
        head = len(order) - 1
        while head < len(order):
            x = order[head]
            head += 1
            for k, y in adjacent[x]:
                if k == up[x]:
                    continue
                if group[y] >= 0:
                    return group, count + 1, None
                group[y], up[y] = count, k
                order.append(y)
        count += 1
    return group, count, (order, up, edges)


def _short_currents(forest, residual: np.ndarray) -> np.ndarray:
    """The current a -> b of every branch of the forest of 0 V branches: the current into a node's
    subtree from the other elements (``residual``, summed leaves first) leaves it through the branch
    to its parent. The root of a group takes the rest (a fixed node's source, or round-off)."""
    order, up, edges = forest
    subtree = residual.astype(float).copy()
    flows = np.zeros(len(edges))
    for x in reversed(order):
        k = up[x]
        if k < 0:
            continue
        a, b = edges[k]
        flows[k] = subtree[x] if a == x else -subtree[x]
        subtree[b if a == x else a] += subtree[x]
    return flows


def mean_flow_state(ds, circuit: Circuit, layout, conv: units.Convention) -> dict[str, float]:
    """IC of every capacitor (V) and inductor (A) for the mean circulation (module docstring)."""
    q0_amp = conv.amp(ds.parameters["initial_flow"].value)
    la_minus_ra_v = ds.parameters["initial_la_minus_ra"].value  # 1 V = 1 mmHg
    heart_caps = set(layout.ventricle_cap.values())
    elements = [e for e in circuit.elements() if e.kind in "RLC" and e.name not in layout.heart_elements]
    nodes = sorted({n for e in elements for n in e.nodes if n != GROUND})
    resistors = [(e.nodes[0], e.nodes[1], e.value) for e in elements if e.kind == "R"]
    shorts = [(e.name, e.nodes[0], e.nodes[1]) for e in elements if e.kind == "L"]
    # 0 V flow meters outside the heart (the beds of the physiological model) conduct like shorts
    meters = [e for e in circuit.elements() if ((e.kind == "V" and e.pwl is None and not e.value)
                                               or (e.kind == "B" and (e.expr or "").startswith("V=")))
              and e.name not in layout.heart_elements]  # and the stenosis losses (0 V at no flow)
    shorts += [(e.name, e.nodes[0], e.nodes[1]) for e in meters]
    nodes = sorted(set(nodes) | {n for e in meters for n in e.nodes if n != GROUND})
    volts, currents = dc_solve(nodes, resistors, shorts,
                               fixed={"right_atrium": 0.0, "left_atrium": la_minus_ra_v},
                               injections={"aortic_root": q0_amp, "pulm_root": q0_amp})
    state: dict[str, float] = dict(currents)
    caps = {e.name: e for e in circuit.elements() if e.kind == "C"}
    for name, e in caps.items():
        if name not in heart_caps:
            state[name] = volts[e.nodes[0]]
    atrium = {"left": "left_atrium", "right": "right_atrium"}
    for chamber, cap in layout.ventricle_cap.items():
        if layout.ventricle_v0_ml:
            # elastance ventricles: their volume capacitor holds the absolute volume (1 V = 1 ml),
            # at end-diastole V = V0 + P_atrium / Emin
            state[cap] = layout.ventricle_v0_ml[chamber] + volts[atrium[chamber]] / layout.ventricle_emin[chamber]
        else:
            state[cap] = volts[atrium[chamber]] - heart.value_at(ds.beats[chamber], 0.0)
    return match_volume(ds, circuit, layout, conv, state)


def match_volume(ds, circuit: Circuit, layout, conv: units.Convention, state: dict[str, float]) -> dict[str, float]:
    """``state`` with one pressure offset on every capacitor (the elastance ventricles' volume
    capacitors excepted) so that the stored volume equals ``stressed_volume``."""
    caps = {e.name: e for e in circuit.elements() if e.kind == "C"}
    heart_caps = set(layout.ventricle_cap.values())
    target_c = conv.amp(ds.parameters["stressed_volume"].value)  # ml -> C, as ml/s -> A
    if layout.ventricle_v0_ml:  # their volume capacitors hold V (1 V = 1 ml); they count V - V0
        for chamber, cap in layout.ventricle_cap.items():
            target_c -= caps[cap].value * (state[cap] - layout.ventricle_v0_ml[chamber])
        shifted = [n for n in caps if n not in heart_caps]
    else:
        shifted = list(caps)
    stored_c = sum(caps[n].value * state[n] for n in shifted)
    offset_v = (target_c - stored_c) / sum(caps[n].value for n in shifted)
    out = dict(state)
    for n in shifted:
        out[n] = state[n] + offset_v
    # not the nodes that a ventricle source or volume sets
    held = {n for c in heart_caps if c in caps and layout.ventricle_v0_ml for n in caps[c].nodes}
    held |= {n for e in circuit.elements() if e.name in layout.ventricle_source.values() for n in e.nodes}
    held |= {n for e in circuit.elements() if e.kind == "B" and e.name.endswith("_ventricle")
             for n in e.nodes}
    for key in state:  # node voltages (.ic) move with the pressures around them
        if key.startswith("v(") and key[2:-1] not in held:
            out[key] = state[key] + offset_v
    return out


def _fill_nodes(circuit: Circuit, state: dict[str, float]) -> None:
    """Nodes the known state lacks (a stenosis's new nodes) take a neighbour's voltage: at 0 V
    next to nodes at arterial pressure they would start with a spike of thousands of mmHg.
    Breadth first from the known nodes, one ring at a time: a node takes the voltage of its first
    element's (in netlist order) other end known before its ring; linear in the circuit's size."""
    missing = {n for n in circuit.nodes() if n != GROUND and f"v({n})" not in state}
    incident: dict[str, list[tuple[int, str]]] = {}  # missing node -> (element index, other end)
    for i, e in enumerate(circuit.elements()):
        a, b = e.nodes
        if a in missing:
            incident.setdefault(a, []).append((i, b))
        if b in missing:
            incident.setdefault(b, []).append((i, a))
    ring = [n for n in missing if n in incident]
    while ring:
        found: dict[str, tuple[int, float]] = {}
        for n in ring:
            for i, other in incident[n]:
                if f"v({other})" in state:
                    found[n] = (i, state[f"v({other})"])
                    break
        for n, (_, v) in sorted(found.items(), key=lambda item: item[1][0]):
            state[f"v({n})"] = v
        missing -= set(found)
        ring = list(dict.fromkeys(o for n in found for _, o in incident[n] if o in missing))


def start_state(ds, circuit: Circuit, layout, conv: units.Convention,
                known: dict[str, float] | None) -> tuple[dict[str, float], str]:
    """The initial state of a netlist: a known state (a stored periodic steady state, or the
    steady state of a scenario's base) where its element names match, the mean-flow state
    (above) for the elements it lacks; then the stored volume set to ``stressed_volume``
    (a stiffer vessel holds a different volume at the same pressure). Every C and L of the
    circuit named in ``known``: no linear solve at all. Also says which: "known", "partial"
    or "mean-flow"."""
    names = [e.name for e in circuit.elements() if e.kind in "CL"]
    nodes = [f"v({n})" for n in circuit.nodes()]
    if known and all(n in known for n in names):
        state, how = {n: known[n] for n in names + nodes if n in known}, "known"
        _fill_nodes(circuit, state)
    else:
        state = mean_flow_state(ds, circuit, layout, conv)
        matched = [n for n in names if known and n in known]
        state.update({n: known[n] for n in matched})
        how = "partial" if matched else "mean-flow"
    return match_volume(ds, circuit, layout, conv, state), how


def stored_volume_ml(circuit: Circuit, conv: units.Convention, v0_ml: float = 0.0,
                     state: Mapping[str, float] | None = None) -> float:
    """Blood volume held by all capacitors at the initial conditions (or at ``state``: the voltage
    across each capacitor by element name, e.g. a run's final state), in ml, less ``v0_ml`` (the
    elastance ventricles' unstressed volumes, held by their volume capacitors)."""
    def v(e) -> float:
        return (e.ic or 0.0) if state is None else float(state[e.name])
    return conv.volume_ml(sum(e.value * v(e) for e in circuit.elements() if e.kind == "C")) - v0_ml
