"""More of svZeroDSolver's blocks for the import (``svzerod.to_tree``): vessels in other layouts, the
BloodVesselJunction, the cardiac cycle, and the time-varying boundary conditions that become sources of the deck.

* ``BloodVesselCRL`` (R_poiseuille, C, L, stenosis_coefficient) and ``BloodVesselRC`` (Rpd, Cp): a
  segment with that layout (equations: ``netlist.open_blocks``).
* The cardiac cycle, as svZeroDSolver takes it (its ``Model::add_parameter`` and ``Solver``): every
  parameter given as a list of more than one value is periodic over ``t[-1] - t[0]``; two such periods
  that differ, or one that differs from ``simulation_parameters.cardiac_period``, is its error
  "Inconsistent cardiac cycle period defined in parameters": the import refuses the file with it.
* Sources (``open_blocks.Source``): every inflow after the first (FLOW: a flow into its vessel's inlet;
  PRESSURE: the inlet's pressure), a FLOW at an outlet (svZeroDSolver's Q leaves the vessel), a PRESSURE
  outlet whose P varies, a CORONARY's time-varying Pim (in place of its DC source). Each is linear
  between its points over one cycle (svZeroDSolver's interpolation), repeated.
* RCR and RESISTANCE values are scalars in svZeroDSolver: a list there is refused by name.
* ``BloodVesselJunction`` (one inlet; ``junction_values`` R_poiseuille, L, stenosis_coefficient, a list of
  one value an outlet): its inlet is a node, and each outlet i a segment of its own from there to the
  outlet vessel's inlet, a BloodVessel without C::

      Q_in = sum_i Q_out,i,   P_in - P_out,i = (R_i + S_i |Q_out,i|) Q_out,i + L_i dQ_out,i/dt
"""

from __future__ import annotations

from generator.errors import Problem
from generator.model import units
from generator.netlist import open_blocks, open_tree

VESSELS = {"BloodVessel": "", "BloodVesselCRL": "CRL", "BloodVesselRC": "RC"}  # type -> open_tree layout
VALUES = {"BloodVesselRC": {"Rpd": "R_poiseuille", "Cp": "C"}}  # svZeroDSolver's names -> BloodVessel's
INCONSISTENT = "Inconsistent cardiac cycle period defined in parameters"  # svZeroDSolver's error, verbatim
CGS = units.CGS_PER_SI


def vessel_values(v: dict) -> dict[str, float]:
    """A vessel's values under BloodVessel's names (R_poiseuille, C, L, stenosis_coefficient), cgs."""
    rename = VALUES.get(v.get("zero_d_element_type"), {})
    return {rename.get(k, k): x for k, x in v.get("zero_d_element_values", {}).items()}


def is_zero_vessel(v: dict) -> bool:
    """A vessel of no R, C, L or stenosis (under BloodVessel's names: an RC's Rpd and Cp count): the imports
    join its two ends into one node."""
    return not any(vessel_values(v).get(k, 0.0) for k in ("R_poiseuille", "C", "L", "stenosis_coefficient"))


def layout(v: dict) -> str:
    return VESSELS[v.get("zero_d_element_type", "BloodVessel")]


def varying(b: dict) -> list[str]:
    """The parameters of a boundary condition given as a list of more than one value (t aside)."""
    return sorted(k for k, x in b.get("bc_values", {}).items() if k != "t" and isinstance(x, list) and len(x) > 1)


def differs(b: dict) -> list[str]:
    """The parameters whose values differ over the cycle (a list of equal values is a constant)."""
    return [k for k in varying(b) if len(set(b["bc_values"][k])) > 1]


def period_problems(config: dict) -> list[Problem]:
    """svZeroDSolver's check of the cardiac cycle: one period over every time-varying parameter and
    ``cardiac_period``."""
    periods: dict[float, list[str]] = {}
    for b in config.get("boundary_conditions", []):
        t = b.get("bc_values", {}).get("t")
        if varying(b) and isinstance(t, list) and len(t) > 1 and all(isinstance(x, (int, float)) for x in t):
            periods.setdefault(float(t[-1]) - float(t[0]), []).append(str(b.get("bc_name")))
    given = config.get("simulation_parameters", {}).get("cardiac_period", -1.0)
    if isinstance(given, (int, float)) and given >= 0 and periods:
        periods.setdefault(float(given), []).append("simulation_parameters.cardiac_period")
    if len(periods) < 2:
        return []
    value = "; ".join(f"{p:g} s: {', '.join(names)}" for p, names in sorted(periods.items()))
    return [Problem("svZeroDSolver configuration", f"{INCONSISTENT} (svZeroDSolver refuses it too)", value=value,
                    allowed="one period t[-1] - t[0] of every time-varying parameter and cardiac_period")]


def cycle_s(config: dict) -> float:
    """svZeroDSolver's cardiac cycle: the period of its time-varying parameters, else ``cardiac_period``, else 1 s."""
    for b in config.get("boundary_conditions", []):
        if varying(b):
            t = b["bc_values"]["t"]
            return float(t[-1]) - float(t[0])
    given = config.get("simulation_parameters", {}).get("cardiac_period", -1.0)
    return float(given) if given >= 0 else 1.0


def one_cycle(t: tuple[float, ...], values: tuple[float, ...], cycle: float) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """An inflow's times and values over one cycle: a single point (svZeroDSolver: a constant) held over ``cycle``."""
    if len(t) > 1:
        return t, values
    return (0.0, cycle), values[:1] * 2


def end_problems(b: dict, at_inlet: bool) -> list[Problem]:
    """What the import cannot take of one boundary condition's time variation (a CORONARY_VAR_RES's
    T_vc, T_vr must be positive)."""
    where = f"svZeroDSolver boundary condition {b.get('bc_name')}"
    listed = varying(b)
    if b.get("bc_type") == "CORONARY_VAR_RES" and not all(isinstance(b["bc_values"].get(k), (int, float))
                                                          and b["bc_values"][k] > 0 for k in ("T_vc", "T_vr")):
        return [Problem(where, "T_vc and T_vr must be positive times", value=", ".join(
            str(b["bc_values"].get(k)) for k in ("T_vc", "T_vr")), allowed="> 0 s")]
    if listed and "t" not in b.get("bc_values", {}):
        return [Problem(where, "parameters missing", value="t", allowed="t with the time-varying " + ", ".join(listed))]
    if not at_inlet and b.get("bc_type") in ("RCR", "RESISTANCE") and differs(b):
        return [Problem(where, f"a time-varying {b.get('bc_type')} is not supported (svZeroDSolver's values there are "
                        "scalars)", value=", ".join(listed), allowed="one value each")]
    return []


def _series(b: dict, key: str, kind: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    values = b["bc_values"][key]
    values = values if isinstance(values, list) else [values]
    t = b["bc_values"].get("t", [0.0])
    if len(values) == 1:  # a constant: its value at both ends of the cycle
        return (0.0, float(t[-1]) - float(t[0]) or 1.0), (values[0] / CGS[kind],) * 2
    return tuple(float(x) - float(t[0]) for x in t), tuple(x / CGS[kind] for x in values)


def inflow_source(b: dict, node: str) -> open_blocks.Source:
    """A further inflow: FLOW into ``node`` or PRESSURE held there."""
    if b["bc_type"] == "FLOW":
        return open_blocks.Source(f"I_{b['bc_name']}", node, "inflow", *_series(b, "Q", "flow"))
    return open_blocks.Source(f"V_{b['bc_name']}", node, "pressure", *_series(b, "P", "pressure"))


def outlet_source(b: dict, node: str) -> open_blocks.Source | None:
    """A FLOW outlet (drawn from ``node``) or a time-varying PRESSURE outlet as a source; else None."""
    if b["bc_type"] == "FLOW":
        return open_blocks.Source(f"I_{b['bc_name']}", node, "outflow", *_series(b, "Q", "flow"))
    if b["bc_type"] == "PRESSURE" and "P" in differs(b):
        return open_blocks.Source(f"V_{b['bc_name']}_pd", node, "pressure", *_series(b, "P", "pressure"))
    return None


def pim_source(b: dict) -> open_blocks.Source | None:
    """A CORONARY's time-varying Pim (with a compliance Cc to hold it on) as the source of its node."""
    if "Pim" not in differs(b) or not b["bc_values"].get("Cc"):
        return None
    name = b["bc_name"]
    return open_blocks.Source(f"V_{name}_pim", f"{name}_pim", "pressure", *_series(b, "Pim", "pressure"))


JUNCTION_VALUES = ("R_poiseuille", "L", "stenosis_coefficient")  # BloodVesselJunction's, a list each


def _vessel_ids(config: dict, j: dict, side: str) -> list:
    """A junction's inlet or outlet vessel ids (given by id, ``inlet_vessels``, or by name, ``inlet_blocks``)."""
    by_name = {v.get("vessel_name"): v.get("vessel_id") for v in config.get("vessels", [])}
    return list(j.get(f"{side}_vessels", [by_name.get(n) for n in j.get(f"{side}_blocks", [])]))


def junction_outlet_node(j: dict, name: str, k: int) -> str:
    """The node an outlet vessel of a junction starts at: the junction's own for a NORMAL_JUNCTION, the
    end of its k-th segment for a BloodVesselJunction."""
    return f"{name}_out{k}" if j.get("junction_type") == "BloodVesselJunction" else name


def junction_problems(config: dict) -> list[Problem]:
    """A BloodVesselJunction needs one inlet and its three lists of one value an outlet."""
    problems = []
    for j in config.get("junctions", []):
        if j.get("junction_type") != "BloodVesselJunction":
            continue
        where = f"svZeroDSolver junction {j.get('junction_name')}"
        inlets, outlets = _vessel_ids(config, j, "inlet"), _vessel_ids(config, j, "outlet")
        if len(inlets) != 1:  # svZeroDSolver: "Blood vessel junction does not support multiple inlets."
            problems.append(Problem(where, "a BloodVesselJunction has one inlet vessel", value=str(len(inlets)), allowed="1"))
        values = j.get("junction_values", {})
        bad = [k for k in JUNCTION_VALUES if not isinstance(values.get(k), list) or len(values[k]) != len(outlets)]
        if bad:
            problems.append(Problem(where, "junction_values missing or not one value an outlet vessel", value=", ".join(bad),
                                    allowed=f"lists of {len(outlets)}: " + ", ".join(JUNCTION_VALUES)))
    return problems


def junction_segments(config: dict, nodes: dict) -> list[open_tree.Segment]:
    """Each outlet of each BloodVesselJunction as a segment (R, S, L; no C), SI, named <junction>_<k>."""
    out = []
    for j in config.get("junctions", []):
        if j.get("junction_type") != "BloodVesselJunction":
            continue
        inlet = nodes[(_vessel_ids(config, j, "inlet")[0], "out")]
        values = j["junction_values"]
        for k, vid in enumerate(_vessel_ids(config, j, "outlet")):
            out.append(open_tree.Segment(f"{j['junction_name']}_{k}", j["junction_name"], inlet, nodes[(vid, "in")],
                                         values["R_poiseuille"][k] / CGS["resistance"], 0.0, values["L"][k] / CGS["inertance"],
                                         values["stenosis_coefficient"][k] / CGS["stenosis_coefficient"]))
    return out


# --- initial_condition: svZeroDSolver's starting state as the deck's capacitor voltages and inductor currents
def _connections(config: dict) -> dict[str, tuple[str, str]]:
    """vessel name -> (the block upstream, the block downstream): svZeroDSolver names a connection
    '<upstream>:<downstream>' and its variables 'pressure:<connection>', 'flow:<connection>'."""
    by_id = {v.get("vessel_id"): v.get("vessel_name") for v in config.get("vessels", [])}
    ends = {v.get("vessel_name"): [v.get("boundary_conditions", {}).get("inlet"), v.get("boundary_conditions", {}).get("outlet")]
            for v in config.get("vessels", [])}
    for j in config.get("junctions", []):
        for side, index in (("inlet", 1), ("outlet", 0)):
            for vid in _vessel_ids(config, j, side):
                ends.setdefault(by_id.get(vid, vid), [None, None])[index] = j.get("junction_name")
    return {name: (up, down) for name, (up, down) in ends.items()}


def _state(ic: dict, name: str, defaults: dict) -> float:
    """A variable's initial value: its own, else pressure_all / flow_all where svZeroDSolver applies them, else 0."""
    if name in ic:
        return float(ic[name])
    kind = "pressure_all" if name.startswith(("pressure:", "P_c:")) else "flow_all" if name.startswith("flow:") else ""
    return float(defaults.get(kind, 0.0))


def _known(config: dict) -> set[str]:
    """The initial_condition names the import maps: pressure_all, flow_all, every vessel's and BloodVesselJunction
    outlet's connection pressure and flow (those the deck computes from its states are taken as implied),
    an RCR's pressure_c."""
    known = {"pressure_all", "flow_all"}
    for name, (up, down) in _connections(config).items():
        known |= {f"{kind}:{a}:{b}" for kind in ("pressure", "flow") for a, b in ((up, name), (name, down))}
    return known | {f"pressure_c:{b.get('bc_name')}" for b in config.get("boundary_conditions", []) if b.get("bc_type") == "RCR"}


def initial_problems(config: dict) -> list[Problem]:
    """What of ``initial_condition`` the import cannot map: a coronary's state, any other variable (a chamber's)."""
    ic = config.get("initial_condition", {})
    if not isinstance(ic, dict) or not ic:
        return []
    coronaries = [str(b.get("bc_name")) for b in config.get("boundary_conditions", [])
                  if str(b.get("bc_type")).startswith("CORONARY")]
    problems = [Problem("svZeroDSolver initial_condition", "an initial state with a CORONARY outlet is not mapped (its "
                        "volume_im and Ca)", value=", ".join(coronaries), allowed="RCR, RESISTANCE, PRESSURE, FLOW outlets")
                ] if coronaries else []
    left = sorted(set(ic) - _known(config))
    return problems + ([Problem("svZeroDSolver initial_condition", "variables the import does not map onto the deck",
                                value=", ".join(left), allowed="pressure_all, flow_all, pressure:/flow:<block>:<block> "
                                "of the vessels, pressure_c:<RCR>")] if left else [])


def initial_state(config: dict, segments, outlets) -> tuple[tuple[str, float], ...]:
    """The deck's initial (element name, SI value) pairs of ``initial_condition`` (svZeroDSolver's start when
    ``steady_initial`` is false): a BloodVessel's C at P_in - (R + S |Q_in|) Q_in and its L at Q_out, a CRL's
    or RC's C at P_in, a CRL's L at Q_out, a BloodVesselJunction's L at its outlet's flow, an RCR's C at its
    pressure_c; a variable not given is pressure_all or flow_all where svZeroDSolver applies them, else 0."""
    ic = config.get("initial_condition", {})
    if not ic:
        return ()
    defaults = {k: ic[k] for k in ("pressure_all", "flow_all") if k in ic}
    value = lambda name, kind: _state(ic, name, defaults) / CGS[kind]  # noqa: E731
    links, out = _connections(config), []
    by_id = {v.get("vessel_id"): v.get("vessel_name") for v in config.get("vessels", [])}
    junction_outlets = {f"{j['junction_name']}_{k}": by_id.get(vid) for j in config.get("junctions", [])
                        if j.get("junction_type") == "BloodVesselJunction" for k, vid in enumerate(_vessel_ids(config, j, "outlet"))}
    for s in segments:
        if s.name in links:
            up, down = links[s.name]
            p_in, q_in = value(f"pressure:{up}:{s.name}", "pressure"), value(f"flow:{up}:{s.name}", "flow")
            p_c = p_in - (s.r + s.s * abs(q_in)) * q_in if not s.layout else p_in
            out += [(f"C_{s.name}", p_c)] if s.c > 0 else []
            out += [(f"L_{s.name}", value(f"flow:{s.name}:{down}", "flow"))] if s.l > 0 and s.layout != "RC" else []
        elif s.name in junction_outlets and s.l > 0:  # a BloodVesselJunction's outlet k: the flow into its vessel
            out.append((f"L_{s.name}", value(f"flow:{s.vessel}:{junction_outlets[s.name]}", "flow")))
    out += [(f"C_{o.name}", value(f"pressure_c:{o.name}", "pressure")) for o in outlets
            if isinstance(o, open_tree.Outlet) and o.c > 0]
    return tuple(out)
