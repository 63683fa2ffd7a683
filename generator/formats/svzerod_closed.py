"""svZeroDSolver's ``closed_loop_blocks`` (its lumped heart, ClosedLoopHeartAndPulmonary), ClosedLoopRCR outlets and
ClosedLoopCoronaryLeft/Right (Pim from the heart's left or right ventricle),
for the import's network reader (``svzerod_loop``). As svZeroDSolver joins them (create_closed_loop in
SimulationParameters.cpp): the heart is the block ``CLH``; a junction ``J_heart_inlet`` joins every ClosedLoopRCR with
``closed_loop_outlet`` true and every closed-loop coronary to it, a junction ``J_heart_outlet`` joins it to its
``outlet_blocks``; the heart's ``cardiac_cycle_period`` is the model's cycle (a different
``simulation_parameters.cardiac_period`` is refused, as there). Internal variables' initial values: ``V_RA:CLH`` ...
(``closed_loop_heart.VARIABLES``), ``P_c:RCR``, ``volume_im:CORONARY``.
The equations: ``netlist.closed_loop_heart``.
"""

from __future__ import annotations

from generator.errors import Problem
from generator.formats import svzerod_blocks
from generator.model import units
from generator.netlist import closed_loop_heart

CGS = units.CGS_PER_SI
HEART = "CLH"  # svZeroDSolver's name of the heart block
HEART_TYPE = "ClosedLoopHeartAndPulmonary"
RCR = "ClosedLoopRCR"
RCR_PARAMETERS = ("Rp", "C", "Rd", "closed_loop_outlet")
CORONARIES = {"ClosedLoopCoronaryLeft": ("iml", "lv"), "ClosedLoopCoronaryRight": ("imr", "rv")}  # its Pim: im P_ventricle
CORONARY_PARAMETERS = ("Ra", "Ram", "Rv", "Ca", "Cim")
BLOCKS = (RCR, *CORONARIES)  # boundary conditions that are closed-loop blocks
ELASTANCE = CGS["pressure"] / CGS["flow"]
# each heart parameter's cgs-per-SI factor (svZeroDSolver's units are the file's; the import reads them as cgs)
FACTORS = {**{k: 1.0 for k in ("Tsa", "tpwave", "iml", "imr")},
           **{k: ELASTANCE for k in ("Erv_s", "Elv_s", "Emax_ra", "Emax_la")},
           **{k: CGS["inertance"] for k in ("Lra_v", "Lrv_a", "Lla_v", "Llv_a")},
           **{k: CGS["resistance"] for k in ("Rra_v", "Rrv_a", "Rla_v", "Rlv_ao", "Rpd")},
           **{k: CGS["flow"] for k in ("Vrv_u", "Vlv_u", "Vaso_ra", "Vaso_la")},
           **{k: CGS["compliance"] for k in ("Cp", "Cpa")}, **{k: CGS["pressure"] for k in ("Kxp_ra", "Kxp_la")},
           **{k: 1 / CGS["flow"] for k in ("Kxv_ra", "Kxv_la")}}
APPROXIMATION = ("the heart block's four valves: svZeroDSolver's switch (closed when P_up <= P_down and Q <= 0) as a step "
                 "u() of the same two signs in a B source's conductance, closed leaking 1e-7 of the open one (svZeroDSolver: "
                 "no flow); the left atrium fills with the right ventricle's flow, as svZeroDSolver writes it")
VARIABLE_FACTORS = {"V": CGS["flow"], "Q": CGS["flow"], "P": CGS["pressure"]}


def applies(config: dict) -> bool:
    return "closed_loop_blocks" in config


def closed_outlets(config: dict) -> list[str]:
    """The boundary conditions svZeroDSolver joins to the heart's inlet (a ClosedLoopRCR with closed_loop_outlet, every
    closed-loop coronary)."""
    return [b["bc_name"] for b in config.get("boundary_conditions", []) if b.get("bc_type") in CORONARIES
            or (b.get("bc_type") == RCR and b.get("bc_values", {}).get("closed_loop_outlet") is True)]


def _heart(config: dict) -> dict | None:
    return next((b for b in config.get("closed_loop_blocks", []) if b.get("closed_loop_type") == HEART_TYPE), None)


def with_junctions(config: dict) -> dict:
    """``config`` with svZeroDSolver's two heart junctions (J_heart_inlet, J_heart_outlet) among its junctions."""
    heart = _heart(config)
    if heart is None:
        return config
    joins = [{"junction_name": "J_heart_inlet", "junction_type": "NORMAL_JUNCTION", "inlet_blocks": closed_outlets(config),
              "outlet_blocks": [HEART]},
             {"junction_name": "J_heart_outlet", "junction_type": "NORMAL_JUNCTION", "inlet_blocks": [HEART],
              "outlet_blocks": list(heart.get("outlet_blocks", []))}]
    return {**config, "junctions": list(config.get("junctions", [])) + joins}


def problems(config: dict) -> list[Problem]:
    """A closed-loop block other than one ClosedLoopHeartAndPulmonary, its parameters missing, a cycle that differs
    from simulation_parameters' (svZeroDSolver's own refusal), a ClosedLoopRCR without closed_loop_outlet."""
    blocks, out = config.get("closed_loop_blocks", []), []
    for b in blocks:
        if b.get("closed_loop_type") != HEART_TYPE:
            out.append(Problem("svZeroDSolver closed_loop_blocks", "closed-loop block type not supported by the import",
                               value=str(b.get("closed_loop_type")), allowed=HEART_TYPE))
    hearts = [b for b in blocks if b.get("closed_loop_type") == HEART_TYPE]
    if len(hearts) > 1:
        out.append(Problem("svZeroDSolver closed_loop_blocks", f"only one {HEART_TYPE} can be included (as svZeroDSolver)",
                           value=str(len(hearts)), allowed="1"))
    for h in hearts[:1]:
        where = f"svZeroDSolver {HEART_TYPE}"
        if missing := [k for k in closed_loop_heart.HEART_PARAMETERS if k not in h.get("parameters", {})]:
            out.append(Problem(where, "parameters missing", value=", ".join(missing),
                               allowed=", ".join(closed_loop_heart.HEART_PARAMETERS)))
        own = config.get("simulation_parameters", {}).get("cardiac_period")
        if "cardiac_cycle_period" not in h:
            out.append(Problem(where, "parameters missing", value="cardiac_cycle_period", allowed="cardiac_cycle_period"))
        elif own is not None and float(own) != float(h["cardiac_cycle_period"]):
            out.append(Problem("svZeroDSolver configuration", f"{svzerod_blocks.INCONSISTENT} (svZeroDSolver refuses it too)",
                               value=f"{float(h['cardiac_cycle_period']):g} s: {HEART_TYPE}; {float(own):g} s: "
                                     "simulation_parameters.cardiac_period", allowed="one cardiac cycle period"))
    for b in config.get("boundary_conditions", []):
        if b.get("bc_type") in CORONARIES:
            out += _coronary_problems(b, bool(hearts))
        if b.get("bc_type") != RCR:
            continue
        where, values = f"svZeroDSolver boundary condition {b.get('bc_name')}", b.get("bc_values", {})
        if missing := [k for k in RCR_PARAMETERS if k not in values]:
            out.append(Problem(where, "parameters missing", value=", ".join(missing), allowed=", ".join(RCR_PARAMETERS)))
        elif values["closed_loop_outlet"] is not True or not hearts:
            out.append(Problem(where, f"a {RCR} must drain into the {HEART_TYPE} (closed_loop_outlet true, one heart block)",
                               value=f"closed_loop_outlet {values['closed_loop_outlet']}, {len(hearts)} heart blocks",
                               allowed=f"closed_loop_outlet true and one {HEART_TYPE}"))
    return out


def _coronary_problems(b: dict, heart: bool) -> list[Problem]:
    where, values = f"svZeroDSolver boundary condition {b.get('bc_name')}", b.get("bc_values", {})
    out = []
    if missing := [k for k in CORONARY_PARAMETERS if k not in values]:
        out.append(Problem(where, "parameters missing", value=", ".join(missing), allowed=", ".join(CORONARY_PARAMETERS)))
    if not heart:
        out.append(Problem(where, f"a {b.get('bc_type')} takes its Pim from the {HEART_TYPE}, which the file lacks",
                           value="no heart block", allowed=f"one {HEART_TYPE} in closed_loop_blocks"))
    return out


def period(config: dict) -> float | None:
    heart = _heart(config)
    return float(heart["cardiac_cycle_period"]) if heart else None


def reads_initial(key: str, config: dict) -> bool:
    """An initial_condition entry of a closed-loop block's internal variable (V_RA:CLH ..., P_c:RCR)."""
    variable, _, block = key.partition(":")
    return (block == HEART and variable in closed_loop_heart.VARIABLES) or (variable == "P_c" and block in closed_outlets(config)) \
        or (variable == "volume_im" and block in closed_outlets(config))


def heart(config: dict, node, fourier: tuple[tuple[str, float], ...]) -> closed_loop_heart.Heart:
    """The heart block (SI) between the nodes ``node('CLH:in')`` and ``node('CLH:out')``."""
    h, ic = _heart(config), config.get("initial_condition", {})
    params = tuple((k, float(h["parameters"][k]) / FACTORS[k]) for k in closed_loop_heart.HEART_PARAMETERS)
    initial = tuple((v, float(ic[f"{v}:{HEART}"]) / VARIABLE_FACTORS[v[0]]) for v in closed_loop_heart.VARIABLES
                    if f"{v}:{HEART}" in ic)
    p_out = float(ic.get(f"pressure:{HEART}:J_heart_outlet", ic.get("pressure_all", 0.0))) / CGS["pressure"]
    initial += (("P_ao", p_out),) if p_out else ()  # the aorta's C: the heart's outlet pressure
    return closed_loop_heart.Heart(HEART, node(f"{HEART}:in"), node(f"{HEART}:out"), float(h["cardiac_cycle_period"]),
                                   params, fourier, initial)


def rcr(bc: dict, node, config: dict) -> closed_loop_heart.ClosedLoopRCR:
    v, name = bc["bc_values"], bc["bc_name"]
    ic = config.get("initial_condition", {})
    pc0 = float(ic.get(f"P_c:{name}", ic.get("pressure_all", 0.0))) / CGS["pressure"]  # pressure_all: as svZeroDSolver
    return closed_loop_heart.ClosedLoopRCR(name, node(f"{name}:in"), node(f"{name}:out"), v["Rp"] / CGS["resistance"],
                                           v["C"] / CGS["compliance"], v["Rd"] / CGS["resistance"], pc0)


def coronary(bc: dict, node, config: dict, heart: closed_loop_heart.Heart) -> closed_loop_heart.ClosedLoopCoronary:
    """A ClosedLoopCoronaryLeft/Right (SI); Ca starts at P_in - Ra Q_in of pressure_all/flow_all (svZeroDSolver's
    default of its inlet's variables), Cim at volume_im:NAME (else 0)."""
    v, name, ic = bc["bc_values"], bc["bc_name"], config.get("initial_condition", {})
    key, chamber = CORONARIES[bc["bc_type"]]
    ra = v["Ra"] / CGS["resistance"]
    pa0 = float(ic.get("pressure_all", 0.0)) / CGS["pressure"] - ra * float(ic.get("flow_all", 0.0)) / CGS["flow"]
    return closed_loop_heart.ClosedLoopCoronary(
        name, bc["bc_type"], node(f"{name}:in"), node(f"{name}:out"), ra, v["Ram"] / CGS["resistance"],
        v["Rv"] / CGS["resistance"], v["Ca"] / CGS["compliance"], v["Cim"] / CGS["compliance"], heart.value(key),
        f"{heart.name}_{chamber}", pa0, float(ic.get(f"volume_im:{name}", 0.0)) / CGS["flow"])
