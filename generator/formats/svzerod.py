"""svZeroDSolver's configuration (SimVascular's open 0D solver, ``pip install svzerod``): the export.

The open-loop tree of a model (``generator.netlist.open_tree``: its compartments, its beds as
RCR outlets, the aortic-valve flow of a hemospice solution as the inflow) as svZeroDSolver's JSON
configuration, in cgs units as SimVascular writes them (dyn/cm^2, cm^3/s, dyn s/cm^5, dyn s^2/cm^5,
cm^5/dyn, dyn s^2/cm^8; svZeroDSolver itself is unit-agnostic). The mapping (docs/svzerod.md):

* a compartment -> a ``BloodVessel`` (``R_poiseuille``, ``C``, ``L``, ``stenosis_coefficient``);
* a node of the tree where segments meet -> a ``NORMAL_JUNCTION`` (equal pressures, flows summed);
* a bed (the paper model: its arteriole node) -> an ``RCR`` boundary condition (``Rp``, ``C``, ``Rd``,
  ``Pd``) on the outlet of its vessel's segment, or of a zero vessel (R = C = L = 0) at a node where it
  branches off or where several vessels end;
* the inflow -> a ``FLOW`` boundary condition (``Q``, ``t`` over one beat) at the root.

What hemospice has and svZeroDSolver cannot express is listed in the file under
``hemospice.approximations``. The text is deterministic: sorted keys, every number to 10
significant digits (``generator.io.files.number``).
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np

from generator._version import __version__
from generator.errors import InputError, Problem
from generator.formats import svzerod_blocks
from generator.io.files import number
from generator.model import units
from generator.model.model import Model
from generator.netlist import open_tree
from generator.simulation.solution import Solution, simulate

FORMAT = "svzerod"
INFLOW_POINTS = 500  # samples of the inflow over one beat (the paper model's step)
UNITS = {"pressure": "dyn/cm^2", "flow": "cm^3/s", "resistance": "dyn s/cm^5", "inertance": "dyn s^2/cm^5",
         "compliance": "cm^5/dyn", "stenosis_coefficient": "dyn s^2/cm^8", "time": "s"}
DEFAULT_BEATS = 10
DEFAULT_STEPS_PER_BEAT = 1000


def cgs(kind: str, value_si: float) -> float:
    """A value in cgs, rounded to the file's 10 significant digits."""
    return float(number(value_si * units.CGS_PER_SI[kind]))


def venous_site(model: Model) -> str:
    """Where the outlets drain in the closed loop: the venules (beds), else the capillaries' outlet."""
    return "venules" if model.data.beds else "capillaries"


def tree_of(model: Model, solution: Solution | None = None, points: int = INFLOW_POINTS) -> open_tree.OpenTree:
    """The open-loop tree of ``model`` with its inflow and outlet pressure from ``solution`` (simulated
    when None): the aortic-valve flow over the last beat, the mean venous pressure."""
    sol = solution if solution is not None else simulate(model)
    q_m3_s = sol.flow_ml_s("aortic") * units.M3_PER_ML
    t, q = open_tree.periodic_inflow(sol.time_s, q_m3_s, sol.period_s, points)
    pd = units.mmhg_to_pa(float(np.mean(sol.pressure_mmhg(venous_site(model)))))
    return open_tree.build(model, t, q, pd)


def _vessel(vid: int, s: open_tree.Segment, bcs: dict[str, str]) -> dict:
    values = {"R_poiseuille": cgs("resistance", s.r), "C": cgs("compliance", s.c), "L": cgs("inertance", s.l),
              "stenosis_coefficient": cgs("stenosis_coefficient", s.s)}
    out = {"vessel_id": vid, "vessel_name": s.name, "vessel_length": 1.0, "zero_d_element_type": "BloodVessel",
           "zero_d_element_values": values}
    if bcs:
        out["boundary_conditions"] = bcs
    return out


def _zero(vid: int, name: str, bcs: dict[str, str]) -> dict:
    return _vessel(vid, open_tree.Segment(name, "", "", "", 0.0, 0.0, 0.0), bcs)


def _network(tree: open_tree.OpenTree) -> tuple[list[dict], list[dict]]:
    """Vessels (segments, then the zero vessels that carry an outlet or the inflow) and junctions."""
    into: dict[str, list[int]] = {}
    out_of: dict[str, list[int]] = {}
    for i, s in enumerate(tree.segments):
        into.setdefault(s.outlet, []).append(i)
        out_of.setdefault(s.inlet, []).append(i)
    at_node: dict[str, list[open_tree.Outlet]] = {}
    for o in tree.outlets:
        at_node.setdefault(o.node, []).append(o)
    bcs: dict[int, dict[str, str]] = {}
    vessels_extra: list[tuple[str, dict[str, str]]] = []
    if len(out_of.get(tree.root, [])) == 1:
        bcs[out_of[tree.root][0]] = {"inlet": "INFLOW"}
    else:
        vessels_extra.append((f"{tree.root}_inflow", {"inlet": "INFLOW"}))
    for node, outs in at_node.items():
        if len(outs) == 1 and len(into.get(node, [])) == 1 and not out_of.get(node):
            bcs.setdefault(into[node][0], {})["outlet"] = outs[0].name
        else:
            vessels_extra += [(f"{o.name}_carrier", {"outlet": o.name}) for o in outs]
    vessels = [_vessel(i, s, bcs.get(i, {})) for i, s in enumerate(tree.segments)]
    extra_id = {}
    for name, bc in vessels_extra:
        extra_id[name] = len(vessels)
        vessels.append(_zero(len(vessels), name, bc))
    junctions = []
    nodes = list(dict.fromkeys([s.inlet for s in tree.segments] + [s.outlet for s in tree.segments]))
    for node in nodes:
        inlets = list(into.get(node, []))
        outlets = list(out_of.get(node, []))
        if node == tree.root and f"{tree.root}_inflow" in extra_id:
            inlets.append(extra_id[f"{tree.root}_inflow"])
        outlets += [extra_id[f"{o.name}_carrier"] for o in at_node.get(node, []) if f"{o.name}_carrier" in extra_id]
        if inlets and outlets:
            junctions.append({"junction_name": f"J_{node}", "junction_type": "NORMAL_JUNCTION",
                              "inlet_vessels": inlets, "outlet_vessels": outlets})
    return vessels, junctions


def _outlet_bc(o: open_tree.Outlet | open_tree.Coronary, period_s: float) -> dict:
    """An RCR outlet, or a CORONARY one (its constant Pim over one beat)."""
    if isinstance(o, open_tree.Coronary):
        r, c, p = (lambda x: cgs("resistance", x)), (lambda x: cgs("compliance", x)), (lambda x: cgs("pressure", x))
        return {"bc_name": o.name, "bc_type": "CORONARY",
                "bc_values": {"Ra1": r(o.ra), "Ra2": r(o.ram), "Rv1": r(o.rv), "Ca": c(o.ca), "Cc": c(o.cim),
                              "Pim": [p(o.pim), p(o.pim)], "t": [0.0, float(number(period_s))], "P_v": p(o.pv)}}
    return {"bc_name": o.name, "bc_type": "RCR",
            "bc_values": {"Rp": cgs("resistance", o.rp), "C": cgs("compliance", o.c), "Rd": cgs("resistance", o.rd),
                          "Pd": cgs("pressure", o.pd)}}


def to_config(tree: open_tree.OpenTree, steps_per_beat: int = DEFAULT_STEPS_PER_BEAT,
              beats: int = DEFAULT_BEATS) -> dict:
    """svZeroDSolver's configuration of the open-loop tree: ``beats`` beats from rest (every
    pressure and flow 0, as hemospice's open-loop deck starts), ``steps_per_beat`` time steps a beat,
    the last beat written."""
    vessels, junctions = _network(tree)
    t = [float(number(t)) for t in tree.inflow_time_s]
    bcs = [{"bc_name": "INFLOW", "bc_type": "PRESSURE", "bc_values": {"P": [cgs("pressure", p) for p in tree.inflow_pressure_pa], "t": t}}
           if tree.inflow_pressure_pa else
           {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [cgs("flow", q) for q in tree.inflow_m3_s], "t": t}}]
    bcs += [_outlet_bc(o, tree.period_s) for o in tree.outlets]
    return {
        "hemospice": {"model": tree.model_name, "version": __version__, "units": UNITS,
                      "units_note": "cgs, as SimVascular writes svZeroDSolver files (svZeroDSolver is unit-agnostic)",
                      "approximations": list(tree.approximations),
                      "periodic": "the inflow is one beat; svZeroDSolver repeats it (its cardiac cycle = the last t)"},
        "simulation_parameters": {"number_of_cardiac_cycles": beats, "number_of_time_pts_per_cardiac_cycle":
                                  steps_per_beat + 1, "output_all_cycles": False, "steady_initial": False},
        "boundary_conditions": bcs, "junctions": junctions, "vessels": vessels}


def export(model: Model, solution: Solution | None = None, steps_per_beat: int = DEFAULT_STEPS_PER_BEAT,
           beats: int = DEFAULT_BEATS) -> dict:
    """``model`` as svZeroDSolver's configuration (``to_config`` of ``tree_of``)."""
    if not isinstance(model, Model):
        raise InputError([Problem("export", "expects a generator.Model (for example Model.default())",
                                  value=type(model).__name__)])
    config = to_config(tree_of(model, solution), steps_per_beat, beats)
    config["hemospice"]["convention"] = model.options.convention  # the inductances' (svzerod_model reads it)
    return config


MARK = '{"hemospice": '  # the file's first line starts so (what --overwrite guards)


def dumps(config: dict) -> str:
    """The file's text: the ``hemospice`` metadata on the first line, then the rest with sorted keys
    and a two-space indent, a final newline (byte-identical for one config)."""
    meta = json.dumps(config["hemospice"], sort_keys=True, allow_nan=False)
    rest = json.dumps({k: v for k, v in config.items() if k != "hemospice"}, sort_keys=True, indent=2,
                      allow_nan=False)
    return f"{MARK}{meta},{rest[1:]}\n"


def run(config: dict):
    """svZeroDSolver's result of ``config`` (its DataFrame: name, time, flow_in, flow_out, pressure_in,
    pressure_out); an InputError when the ``svzerod`` package is missing."""
    try:
        import svzerod
    except ImportError:
        raise InputError([Problem("svzerod", "svZeroDSolver's Python package is not installed",
                                  allowed="pip install svzerod (or 'hemospice[test]')")]) from None
    return svzerod.simulate({k: v for k, v in config.items() if k != "hemospice"})


# --- import: a configuration back into the open-loop tree -------------------------------------------
SUPPORTED = {"vessels": tuple(svzerod_blocks.VESSELS), "junctions": ("NORMAL_JUNCTION", "BloodVesselJunction"),
             "boundary_conditions": ("FLOW", "RCR", "RESISTANCE", "PRESSURE", "CORONARY", "CORONARY_VAR_RES")}
INFLOWS = ("FLOW", "PRESSURE")  # at a vessel's inlet: a flow (a current source) or a pressure (a voltage source)
OUTLETS = ("RCR", "RESISTANCE", "PRESSURE", "CORONARY", "FLOW", "CORONARY_VAR_RES")  # RCR and RESISTANCE: constant values only
PARAMETERS = {"FLOW": ("Q", "t"), "PRESSURE": ("P",), "RCR": ("Rp", "C", "Rd", "Pd"), "RESISTANCE": ("R", "Pd"),
              "CORONARY": ("Ra1", "Ra2", "Rv1", "Ca", "Cc", "Pim", "P_v"),
              "CORONARY_VAR_RES": ("Ra1", "Ra2_min", "Ra2_max", "Rv1", "Ca", "Cc", "Pim", "P_v", "T_vc", "T_vr")}  # what the import reads of each


def block_type_problems(config: dict, supported: dict[str, tuple[str, ...]]) -> list[Problem]:
    """Each vessel, junction and boundary condition whose type is not among ``supported``'s (a reader's own list:
    ``SUPPORTED`` here, ``svzerod_loop.SUPPORTED`` for a file with valves or chambers)."""
    kinds = {"vessels": "zero_d_element_type", "junctions": "junction_type", "boundary_conditions": "bc_type"}
    problems = []
    for key, field in kinds.items():
        for item in config.get(key, []):
            kind = item.get(field, "NORMAL_JUNCTION" if key == "junctions" else None)
            if kind not in supported[key]:
                problems.append(Problem(f"svZeroDSolver {key}", "block type not supported by the import", value=str(kind),
                                        allowed=", ".join(supported[key])))
    return problems


def _unsupported(config: dict) -> list[Problem]:
    problems = block_type_problems(config, SUPPORTED)
    for key in sorted(set(config) - {"vessels", "junctions", "boundary_conditions", "simulation_parameters",
                                      "description", "hemospice", "initial_condition"}):
        problems.append(Problem("svZeroDSolver configuration", "section not supported by the import", value=key,
                                allowed="vessels, junctions, boundary_conditions, simulation_parameters, initial_condition"))
    return problems + _ends(config) + svzerod_blocks.junction_problems(config) + svzerod_blocks.initial_problems(config)


def _ends(config: dict) -> list[Problem]:
    """At least one inflow (FLOW or PRESSURE at a vessel's inlet); outlets RCR, RESISTANCE (constant),
    PRESSURE, CORONARY or FLOW; one cardiac cycle (``svzerod_blocks``)."""
    at_inlet = {v.get("boundary_conditions", {}).get("inlet") for v in config.get("vessels", [])} - {None}
    problems = []
    for b in config.get("boundary_conditions", []):
        bc_type, where = b.get("bc_type"), f"svZeroDSolver boundary condition {b.get('bc_name')}"
        missing = [k for k in PARAMETERS.get(bc_type, ()) if k not in b.get("bc_values", {})]
        if b.get("bc_name") in at_inlet and bc_type == "PRESSURE" and "t" not in b.get("bc_values", {}):
            missing.append("t")
        if missing:
            problems.append(Problem(where, "parameters missing", value=", ".join(missing),
                                    allowed=", ".join(PARAMETERS[bc_type])))
        if bc_type in OUTLETS + INFLOWS:
            problems += svzerod_blocks.end_problems(b, b.get("bc_name") in at_inlet)
    inflows = [b for b in config.get("boundary_conditions", []) if b.get("bc_name") in at_inlet]
    if not inflows or any(b.get("bc_type") not in INFLOWS for b in inflows):
        problems.append(Problem("svZeroDSolver boundary_conditions", "the import needs inflows FLOW or PRESSURE at "
                                "vessels' inlets (at least one)", value=", ".join(str(b.get("bc_type")) for b in inflows)
                                or "none", allowed="FLOW, PRESSURE"))
    return problems + svzerod_blocks.period_problems(config)


def _nodes(config: dict) -> dict[tuple[int, str], str]:
    """(vessel id, "in" | "out") -> node name: a junction's name joins its vessels' ends; a zero vessel
    (R = C = L = 0, no stenosis) joins its own two ends."""
    parent: dict[str, str] = {}

    def find(n: str) -> str:
        while parent.setdefault(n, n) != n:
            n = parent[n]
        return n

    def join(a: str, b: str) -> None:
        ra, rb = find(a), find(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)

    by_name = {v["vessel_name"]: v["vessel_id"] for v in config["vessels"]}
    for j in config.get("junctions", []):
        name = j["junction_name"][2:] if j["junction_name"].startswith("J_") else j["junction_name"]
        # vessels by id (inlet_vessels) or by name (inlet_blocks)
        for vid in j.get("inlet_vessels", [by_name[n] for n in j.get("inlet_blocks", [])]):
            join(name, f"{vid}:out")
        for k, vid in enumerate(j.get("outlet_vessels", [by_name[n] for n in j.get("outlet_blocks", [])])):
            join(svzerod_blocks.junction_outlet_node(j, name, k), f"{vid}:in")
    for v in config["vessels"]:
        if svzerod_blocks.is_zero_vessel(v):
            join(f"{v['vessel_id']}:in", f"{v['vessel_id']}:out")
    names: dict[str, str] = {}
    for n in list(parent):  # a node is named by a junction when it has one, else by a vessel end
        root = find(n)
        if ":" not in n and (root not in names or ":" in names[root]):
            names[root] = n
        names.setdefault(root, n.replace(":", "_"))
    return {(v["vessel_id"], end): names[find(f"{v['vessel_id']}:{end}")] if f"{v['vessel_id']}:{end}" in parent
            else f"{v['vessel_name']}_{end}" for v in config["vessels"] for end in ("in", "out")}


def _outlet(bc: dict, node: str) -> open_tree.Outlet | open_tree.Coronary:
    """An RCR, RESISTANCE (R to Pd), PRESSURE (P held; a time-varying one by its source) or CORONARY /
    CORONARY_VAR_RES outlet (a time-varying Pim by its source), SI."""
    v = {k: (x[0] if isinstance(x, list) else x) for k, x in bc["bc_values"].items()}
    r, c, p = (units.CGS_PER_SI[k] for k in ("resistance", "compliance", "pressure"))
    if bc["bc_type"] == "RCR":
        return open_tree.Outlet(bc["bc_name"], node, v["Rp"] / r, v["C"] / c, v["Rd"] / r, v["Pd"] / p)
    if bc["bc_type"] == "CORONARY_VAR_RES":
        return open_tree.VarResCoronary(bc["bc_name"], node, v["Ra1"] / r, v["Ra2_min"] / r, v["Rv1"] / r, v["Ca"] / c,
                                        v["Cc"] / c, v["Pim"] / p, v["P_v"] / p, ram_max=v["Ra2_max"] / r, t_vc=v["T_vc"],
                                        t_vr=v["T_vr"])
    if bc["bc_type"] == "CORONARY":
        return open_tree.Coronary(bc["bc_name"], node, v["Ra1"] / r, v["Ra2"] / r, v["Rv1"] / r, v["Ca"] / c, v["Cc"] / c,
                                  v["Pim"] / p, v["P_v"] / p)
    if bc["bc_type"] == "RESISTANCE":
        return open_tree.Outlet(bc["bc_name"], node, 0.0, 0.0, v["R"] / r, v["Pd"] / p)
    return open_tree.Outlet(bc["bc_name"], node, 0.0, 0.0, 0.0, v["P"] / p)


def to_tree(config: dict, root: str = "aortic_root") -> open_tree.OpenTree:
    """An svZeroDSolver configuration as hemospice's network (SI; its deck: ``open_tree.circuit``): the blocks of
    ``SUPPORTED`` (BloodVessel, BloodVesselCRL, BloodVesselRC; NORMAL_JUNCTION, BloodVesselJunction; FLOW and
    PRESSURE inflows, RCR, RESISTANCE, PRESSURE, FLOW, CORONARY and CORONARY_VAR_RES outlets; ``initial_condition``)
    read by ``_read_tree``, or a file with valves or chambers by ``svzerod_loop.to_tree``; zero vessels join their two
    ends. Other blocks: an InputError naming each (docs/svzerod.md)."""
    from generator.formats import svzerod_loop  # valves and chambers: its network reader

    loop = svzerod_loop.applies(config)
    problems = svzerod_loop.problems(config) if loop else _unsupported(config)
    if problems:
        raise InputError(problems)
    try:
        return svzerod_loop.to_tree(config, root, _outlet) if loop else _read_tree(config, root)
    except (KeyError, TypeError, IndexError, StopIteration) as exc:  # a key, a vessel or a name the file lacks
        raise InputError([Problem("svZeroDSolver configuration", "malformed: an entry lacks or misnames a key, a vessel "
                                  "id or a boundary condition", value=f"{type(exc).__name__}: {exc}",
                                  allowed="svZeroDSolver's configuration format (its documentation)")]) from None


def _segment(v: dict, a: str, b: str) -> open_tree.Segment:
    """A vessel (BloodVessel, BloodVesselCRL, BloodVesselRC) between nodes ``a`` and ``b``, SI."""
    values, cgs_si = svzerod_blocks.vessel_values(v), units.CGS_PER_SI
    return open_tree.Segment(v["vessel_name"], v["vessel_name"].rsplit("_", 1)[0], a, b,
                             values.get("R_poiseuille", 0.0) / cgs_si["resistance"], values.get("C", 0.0) / cgs_si["compliance"],
                             values.get("L", 0.0) / cgs_si["inertance"],
                             values.get("stenosis_coefficient", 0.0) / cgs_si["stenosis_coefficient"], svzerod_blocks.layout(v))


def _ends_of(config: dict, nodes: dict, bcs: dict) -> tuple[list, list, tuple[str, str]]:
    """The outlets, the sources (further inflows, FLOW and time-varying PRESSURE outlets, a varying Pim),
    the first inflow's boundary condition name and node."""
    outlets, sources, first = [], [], None
    for v in config["vessels"]:
        ends, vid = v.get("boundary_conditions", {}), v["vessel_id"]
        if "inlet" in ends:
            if first is None:
                first = (ends["inlet"], nodes[(vid, "in")])
            else:
                sources.append(svzerod_blocks.inflow_source(bcs[ends["inlet"]], nodes[(vid, "in")]))
        if "outlet" in ends:
            bc, node = bcs[ends["outlet"]], nodes[(vid, "out")]
            source = svzerod_blocks.outlet_source(bc, node)
            if source is not None:
                sources.append(source)
                continue
            pim = svzerod_blocks.pim_source(bc) if bc["bc_type"] in ("CORONARY", "CORONARY_VAR_RES") else None
            outlet = _outlet(bc, node)
            if isinstance(outlet, open_tree.VarResCoronary):
                outlet = dataclasses.replace(outlet, cycle_s=svzerod_blocks.cycle_s(config))
            outlets.append(outlet if pim is None else dataclasses.replace(outlet, pim_source=True))
            sources += [pim] if pim is not None else []
    return outlets, sources, first


def _read_tree(config: dict, root: str) -> open_tree.OpenTree:
    nodes = _nodes(config)
    bcs = {b["bc_name"]: b for b in config["boundary_conditions"]}
    outlets, sources, (inflow_name, inflow_node) = _ends_of(config, nodes, bcs)
    segments = [_segment(v, nodes[(v["vessel_id"], "in")], nodes[(v["vessel_id"], "out")]) for v in config["vessels"]
                if nodes[(v["vessel_id"], "in")] != nodes[(v["vessel_id"], "out")]] + svzerod_blocks.junction_segments(config, nodes)
    rename = {inflow_node: root}
    segments = [dataclasses.replace(s, inlet=rename.get(s.inlet, s.inlet), outlet=rename.get(s.outlet, s.outlet))
                for s in segments]
    order = list(bcs)  # the outlets in the file's order of boundary conditions
    outlets = [dataclasses.replace(o, node=rename.get(o.node, o.node)) for o in sorted(outlets, key=lambda o: order.index(o.name))]
    sources = [dataclasses.replace(x, node=rename.get(x.node, x.node)) for x in sources]
    inflow = bcs[inflow_name]
    values, pressure = inflow["bc_values"], inflow["bc_type"] == "PRESSURE"
    meta = config.get("hemospice", {})
    source = meta["model"] if "model" in meta else "svzerod"  # the model a hemospice export names, else the format
    q = () if pressure else tuple(x / units.CGS_PER_SI["flow"] for x in values["Q"])
    p = tuple(x / units.CGS_PER_SI["pressure"] for x in values["P"]) if pressure else ()
    times, cycle = tuple(float(t) for t in values["t"]), svzerod_blocks.cycle_s(config)
    if pressure:  # a single point: a constant over svZeroDSolver's cycle
        times, p = svzerod_blocks.one_cycle(times, p, cycle)
    else:
        times, q = svzerod_blocks.one_cycle(times, q, cycle)
    return open_tree.OpenTree(source, root, tuple(segments), tuple(outlets), times, q,
                              tuple(meta.get("approximations", ())), p, sources=tuple(sources),
                              initial=svzerod_blocks.initial_state(config, segments, outlets))


# --- the import's file and what it says of it (``hemospice import --format svzerod``) ----------------
MAX_CONFIG_BYTES = 50_000_000  # a configuration of thousands of vessels is a few MB
IMPORT_APPROXIMATIONS = (
    "BloodVessel: R, the stenosis loss, C and L in svZeroDSolver's order (C between R and L): the same equations",
    "a zero vessel (R = C = L = 0) joins its two ends; a zero R or L of a vessel is a 0 V source, a zero C left out",
    "the deck starts from rest (every C and L at 0), or from the file's initial_condition (its C voltages and L "
    "currents); svZeroDSolver may start from its steady solution (steady_initial): the same periodic state, a "
    "different first cycle",
    "a time-varying boundary condition is linear between its points, as svZeroDSolver interpolates it; the deck "
    "differentiates the pieces exactly (a C at a held pressure carries C times each piece's slope), svZeroDSolver "
    "over its own time steps",
)


def load(path) -> dict:
    """An svZeroDSolver configuration read from ``path`` (bounded, ``io.reading``): a JSON object with a
    ``vessels`` and a ``boundary_conditions`` list, else an InputError saying what it lacks."""
    from generator.io import reading

    config = reading.load_json(reading.read_text(path, MAX_CONFIG_BYTES), str(path))
    lacks = [k for k in ("vessels", "boundary_conditions") if not isinstance(config, dict) or not isinstance(config.get(k), list)]
    if lacks:
        raise InputError([Problem(str(path), "not an svZeroDSolver configuration: no list of " + " and ".join(lacks),
                                  allowed="a JSON object with 'vessels' and 'boundary_conditions' lists")])
    from generator.formats import svzerod_shape

    if problems := svzerod_shape.problems(config, str(path)):  # an entry that is no object
        raise InputError(problems)
    return config


def deck_run(config: dict) -> tuple[int, int]:
    """(steps a beat, beats) of the deck: the file's ``simulation_parameters`` (time points a cycle - 1,
    cardiac cycles), else 1000 and 10."""
    params = config.get("simulation_parameters", {})
    points = int(params.get("number_of_time_pts_per_cardiac_cycle", DEFAULT_STEPS_PER_BEAT + 1))
    return max(points - 1, 1), max(int(params.get("number_of_cardiac_cycles", DEFAULT_BEATS)), 1)


def describe(config: dict, tree: open_tree.OpenTree) -> list[str]:
    """What the import read (vessels, junctions, outlets by type, the inflow) and its approximations."""
    from generator.formats import svzerod_loop

    if svzerod_loop.applies(config):
        return svzerod_loop.describe(config, tree, IMPORT_APPROXIMATIONS[:2])
    kinds: dict[str, int] = {}
    outlet_names = {o.name for o in tree.outlets}
    for b in config["boundary_conditions"]:
        if b["bc_name"] in outlet_names:
            kinds[b["bc_type"]] = kinds.get(b["bc_type"], 0) + 1
    inflow = "pressure" if tree.inflow_pressure_pa else "flow"
    values = tree.inflow_pressure_pa if tree.inflow_pressure_pa else tree.inflow_m3_s
    unit, scale = ("mmHg", 1 / units.PA_PER_MMHG) if tree.inflow_pressure_pa else ("ml/s", 1 / units.M3_PER_ML)
    mean = float(np.trapezoid(values, tree.inflow_time_s)) / tree.period_s if tree.period_s > 0 else float(values[0])
    lines = [f"read {len(config['vessels'])} vessels ({len(tree.segments)} with elements), "
             f"{len(config.get('junctions', []))} junctions, {len(tree.outlets)} outlets ("
             + ", ".join(f"{n} {k}" for k, n in sorted(kinds.items())) + ")",
             f"inflow: {inflow} over a period of {number(tree.period_s)} s, {len(values)} points, mean "
             f"{number(mean * scale)} {unit} (time-averaged), at {tree.root}"]
    if tree.sources:  # further inflows, FLOW and time-varying PRESSURE outlets, a varying Pim
        lines.append(f"further sources: {len(tree.sources)} (" + ", ".join(f"{x.element} {x.drive} at {x.node}"
                                                                             for x in tree.sources) + ")")
    if tree.initial:
        lines.append(f"initial state: {len(tree.initial)} capacitors and inductors from initial_condition")
    return lines + ["approximations:"] + [f"  {a}" for a in IMPORT_APPROXIMATIONS + tuple(tree.approximations)]
