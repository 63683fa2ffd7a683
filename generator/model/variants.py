"""Model variants: one class per variant of the circulation, and the one place that knows them.

A variant says what a model is made of and how it is named; the data say its numbers. Each
variant states:

* ``name`` (``--model``), the data overlay it reads (a folder beside ``data/``'s files whose
  files replace those of the same name and add its own) and the unit conventions it allows;
* ``loop``: its blocks in the order the netlist lists them, by the names of the block registry
  (``generator.netlist.blocks.REGISTRY``, like svZeroDSolver's block names) with their nodes;
* ``identity(convention)``: the name of its committed netlist (``netlists/hemospice_<id>.cir``),
  of its stored periodic state (``periodic_state/<id>.csv``) and of its default time step;
* the choices other layers take from it (``compartments_by_wavelength``, ``paper_figures``,
  ``tree_metrics``...), so that no other module tests a model's name.

A new variant is a subclass here and one line in ``VARIANTS``; a new block is a module of
``generator/netlist/blocks/`` and one line in its registry (docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from generator.errors import InputError, Problem, suggest
from generator.io.frozen import ADVICE, FrozenDict, frozen
from generator.io.ranges import Range, closed_range

#: nodes the loops below share with the results layer (metrics name them)
ROOT_NODE = "aortic_root"
TERMINAL_NODE = "arterioles_in"  # the paper model: where every terminal vessel ends
VENULES = "venules"  # the physiological model: where every bed drains


@dataclass(frozen=True)
class Step:
    """One block of a loop: its registry name, its own name (a row of the data or a chamber) and
    its settings (inlet and outlet nodes, a title, options of that block)."""

    block: str
    name: str = ""
    settings: tuple[tuple[str, object], ...] = ()

    def get(self, key: str, default: object = None) -> object:
        return dict(self.settings).get(key, default)


def step(block: str, name: str = "", **settings: object) -> Step:
    return Step(block, name, tuple(settings.items()))


_LUNGS = (
    step("valve", "pulmonary", upstream="right_ventricle", downstream="pulm_root"),
    step("lumped", "pulm_arteries", inlet="pulm_root", outlet="pulm_arteries_out",
         title="pulmonary arteries (pi-section: fed by a valve)", valve_fed=True),
    step("lumped", "pulm_capillaries", inlet="pulm_arteries_out", outlet="pulm_capillaries_out",
         title="pulmonary capillaries"),
    step("lumped", "pulm_veins", inlet="pulm_capillaries_out", outlet="pulm_veins_out", title="pulmonary veins"),
    step("lumped", "left_atrium", inlet="pulm_veins_out", outlet="left_atrium", title="left atrium: R-C segment"),
    step("valve", "mitral", upstream="left_atrium", downstream="left_ventricle"),
)


def _return(venous_in: str) -> tuple[Step, ...]:
    """The part of the loop both variants share from the node the systemic veins drain: veins, right
    atrium, tricuspid valve."""
    return (step("lumped", "veins_1", inlet=venous_in, outlet="veins_1_out", title="systemic veins, segment 1"),
            step("lumped", "veins_2", inlet="veins_1_out", outlet="veins_2_out", title="systemic veins, segment 2"),
            step("lumped", "right_atrium", inlet="veins_2_out", outlet="right_atrium",
                 title="right atrium: R-C segment"),
            step("valve", "tricuspid", upstream="right_atrium", downstream="right_ventricle"))


# The columns of blocks.csv that a block of the loop puts into the deck, by registry name
# (generator/netlist/blocks/): a lumped block R, L and C (with ``c_at_inlet`` R and C only: lumped.chain
# has no inductor there), a PWL ventricle its series C only (the source sets the pressure). A change of
# another column changes no deck and is refused (Model.with_block); tests/netlist/test_assemble.py builds
# every variant's deck with each column changed and checks this list against it.
BLOCK_COLUMNS_USED = {"lumped": ("r_pa_s_per_ml", "l_pa_s2_per_ml", "c_ml_per_pa"), "pwl_ventricle": ("c_ml_per_pa",)}
BLOCK_ELEMENT = {"r_pa_s_per_ml": "resistance", "l_pa_s2_per_ml": "inertance", "c_ml_per_pa": "compliance"}

# The heart rate a model may have, in model.csv and in a change of the API or a scenario: one range.
# 30 to 210 beats per minute, from a resting athlete's bradycardia to about the maximal rate of a young
# adult (220 - age); model.csv used to allow 0.2-5 Hz (12-300 per minute), at which no heart beats.
HEART_RATE_HZ = closed_range(0.5, 3.5, "Hz")


class Variant:
    """What a model variant is made of and how its files are named. A variant is a class; its one
    instance (``PAPER``, ``PHYSIOLOGICAL``) is what a ``DataSet`` and a ``Model`` carry. Immutable:
    its tables (``parameters``, ``steps_per_beat``...) are read-only (``io.frozen``), made so when
    its class is defined, and its instance takes no attribute."""

    name: str = ""
    description: str = ""
    overlay: str | None = None  # folder of its own data files inside the data folder
    conventions: tuple[str, ...] = ("paper", "consistent")  # the first is its default
    # default steps per beat by identity (docs/benchmark.md and docs/verification.md measure them)
    steps_per_beat: dict[str, int] = FrozenDict()
    loop: tuple[Step, ...] = ()
    block_rows: tuple[str, ...] = ()  # the rows of blocks.csv it needs, each exactly once
    parameters: dict[str, Range] = FrozenDict()  # model.csv: parameter -> its allowed values (io/ranges.py)
    optional_files: tuple[str, ...] = ()  # files of its overlay it reads when they are there
    targets: str | None = None  # the file of its overlay that holds its physiological targets
    marker: str | None = None  # the overlay file whose presence makes a data folder this variant
    compartments_by_wavelength = False  # the compartment count follows the shortest wavelength
    integrate_compartments = False  # each compartment integrated over its own piece (tapers)
    wave_vessels = False  # its vessels carry the inertance and viscous-loss choices and walls (element table)
    paper_figures = False  # the paper's Fig. 2, 4 and 6 lines beside its pressures
    tree_metrics = False  # impedance, regional PWV, artery flows, per-vessel flow extremes
    vessel_beds = False  # resistance changes act on per-bed Windkessels, not on the arteriole block
    elastance_ventricles = False  # the ventricles are time-varying elastances (contractility acts)
    deck_note: tuple[str, ...] = ()  # header lines of its decks
    # the longest comment line of its decks, "* " included (netlist.blocks.base.source_line); None: the data's
    # source notes as written (the paper decks, committed byte for byte: their longest comment is 299 characters)
    deck_comment_limit: int | None = None

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        for name, value in list(vars(cls).items()):
            if isinstance(value, (dict, list, set, tuple)):
                setattr(cls, name, frozen(value))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(f"a model variant is immutable ({type(self).__name__}.{name}): {ADVICE}")

    def __delattr__(self, name: str) -> None:
        self.__setattr__(name, None)

    @property
    def default_convention(self) -> str:
        return self.conventions[0]

    def deck_title(self, convention: str) -> str:
        """What the title line of its decks says it is."""
        return f"{convention} convention"

    def identity(self, convention: str) -> str:
        """The name of its committed netlist, its stored periodic state and its default step."""
        return convention

    def default_steps_per_beat(self, convention: str) -> int:
        return self.steps_per_beat[self.identity(convention)]

    def command_words(self) -> list[str]:
        """The words of ``hemospice generate`` that choose this variant."""
        return [] if self is DEFAULT else ["--model", self.name]

    def overlay_dir(self, data_dir: Path | str) -> Path | None:
        return None if self.overlay is None else Path(data_dir) / self.overlay

    def block_columns_used(self, name: str) -> tuple[str, ...]:
        """The columns of blocks.csv row ``name`` that this variant's deck uses (``BLOCK_COLUMNS_USED``;
        none for a row its loop does not build)."""
        for s in self.loop:
            if s.name == name and s.block in BLOCK_COLUMNS_USED:
                used = BLOCK_COLUMNS_USED[s.block]
                return tuple(c for c in used if c != "l_pa_s2_per_ml") if s.get("c_at_inlet") else used
        return ()

    def convention_problems(self, convention: str, where: str = "option --convention") -> list[Problem]:
        if convention in self.conventions:
            return []
        return [Problem(where, f"the {self.name} model is built in the {' or '.join(self.conventions)} convention"
                        + (" (inertance from the base mapping)" if self.conventions == ("consistent",) else ""),
                        value=convention, allowed=", ".join(self.conventions))]

    def __repr__(self) -> str:
        return f"<variant {self.name}>"

    def __reduce__(self):  # pickled by name: one instance per variant in every process
        return (named, (self.name,))


class Paper(Variant):
    """The paper's circuit: Table 1's 36 vessels from formulas (1)-(3) (formula (2) as printed), PWL
    ventricle sources, diode valves, one arteriole block (72 kOhm, 1.4 uF) that every terminal vessel
    ends on, capillaries, veins and lungs (docs/reconstruction.md)."""

    name = "paper"
    description = ("the paper's circuit: Table 1's 36 vessels (formulas 1-3), PWL ventricle sources, one "
                   "arteriole block (72 kOhm, 1.4 uF)")
    conventions = ("paper", "consistent")
    # the consistent (kH) convention has lightly damped LC resonances up to ~100 Hz in the small
    # arteries and needs the finer step (docs/benchmark.md)
    steps_per_beat = {"paper": 500, "consistent": 4000}
    loop = ((step("pwl_ventricle", "left_ventricle", chamber="left"),
             step("valve", "aortic", upstream="left_ventricle", downstream=ROOT_NODE),
             step("arterial_tree", root=ROOT_NODE, terminal_node=TERMINAL_NODE),
             # docs/reconstruction.md 4: the arterioles' compliance is arterial (C on the inlet)
             step("lumped", "arterioles", inlet=TERMINAL_NODE, outlet="arterioles_out",
                  title="arterioles: one compartment (paper: 72 kOhm, 1.4 uF), C on the arterial side",
                  c_at_inlet=True),
             step("lumped", "capillaries", inlet="arterioles_out", outlet="capillaries_out",
                  title="systemic capillaries"))
            + _return("capillaries_out")
            + (step("pwl_ventricle", "right_ventricle", chamber="right"),) + _LUNGS)
    block_rows = ("arterioles", "capillaries", "veins_1", "veins_2", "right_atrium", "right_ventricle",
                  "pulm_arteries", "pulm_capillaries", "pulm_veins", "left_atrium", "left_ventricle")
    parameters = {
        "heart_rate": HEART_RATE_HZ,
        "stressed_volume": closed_range(1.0, 10000.0, "ml"),
        "initial_flow": closed_range(1.0, 1000.0, "ml/s"),
        "initial_la_minus_ra": closed_range(-50.0, 50.0, "mmHg"),
    }
    paper_figures = True


class Physiological(Variant):
    """The physiological model: Table 1's tree with anatomical geometry and tapers, Womersley's
    inertance and viscous ladder, Kelvin-Voigt walls, a three-element Windkessel per bed, time-varying
    elastance ventricles (data/physiological/, docs/physiological-model.md). Consistent convention only."""

    name = "physiological"
    description = ("per-bed Windkessels, elastance ventricles, Womersley's inertance and wave travel "
                   "(data/physiological/, docs/physiological-model.md)")
    overlay = "physiological"
    conventions = ("consistent",)
    # damped by its viscoelastic walls: period/1000 is within 0.05 mmHg of period/16000 (docs/verification.md)
    steps_per_beat = {"physiological": 1000}
    loop = ((step("elastance_ventricle", "left_ventricle", chamber="left", inflow="mitral", outflow="aortic"),
             step("valve", "aortic", upstream="left_ventricle", downstream=ROOT_NODE),
             step("wave_tree", root=ROOT_NODE),
             step("beds", outlet=VENULES))
            + _return(VENULES)
            + (step("elastance_ventricle", "right_ventricle", chamber="right", inflow="tricuspid",
                    outflow="pulmonary"),)
            + _LUNGS)
    block_rows = ("veins_1", "veins_2", "right_atrium", "pulm_arteries", "pulm_capillaries", "pulm_veins",
                  "left_atrium")
    parameters = {
        **Paper.parameters,
        "bed_resistance_scale": closed_range(0.1, 10.0, "1"),
        "bed_compliance_scale": closed_range(0.1, 10.0, "1"),
        "max_harmonic": closed_range(1.0, 50.0, "1"),
        "compartments_per_wavelength": closed_range(1.0, 100.0, "1"),
        "stenosis_kt": closed_range(0.0, 10.0, "1"),
    }
    optional_files = ("choices.csv", "geometry.csv", "wave_speeds.csv", "walls.csv")
    targets = "targets.csv"
    marker = "beds.csv"
    compartments_by_wavelength = True
    integrate_compartments = True
    wave_vessels = True
    tree_metrics = True
    vessel_beds = True
    elastance_ventricles = True
    deck_note = ("physiological model: B sources (ngspice, LTspice, Xyce syntax; not gnucap) drive the ventricles",)
    deck_comment_limit = 150

    def identity(self, convention: str) -> str:
        return self.name

    def deck_title(self, convention: str) -> str:
        return "physiological model"


PAPER = Paper()
PHYSIOLOGICAL = Physiological()
DEFAULT = PAPER
VARIANTS = FrozenDict({v.name: v for v in (PAPER, PHYSIOLOGICAL)})
MODELS = tuple(VARIANTS)

#: the named models with a committed netlist and a stored periodic state: identity -> (variant, convention)
NAMED = FrozenDict({v.identity(c): (v, c) for v in VARIANTS.values() for c in v.conventions})


def named(name: str, where: str = "option --model") -> Variant:
    """The variant called ``name``; an InputError with the closest name otherwise."""
    if name not in VARIANTS:
        raise InputError([Problem(where, f"unknown model{suggest(str(name), MODELS)}", value=str(name),
                                  allowed=", ".join(MODELS))])
    return VARIANTS[name]


def of_overlay(overlay: Path | None) -> Variant:
    """The variant a data overlay makes: the one whose ``marker`` file it holds (``beds.csv``: the
    physiological model); no overlay, or none of the markers, the default."""
    if overlay is None:
        return DEFAULT
    return next((v for v in VARIANTS.values() if v.marker and (Path(overlay) / v.marker).exists()), DEFAULT)


#: every row name of blocks.csv some variant reads (names a vessel or bed may not take)
ALL_BLOCK_ROWS = tuple(dict.fromkeys(name for v in VARIANTS.values() for name in v.block_rows))
