"""``Layout``: where things are in a built circuit, what the results layer needs to name waveforms.

Built once by ``assemble.build`` from the probes its blocks return (``blocks.Built``) and frozen all
the way down (its mappings read-only, ``io.frozen``): a later change (where the initial state came
from) is a new Layout (``dataclasses.replace``)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from generator.io.frozen import frozen
from generator.model.variants import PAPER, Variant


@dataclass(frozen=True)
class Layout:
    """Where things are in the circuit: nodes and branches by the names a result uses."""

    period_s: float
    convention: str
    vessel_node: dict[str, str] = field(default_factory=dict)  # vessel, bed or block -> node of its pressure
    vessel_flow: dict[str, str] = field(default_factory=dict)  # vessel -> element of its inflow
    vessel_inlet: dict[str, str] = field(default_factory=dict)  # vessel -> node it leaves its parent at (the root)
    vessel_outflow: dict[str, str] = field(default_factory=dict)  # vessel -> element of its last compartment
    valve_meter: dict[str, str] = field(default_factory=dict)  # valve -> 0 V source
    ventricle_cap: dict[str, str] = field(default_factory=dict)  # chamber -> series capacitor
    ventricle_source: dict[str, str] = field(default_factory=dict)  # chamber -> PWL source
    capacitor_group: dict[str, str] = field(default_factory=dict)  # C element -> group
    heart_elements: frozenset[str] = frozenset()  # valve and ventricle elements
    terminal_vessels: list[str] = field(default_factory=list)
    variant: Variant = PAPER
    ventricle_v0_ml: dict[str, float] = field(default_factory=dict)  # elastance ventricles: V0
    ventricle_emin: dict[str, float] = field(default_factory=dict)  # elastance ventricles: Emin, mmHg/ml
    bed_meter: dict[str, str] = field(default_factory=dict)  # bed -> 0 V source of its inflow
    bed_attach: dict[str, str] = field(default_factory=dict)  # bed -> vessel at whose outlet it sits
    outlet_distance_m: dict[str, float] = field(default_factory=dict)  # vessel -> path length from the valve
    flow_groups: dict[str, tuple[str, ...]] = field(default_factory=dict)  # group -> beds or terminal vessels
    start: str = "given"  # where the ICs came from: given, known (a stored or base state), partial, mean-flow

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            fixed = frozen(value)
            if fixed is not value:
                object.__setattr__(self, f.name, fixed)

    @property
    def model(self) -> str:
        """The variant's name (``summary.json``'s ``model``)."""
        return self.variant.name


#: the Layout fields a block may fill (each a mapping, or a set for heart_elements)
PROBE_FIELDS = ("vessel_node", "vessel_flow", "vessel_inlet", "vessel_outflow", "valve_meter", "ventricle_cap",
                "ventricle_source", "capacitor_group", "heart_elements", "ventricle_v0_ml", "ventricle_emin",
                "bed_meter", "bed_attach", "outlet_distance_m")
