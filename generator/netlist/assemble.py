"""Model + Experiment -> Circuit: the variant's blocks in loop order, and where to read them.

The paper model's loop, in the order the netlist lists it (one compartment per block shown):

  left_ventricle ─aortic▶ aortic_root ─[arterial tree, 36 vessels]─ arterioles_in
  arterioles_in ─R 72k─ arterioles_out ─R─ capillaries_out ─R─L─ veins_1_out ─R─L─ veins_2_out
  veins_2_out ─R─ right_atrium ─tricuspid▶ right_ventricle ─pulmonary▶ pulm_root
  pulm_root ─R─L─ pulm_arteries_out ─R─ pulm_capillaries_out ─R─ pulm_veins_out
  pulm_veins_out ─R─ left_atrium ─mitral▶ left_ventricle

The loop of each variant is ``Variant.loop`` (generator/model/variants.py); each step names a block
of ``generator.netlist.blocks.REGISTRY``, whose module states its equations and parameters.
``build`` writes the header, runs the blocks, adds the analysis cards and the initial state, and
freezes the blocks' probes into the ``Layout`` (docs/reconstruction.md, docs/architecture.md).
"""

from __future__ import annotations

import os
import shlex
from dataclasses import replace
from pathlib import Path

from generator import resources
from generator._version import __version__
from generator.errors import InputError, Problem
from generator.io.files import number
from generator.model import units
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import blocks, compartments
from generator.netlist.circuit import Circuit
from generator.netlist.initial_state import start_state
from generator.netlist.layout import PROBE_FIELDS, Layout

DIODE_LIBRARY = "../models/diodes.lib"  # as seen from netlists/ of a checkout
LIBRARY_NAME = "diodes.lib"  # beside a deck written anywhere else (``deck_files``), included by this name
INTEGRATION_METHOD = "gear"
# ngspice's absolute current tolerance, set as a flow: its default 1e-12 A is 1.3e-7 ml/s in the
# paper convention (1 A = 133 322 ml/s), so Newton iterated on round-off in every branch current
# (12 iterations a time point at 5 000 compartments against 2.8 now, one beat 26 s against 4.5 s: ngspice
# acct, docs/reconstruction.md). 1e-5 ml/s: 1e-4 ml/s let the aortic root of the physiological model with a
# femoral occlusion jitter by 0.23 mmHg from beat to beat (never steady); 1e-5 gives 0.023
ABSTOL_ML_S = 1e-5
MIN_STEP_S = 1e-6  # a smaller .tran step is refused before anything runs


def include_path(folder: Path | str) -> str:
    """The .include path of the diode library as seen from ``folder`` (relative: a deck and
    the library move together in a checkout). Checked here, before any work, that a deck can
    name it (``text.include_target``: quoted when it has spaces or non-ASCII letters)."""
    from generator.netlist.text import include_target

    path = os.path.relpath(resources.DIODE_LIBRARY, Path(folder).resolve())
    include_target(path)
    return path


def deck(model: Model, experiment: Experiment, folder: Path | str) -> str:
    """The checked netlist text of ``model`` for a deck written into ``folder`` (its .include
    relative to that folder): what ``hemospice generate`` writes."""
    from generator.netlist.circuit import check
    from generator.netlist.text import write

    c, _ = build(model, experiment, diode_library=include_path(folder))
    check(c)
    return write(c)


def committed_folder(folder: Path | str) -> bool:
    """Whether ``folder`` is the checkout's ``netlists/``, where the committed decks lie beside ``models/``
    and include ``../models/diodes.lib`` (byte-identical to what this code makes: scripts/check_identical.py)."""
    return resources.CHECKOUT is not None and Path(folder).resolve() == (resources.CHECKOUT / "netlists").resolve()


def deck_files(model: Model, experiment: Experiment, out: Path | str) -> dict[Path, str]:
    """The files ``hemospice generate -o out`` writes, by path, the library first. Self-contained as a results
    set is (``simulation.publish``): the deck includes ``diodes.lib`` by its name and a copy of the shipped
    library goes beside it (none where that is the shipped file itself), so the folder runs wherever it is
    copied, not only beside this installation. In the checkout's ``netlists/`` (``committed_folder``): the
    deck alone, including the shipped library by its path relative to it, as the committed decks do."""
    from generator.netlist.circuit import check
    from generator.netlist.text import write

    out = Path(out)
    folder = out.resolve().parent
    if committed_folder(folder):
        return {out: deck(model, experiment, folder)}
    c, _ = build(model, experiment, diode_library=LIBRARY_NAME)
    check(c)
    beside = out.parent / LIBRARY_NAME
    shipped = beside.exists() and os.path.samefile(beside, resources.DIODE_LIBRARY)
    return {**({} if shipped else {beside: resources.DIODE_LIBRARY.read_text()}), out: write(c)}


def run_blocks(ctx: blocks.Context) -> tuple[list, dict]:
    """The sections of the variant's loop in order, and their probes merged (Layout field -> entries)."""
    sections, probes = [], {name: (set() if name == "heart_elements" else {}) for name in PROBE_FIELDS}
    for step in ctx.model.variant.loop:
        built = blocks.block(step.block).build(step, ctx)
        sections += built.sections
        for name, entries in built.probes.items():
            probes[name].update(entries)
    probes["heart_elements"] = frozenset(probes["heart_elements"])
    return sections, probes


def time_step_s(model: Model, experiment: Experiment) -> float:
    """period / steps per beat; a step below MIN_STEP_S is refused before anything runs."""
    steps = experiment.steps(model.default_steps_per_beat)
    step = model.period_s / steps
    if step < MIN_STEP_S:
        raise InputError([Problem("option --steps-per-beat", "time step below the limit",
                                  value=f"{step:.3g} s (period {model.period_s:.4g} s / {steps})",
                                  allowed=f"at least {MIN_STEP_S:g} s (MIN_STEP_S in generator/netlist/assemble.py)")])
    return step


def header_lines(model: Model, experiment: Experiment, step: float) -> list[str]:
    """The deck's comment header: how it was made, its units, its timing, its size, its changes."""
    ds, options = model.data, model.options
    conv = units.convention(options.convention)
    if model.variant.compartments_by_wavelength:
        size = (f"{len(ds.vessels)} vessels in {sum(compartments.count(model, v.name) for v in ds.vessels)} compartments "
                f"(at least {number(ds.parameters['compartments_per_wavelength'].value)} per shortest wavelength, "
                f"harmonic {number(ds.parameters['max_harmonic'].value)}; x {options.compartments}); {len(ds.beds)} beds")
    else:
        size = (f"{len(ds.vessels)} vessels; compartments per vessel: {options.compartments}"
                + "".join(f", {v}={n}" for v, n in options.compartments_for))
    return [
        f"hemospice {__version__}: closed-loop cardiovascular circuit after Ghasemalizadeh et al.",
        f"made by: {canonical_command(model, experiment)}",
        f"unit convention '{options.convention}': {conv.description}",
        "units: 1 V = 1 mmHg; 1 kOhm = 1 Pa s/ml; 1 A = 133322.387 ml/s; 1 C = 133322.387 ml;",
        "       1 uF = 0.001 ml/Pa; " + conv.inertance_label,
        f"heart rate {number(model.heart_rate_hz)} Hz (period {number(model.period_s)} s), {experiment.beats} beats, "
        f"step {number(step)} s; valve set '{options.valve_set}'",
        size,
        "initial conditions (IC=) hold the initial state; .tran ... uic starts from them",
        "pressures are node voltages; flows are inductor currents and the V_flow_* meters",
    ] + list(model.variant.deck_note) + [f"model change: {c}" for c in model.changes]


def build(model: Model, experiment: Experiment = Experiment(),
          state: dict[str, float] | None = None, diode_library: str = DIODE_LIBRARY,
          start: dict[str, float] | None = None) -> tuple[Circuit, Layout]:
    """The circuit of the whole circulation. ``state``: initial conditions by element name
    (V across capacitors, A through inductors), used as given; None starts from ``start``
    (a known state, matched by element name and to the model's stored volume;
    ``initial_state.start_state``), by default the model's stored periodic steady state.
    ``diode_library``: the .include path as written (relative to the netlist's folder)."""
    ds, options = model.data, model.options
    conv = units.convention(options.convention)
    compartments.check_total(model)  # the limits before anything is built
    step = time_step_s(model, experiment)
    sections, probes = run_blocks(blocks.Context(model, experiment, conv, state or {}, model.period_s))
    layout = Layout(model.period_s, options.convention, terminal_vessels=ds.terminal_vessels(), variant=model.variant,
                    flow_groups={g.name: g.members for g in ds.flow_groups}, **probes)
    circuit = Circuit(
        title=f"* hemospice cardiovascular model ({model.variant.deck_title(options.convention)})",
        header=header_lines(model, experiment, step), includes=[diode_library], sections=sections,
        tran=(step, experiment.beats * model.period_s, step), uic=True,
        options=(("method", INTEGRATION_METHOD), ("abstol", number(conv.amp(ABSTOL_ML_S)))))
    if state is None:
        known = start if start is not None else ds.periodic_states.get(model.identity)
        ic, started = start_state(ds, circuit, layout, conv, known)
        circuit, layout = with_state(circuit, ic), replace(layout, start=started)
    elif any(k.startswith("v(") for k in state):
        circuit = with_state(circuit, state)  # the node voltages (.ic)
    return circuit, layout


def with_state(circuit: Circuit, state: dict[str, float]) -> Circuit:
    """The same circuit with initial conditions from ``state`` on every C and L, and the node
    voltages ``state`` holds (keys ``v(<node>)``) as .ic cards."""
    sections = [replace(s, elements=[replace(e, ic=state.get(e.name, e.ic)) if e.kind in "CL" else e
                                     for e in s.elements]) for s in circuit.sections]
    # every node: with uic, ngspice derives a diode's initial condition from its nodes' .ic
    # values (0 V where none is given), so a valve between one node with .ic and one without
    # starts far forward-biased and the first time point fails
    node_ic = tuple((n, state[f"v({n})"]) for n in circuit.nodes() if f"v({n})" in state)
    return replace(circuit, sections=sections, node_ic=node_ic)


def canonical_command(model: Model, experiment: Experiment) -> str:
    """The generate command that makes this circuit (no paths: deterministic across machines)."""
    options = model.options
    words = ["hemospice", "generate"] + model.variant.command_words() + [
             "--convention", options.convention, "--valve-set", options.valve_set,
             "--compartments", str(options.compartments)]
    for vessel, n in options.compartments_for:
        words += ["--compartments-for", f"{vessel}={n}"]
    words += ["--beats", str(experiment.beats), "--steps-per-beat", str(experiment.steps(model.default_steps_per_beat))]
    return " ".join(shlex.quote(w) for w in words)
