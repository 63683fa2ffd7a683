"""svZeroDSolver configurations with valves and chambers: the import's network reader (``svzerod.to_tree`` hands a
file with ``valves`` or ``chambers`` here).

svZeroDSolver connects blocks by name (SimulationParameters.cpp): a vessel's ``inlet``/``outlet`` boundary
condition, a junction's ``inlet_vessels``/``inlet_blocks`` and ``outlet_*``, a valve's ``upstream_block`` and
``downstream_block``; each connection (A, B) is one node "A:B" (its pressure and flow). Here every connection
joins A's outlet end and B's inlet end; a junction, a boundary condition and a zero vessel (R = C = L = 0) join
their own ends. A boundary condition upstream of a block is the inflow (FLOW or PRESSURE, at most one); one
downstream of a block is an outlet. A file with chambers and no inflow is a closed loop: no source, driven by
the chambers' elastance over the cardiac cycle (``simulation_parameters.cardiac_period``, else 1 s: svZeroDSolver's
Solver.cpp); with an inflow the cycle is the inflow's last time (Model.cpp). ``initial_condition`` (``_initial``):
``Vc:CHAMBER`` a chamber's volume (ml), ``pressure:A:B``/``flow:A:B`` a connection's values, ``pressure_all``/``flow_all``
the rest; other keys are refused by name. The equations of each block: ``netlist.open_heart``. A file's
``closed_loop_blocks`` (svZeroDSolver's lumped heart) and ClosedLoopRCR outlets: ``svzerod_closed``.
"""

from __future__ import annotations

import csv
from pathlib import Path

from generator.errors import Problem
from generator.formats import svzerod, svzerod_blocks, svzerod_closed
from generator.model import units
from generator.netlist import closed_loop_heart, open_heart, open_tree

CGS = units.CGS_PER_SI
SECTIONS = ("vessels", "junctions", "boundary_conditions", "simulation_parameters", "description", "hemospice",
            "valves", "chambers", "initial_condition", "closed_loop_blocks")
NOT_READ = {"external_solver_coupling_blocks": "coupling to an external solver (it has no meaning in a deck)"}
CHAMBER_PARAMETERS = {"ChamberElastanceInductor": ("Emax", "Emin", "Vrd", "Vrs", "Impedance"),
                      "LinearElastanceChamber": ("Emax", "Epass", "Vrest"),
                      "ChamberElastanceInductorExponential": ("Emax", "Kxp", "Kxv", "Vaso", "Impedance")}
VALVE_PARAMETERS = {"ValveTanh": ("Rmin", "Rmax", "Steepness", "upstream_block", "downstream_block"),
                    "PiecewiseValve": ("Rmin", "Rmax", "upstream_block", "downstream_block")}
WHY_NOT = {"ChamberSphere": "ChamberSphere (a spherical chamber with active stress and wall mechanics) is not read"}


# the blocks this reader joins (a file with valves or chambers): BloodVessel and svZeroDSolver's CRL and RC vessels
# (``svzerod_blocks.VESSELS``), NORMAL_JUNCTIONs, one inflow and constant outlets; a BloodVesselJunction, a
# CORONARY_VAR_RES, further inflows and time-varying outlets only in a file without them (``svzerod._read_tree``)
SUPPORTED = {"vessels": tuple(svzerod_blocks.VESSELS), "junctions": ("NORMAL_JUNCTION",),
             "boundary_conditions": ("FLOW", "RCR", "RESISTANCE", "PRESSURE", "CORONARY") + svzerod_closed.BLOCKS}


def applies(config: dict) -> bool:
    return any(k in config for k in ("valves", "chambers")) or bool(config.get("closed_loop_blocks"))


def _block_problems(config: dict, supported: dict) -> list[Problem]:
    problems = svzerod.block_type_problems(config, supported)
    for v in config.get("valves", []):
        kind, where = v.get("type"), f"svZeroDSolver valve {v.get('name')}"
        if kind not in VALVE_PARAMETERS:
            problems.append(Problem(where, "valve type not supported by the import", value=str(kind), allowed=", ".join(VALVE_PARAMETERS)))
        elif missing := [k for k in VALVE_PARAMETERS[kind] if k not in v.get("params", {})]:
            problems.append(Problem(where, "parameters missing", value=", ".join(missing), allowed=", ".join(VALVE_PARAMETERS[kind])))
    for c in config.get("chambers", []):
        problems += _chamber_problems(c)
    return problems


def _chamber_problems(c: dict) -> list[Problem]:
    kind, where = c.get("type"), f"svZeroDSolver chamber {c.get('name')}"
    if kind not in CHAMBER_PARAMETERS:
        why = WHY_NOT.get(str(kind), "chamber type not supported by the import")
        return [Problem(where, f"chamber type not supported by the import: {why}" if kind in WHY_NOT else why,
                        value=str(kind), allowed=", ".join(CHAMBER_PARAMETERS))]
    problems = []
    if missing := [k for k in CHAMBER_PARAMETERS[kind] if k not in c.get("values", {}) and k != "Impedance"]:
        problems.append(Problem(where, "parameters missing", value=", ".join(missing), allowed=", ".join(CHAMBER_PARAMETERS[kind])))
    act = c.get("activation_function", {})
    if act.get("type") not in open_heart.ACTIVATIONS:
        problems.append(Problem(where, "activation function not supported by the import", value=str(act.get("type")),
                                allowed=", ".join(open_heart.ACTIVATIONS)))
    elif missing := [k for k in open_heart.ACTIVATIONS[act["type"]] if k not in act]:
        problems.append(Problem(where, "activation function parameters missing", value=", ".join(missing),
                                allowed=", ".join(open_heart.ACTIVATIONS[act["type"]])))
    return problems


def _connections(config: dict) -> list[tuple[str, str]]:
    """svZeroDSolver's (upstream, downstream) block pairs, in its order of creation."""
    by_id = {v["vessel_id"]: v["vessel_name"] for v in config["vessels"]}
    out = []
    for v in config["vessels"]:
        ends = v.get("boundary_conditions", {})
        if "inlet" in ends:
            out.append((ends["inlet"], v["vessel_name"]))
        if "outlet" in ends:
            out.append((v["vessel_name"], ends["outlet"]))
    for j in config.get("junctions", []):
        out += [(by_id[i], j["junction_name"]) for i in j.get("inlet_vessels", [])]
        out += [(j["junction_name"], by_id[i]) for i in j.get("outlet_vessels", [])]
        out += [(b, j["junction_name"]) for b in j.get("inlet_blocks", [])]
        out += [(j["junction_name"], b) for b in j.get("outlet_blocks", [])]
    for v in config.get("valves", []):
        p = v.get("params", {})
        if "upstream_block" in p and "downstream_block" in p:  # else refused by _block_problems
            out += [(p["upstream_block"], v["name"]), (v["name"], p["downstream_block"])]
    return out


def _nodes(config: dict, pairs: list[tuple[str, str]]) -> dict[str, str]:
    """'BLOCK:in' / 'BLOCK:out' -> node name: a junction's name where a junction joins, else the first 'A_B'."""
    parent: dict[str, str] = {}

    def find(n: str) -> str:
        while parent.setdefault(n, n) != n:
            n = parent[n]
        return n

    for a, b in pairs:
        parent[find(f"{b}:in")] = find(f"{a}:out")
    merged = [j["junction_name"] for j in config.get("junctions", [])] + [b["bc_name"] for b in config["boundary_conditions"]
                                                                         if b["bc_type"] not in svzerod_closed.BLOCKS]
    merged += [v["vessel_name"] for v in config["vessels"] if svzerod_blocks.is_zero_vessel(v)]
    for name in merged:
        if find(f"{name}:in") != find(f"{name}:out"):
            parent[find(f"{name}:in")] = find(f"{name}:out")
    junctions = {j["junction_name"] for j in config.get("junctions", [])}
    names: dict[str, str] = {}
    for a, b in pairs:
        names.setdefault(find(f"{a}:out"), f"{a}_{b}")
    for j in junctions:
        names[find(f"{j}:in")] = j
    return {end: names.get(find(end), end.replace(":", "_")) for end in list(parent)}


FOURIER_FILE = Path(__file__).with_name("svzerod_fourier.csv")  # svZeroDSolver's Fourier activation coefficients


def fourier() -> tuple[tuple[str, float], ...]:
    """svZeroDSolver's 25 Fourier coefficients (FourierActivation, ActivationFunction.cpp) as cos0, sin0, ..."""
    rows = [r for r in csv.DictReader(line for line in FOURIER_FILE.read_text().splitlines() if not line.startswith("#"))]
    return tuple(p for r in rows for p in ((f"cos{r['mode']}", float(r["cos"])), (f"sin{r['mode']}", float(r["sin"]))))


def _chamber(c: dict, nodes: dict[str, str], period: float, volume_ml: float) -> open_heart.Chamber:
    v, name = c["values"], c["name"]
    e, vol = CGS["pressure"] / CGS["flow"], CGS["flow"]  # (dyn/cm^2)/cm^3 per Pa/m^3; cm^3 per m^3
    act = c["activation_function"]
    params = tuple((k, float(act[k])) for k in open_heart.ACTIVATIONS[act["type"]]) if act["type"] != "fourier" else fourier()
    activation = open_heart.Activation(act["type"], period, params)
    kxp = kxv = 0.0
    if c["type"] == "LinearElastanceChamber":
        gain, low, vd, vs, ind = v["Emax"], v["Epass"], v["Vrest"], v["Vrest"], 0.0
    elif c["type"] == "ChamberElastanceInductorExponential":  # E = a Emax, Vrest = Vaso, the exponential passive law
        gain, low, vd, vs, ind, kxp, kxv = v["Emax"], 0.0, v["Vaso"], v["Vaso"], v.get("Impedance", 0.0), v["Kxp"], v["Kxv"]
    else:
        gain, low, vd, vs, ind = v["Emax"] - v["Emin"], v["Emin"], v["Vrd"], v["Vrs"], v.get("Impedance", 0.0)
    return open_heart.Chamber(name, c["type"], nodes[f"{name}:in"], nodes[f"{name}:out"], activation, low / e, gain / e,
                               vd / vol, vs / vol, ind / CGS["inertance"], volume_ml * units.M3_PER_ML,
                               kxp / CGS["pressure"], kxv * vol)


def _ends(config: dict, pairs) -> tuple[list[Problem], list[dict], list[tuple[str, dict]]]:
    """Problems, the inflow boundary conditions (upstream of a block) and the outlets (name, bc)."""
    bcs = {b["bc_name"]: b for b in config["boundary_conditions"] if b["bc_type"] not in svzerod_closed.BLOCKS}  # closed-loop: blocks
    inflows = [bcs[a] for a in dict.fromkeys(a for a, _ in pairs if a in bcs)]  # each once
    outlets = [(a, bcs[b]) for a, b in pairs if b in bcs]
    problems = [Problem(f"svZeroDSolver boundary condition {b['bc_name']}", "an inflow must be FLOW or PRESSURE",
                        value=b["bc_type"], allowed="FLOW, PRESSURE") for b in inflows if b["bc_type"] not in ("FLOW", "PRESSURE")]
    for b in [b for b in bcs.values() if b["bc_name"] in {x["bc_name"] for x in inflows} | {x["bc_name"] for _, x in outlets}]:
        where = f"svZeroDSolver boundary condition {b['bc_name']}"
        if missing := [k for k in svzerod.PARAMETERS.get(b["bc_type"], ()) if k not in b["bc_values"]]:
            problems.append(Problem(where, "parameters missing", value=", ".join(missing),
                                    allowed=", ".join(svzerod.PARAMETERS[b["bc_type"]])))
    for _, b in outlets:
        where = f"svZeroDSolver boundary condition {b['bc_name']}"
        varying = svzerod_blocks.differs(b)
        if b["bc_type"] == "FLOW":  # a file without valves or chambers reads it (svzerod._read_tree), this reader not
            problems.append(Problem(where, "a FLOW outlet is not read in a file with valves, chambers or a heart block",
                                    value="FLOW", allowed="RCR, RESISTANCE, PRESSURE or CORONARY outlets"))
        elif b["bc_type"] == "CORONARY" and "Pim" in varying:
            problems.append(Problem(where, "a time-varying intramyocardial pressure Pim is not supported by the import",
                                    value="Pim", allowed="a constant Pim (every value equal)"))
        elif varying:
            problems.append(Problem(where, "a time-varying outlet is not supported by the import", value=b["bc_type"],
                                    allowed="constant RCR, RESISTANCE, PRESSURE or CORONARY values"))
    if len(inflows) > 1 or (not inflows and not config.get("chambers") and not config.get("closed_loop_blocks")):
        problems.append(Problem("svZeroDSolver boundary_conditions", "the import needs one inflow (FLOW or PRESSURE upstream "
                                "of a block), or none in a closed loop driven by chambers or a heart block",
                                value=", ".join(b["bc_name"] for b in inflows) or "none", allowed="1, or 0 with chambers"))
    chambers = {c.get("name") for c in config.get("chambers", [])}
    if other := sorted(k for k in config.get("initial_condition", {})
                       if not _read_ic(k, chambers) and not svzerod_closed.reads_initial(k, config)):
        problems.append(Problem("svZeroDSolver initial_condition", "entries not read by the import", value=", ".join(other[:5])
                                + (" ..." if len(other) > 5 else ""), allowed=IC_ALLOWED))
    return problems, inflows, outlets


IC_ALLOWED = "pressure:A:B, flow:A:B (a connection's), Vc:CHAMBER, V_RA:CLH ... (the heart's), P_c:RCR, pressure_all, flow_all"


def _read_ic(key: str, chambers: set) -> bool:
    variable, _, rest = key.partition(":")
    return key in ("pressure_all", "flow_all") or (variable in ("pressure", "flow") and ":" in rest) or (
        variable == "Vc" and rest in chambers)


def _initial(config: dict, pairs, kinds: dict) -> tuple[tuple[tuple[str, float], ...], tuple[str, ...]]:
    """svZeroDSolver's initial_condition as the deck's element ICs (SI; load_initial_condition in
    SimulationParameters.cpp: a variable not named is pressure_all / flow_all, else 0): a vessel's C at P_in - (R + S
    |Q_in|) Q_in (a CRL's or RC's at P_in), its L at Q_out; a chamber's L at its Q_out. Entries that name no connection are ignored, as there."""
    ic = config.get("initial_condition", {})
    p_all, q_all = ic.get("pressure_all", 0.0), ic.get("flow_all", 0.0)
    value = lambda var, default: float(ic.get(var, default))
    out = []
    for a, b in pairs:
        if isinstance(s := kinds.get(b), open_tree.Segment) and s.c > 0:
            p_in, q_in = value(f"pressure:{a}:{b}", p_all) / CGS["pressure"], value(f"flow:{a}:{b}", q_all) / CGS["flow"]
            out.append((f"C_{s.name}", p_in - (s.r + s.s * abs(q_in)) * q_in if not s.layout else p_in))  # CRL, RC: C at P_in
        up = kinds.get(a)
        if isinstance(up, open_tree.Segment) and up.l > 0 and up.layout != "RC":
            out.append((f"L_{up.name}", value(f"flow:{a}:{b}", q_all) / CGS["flow"]))
        elif isinstance(up, open_heart.Chamber) and up.inductance > 0:
            out.append((f"L_chamber_{up.name}", value(f"flow:{a}:{b}", q_all) / CGS["flow"]))
    names = {f"{kind}:{a}:{b}" for a, b in pairs for kind in ("pressure", "flow")}
    unused = sorted(k for k in ic if k.partition(":")[0] in ("pressure", "flow") and k not in names)
    notes = (f"initial_condition entries naming no connection ignored (as svZeroDSolver does): {', '.join(unused)}",) if unused else ()
    return tuple(x for x in out if x[1] != 0.0), notes


def _link_problems(config: dict, pairs: list[tuple[str, str]]) -> list[Problem]:
    """A connection naming a block the file lacks; a valve or chamber without a block on each side."""
    names = ({v["vessel_name"] for v in config["vessels"]} | {j.get("junction_name") for j in config.get("junctions", [])}
             | {b.get("bc_name") for b in config["boundary_conditions"]} | {v.get("name") for v in config.get("valves", [])}
             | {c.get("name") for c in config.get("chambers", [])} | ({svzerod_closed.HEART} if config.get("closed_loop_blocks") else set()))
    out = [Problem(f"svZeroDSolver connection {a} -> {b}", "names a block the file lacks", value=x,
                   allowed="a vessel, junction, boundary condition, valve or chamber of the file")
           for a, b in pairs for x in (a, b) if x not in names]
    ups, downs = {b for _, b in pairs}, {a for a, _ in pairs}
    for kind, key in (("valve", "valves"), ("chamber", "chambers")):
        for item in config.get(key, []):
            if (sides := [s for s, ends in (("upstream", ups), ("downstream", downs)) if item.get("name") not in ends]):
                out.append(Problem(f"svZeroDSolver {kind} {item.get('name')}", "not connected", value=", ".join(sides),
                                   allowed="a block upstream and one downstream (a valve's upstream_block/downstream_block, "
                                           "a junction's inlet/outlet blocks)"))
    return out


# activations svZeroDSolver makes with the model's cardiac period before it has one (-1; SimulationParameters.cpp
# create_chambers): two_hill fails there, fourier and wrapping_cosine make another waveform; half_cosine takes none
NEEDS_PERIOD = ("two_hill", "fourier", "wrapping_cosine")


def _period_problems(config: dict) -> list[Problem]:
    """svZeroDSolver's own cycle check (``svzerod_blocks.period_problems``), and a closed loop of chambers whose
    activation needs the cardiac period without a time-varying parameter or ``cardiac_period`` to give it."""
    out = svzerod_blocks.period_problems(config)
    given = config.get("simulation_parameters", {}).get("cardiac_period") is not None or svzerod_closed.period(config)
    if not given and not any(svzerod_blocks.varying(b) for b in config.get("boundary_conditions", [])):
        out += [Problem(f"svZeroDSolver chamber {c.get('name')}", f"a {c['activation_function']['type']} activation needs "
                        "the cardiac period, and the file gives none (no time-varying parameter): svZeroDSolver makes it "
                        "with a period of -1 (two_hill fails; fourier and wrapping_cosine change)", value="no cardiac_period",
                        allowed="simulation_parameters.cardiac_period")
                for c in config.get("chambers", []) if c.get("activation_function", {}).get("type") in NEEDS_PERIOD]
    return out


def problems(config: dict) -> list[Problem]:
    out = svzerod_closed.problems(config) + _period_problems(config)
    config = svzerod_closed.with_junctions(config)
    out += _block_problems(config, SUPPORTED)
    out += [Problem("svZeroDSolver configuration", f"section not supported by the import: {NOT_READ[k]}", value=k,
                    allowed=", ".join(SECTIONS)) for k in sorted(NOT_READ) if k in config]
    out += [Problem("svZeroDSolver configuration", "section not supported by the import", value=k, allowed=", ".join(SECTIONS))
            for k in sorted(set(config) - set(SECTIONS) - set(NOT_READ)) if not k.startswith("_")]
    try:
        pairs = _connections(config)
        out += _link_problems(config, pairs) + _ends(config, pairs)[0]
    except (KeyError, TypeError):  # a malformed entry: svzerod.to_tree names it when it reads the file
        pass
    return out


def _probe(a: str, b: str, kinds: dict[str, object]) -> tuple[str, str] | None:
    """How the deck measures the flow of connection (a, b): a segment's inflow or outflow, or a source's current."""
    for block, end in ((b, 0), (a, 1)):
        k = kinds.get(block)
        if isinstance(k, open_tree.Segment):
            return ("in" if end == 0 else "out", k.name)
        if isinstance(k, (open_heart.Valve, open_heart.Chamber)):
            return "i", open_heart.flows(k)[end]
        if isinstance(k, closed_loop_heart.BLOCKS):
            return "i", closed_loop_heart.flows(k)[end]
    return None


def to_tree(config: dict, root: str, outlet_of) -> open_tree.OpenTree:
    """The network of ``config`` (checked by ``problems``) as an OpenTree with valves and chambers; ``outlet_of(bc,
    node)`` makes an outlet (``svzerod._outlet``)."""
    config = svzerod_closed.with_junctions(config)
    pairs = _connections(config)
    _, inflows, outlets = _ends(config, pairs)
    nodes = _nodes(config, pairs)
    if inflows:
        nodes = {k: (root if n == nodes[f"{inflows[0]['bc_name']}:in"] else n) for k, n in nodes.items()}
    node = lambda end: nodes.get(end, end.replace(":", "_"))
    kinds: dict[str, object] = {}
    segments = []
    for v in config["vessels"]:
        if svzerod_blocks.is_zero_vessel(v):
            continue
        x, name = svzerod_blocks.vessel_values(v), v["vessel_name"]
        kinds[name] = open_tree.Segment(name, name, node(f"{name}:in"), node(f"{name}:out"),
                                        x.get("R_poiseuille", 0.0) / CGS["resistance"], x.get("C", 0.0) / CGS["compliance"],
                                        x.get("L", 0.0) / CGS["inertance"],
                                        x.get("stenosis_coefficient", 0.0) / CGS["stenosis_coefficient"],
                                        svzerod_blocks.layout(v))
        segments.append(kinds[name])
    params = config.get("simulation_parameters", {})
    cycle = svzerod_closed.period(config) or float(params.get("cardiac_period", 1.0))  # the heart block's, else the file's
    inflow = inflows[0] if inflows else None
    pressure = inflow is not None and inflow["bc_type"] == "PRESSURE"
    key, kind = ("P", "pressure") if pressure else ("Q", "flow")
    t, values = ((0.0, cycle), ()) if inflow is None else svzerod_blocks.one_cycle(
        tuple(float(x) for x in inflow["bc_values"]["t"]), tuple(x / CGS[kind] for x in inflow["bc_values"][key]), cycle)
    q, p_in = ((), values) if pressure else (values, ())
    period = t[-1] - t[0]
    ic = config.get("initial_condition", {})
    blocks: list = []
    for v in config.get("valves", []):
        p = v["params"]
        kinds[v["name"]] = open_heart.Valve(v["name"], v["type"], node(f"{v['name']}:in"), node(f"{v['name']}:out"),
                                             p["Rmin"] / CGS["resistance"], p["Rmax"] / CGS["resistance"],
                                             p.get("Steepness", 0.0) * CGS["pressure"])
        blocks.append(kinds[v["name"]])
    for c in config.get("chambers", []):
        kinds[c["name"]] = _chamber(c, {e: node(e) for e in (f"{c['name']}:in", f"{c['name']}:out")}, period,
                                    float(ic.get(f"Vc:{c['name']}", 0.0)))
        blocks.append(kinds[c["name"]])
    blocks += _closed_blocks(config, node, kinds)
    probes = tuple((f"{a}:{b}", node(f"{a}:out"), probe) for a, b in pairs if (probe := _probe(a, b, kinds)))
    outs = tuple(outlet_of(bc, node(f"{bc['bc_name']}:in")) for _, bc in outlets)
    initial, notes = _initial(config, pairs, kinds)
    return open_tree.OpenTree("svzerod", root, tuple(segments), outs, t, q, notes, p_in, blocks=tuple(blocks), probes=probes,
                              initial=initial)


def _closed_blocks(config: dict, node, kinds: dict) -> list:
    """The heart block and the ClosedLoopRCR outlets (``svzerod_closed``), also put in ``kinds`` by name."""
    out = [svzerod_closed.rcr(b, node, config) for b in config["boundary_conditions"] if b["bc_type"] == svzerod_closed.RCR]
    if config.get("closed_loop_blocks"):
        heart = svzerod_closed.heart(config, node, fourier())
        out += [heart] + [svzerod_closed.coronary(b, node, config, heart) for b in config["boundary_conditions"]
                          if b["bc_type"] in svzerod_closed.CORONARIES]
    kinds.update({b.name: b for b in out})
    return out


APPROXIMATIONS = (
    "valves and chambers: svZeroDSolver's equations as B sources (ValveTanh smooth; PiecewiseValve's switch a step "
    "u() of the pressure difference); the chamber's volume on a 1 F capacitor (1 V = 1 ml)",
    "the deck starts from the file's initial_condition (else 0); svZeroDSolver's steady_initial (31 steps of a tenth "
    "of a cycle from it, the volume kept) is not run: the same periodic state, a different first cycle",
)


def describe(config: dict, tree: open_tree.OpenTree, common: tuple[str, ...]) -> list[str]:
    """What the import read of a network with valves and chambers, and its approximations."""
    count = lambda items: ", ".join(f"{n} {k}" for k, n in sorted(
        {k: sum(1 for i in items if i.get("type") == k) for k in {i.get("type") for i in items}}.items()))
    kinds: dict[str, int] = {}
    for o in tree.outlets:
        kinds[type(o).__name__] = kinds.get(type(o).__name__, 0) + 1
    lines = [f"read {len(config['vessels'])} vessels ({len(tree.segments)} with elements), "
             f"{len(config.get('junctions', []))} junctions, {len(tree.outlets)} outlets, valves: "
             f"{count(config.get('valves', [])) or 'none'}, chambers: {count(config.get('chambers', [])) or 'none'}"
             + (f", closed-loop blocks: {svzerod_closed.HEART} ({svzerod_closed.HEART_TYPE}), "
                f"closed-loop outlets: {len(svzerod_closed.closed_outlets(config))}" if config.get("closed_loop_blocks") else "")]
    if tree.inflow_m3_s or tree.inflow_pressure_pa:
        lines.append(f"inflow: {'pressure' if tree.inflow_pressure_pa else 'flow'} over a period of {tree.period_s:.10g} s, "
                     f"at {tree.root}")
    else:
        driver = "its heart block" if config.get("closed_loop_blocks") else "its chambers"
        lines.append(f"no inflow: a closed loop driven by {driver}, cardiac cycle {tree.period_s:.10g} s")
    heart = (svzerod_closed.APPROXIMATION,) if config.get("closed_loop_blocks") else ()
    return lines + ["approximations:"] + [f"  {a}" for a in common + APPROXIMATIONS + heart + tuple(tree.approximations)]
