"""What every block gets and returns.

A block (one class a module of this package, registered in ``blocks.REGISTRY`` under the name a
variant's loop uses) is made from its ``Step`` of the loop and the ``Context`` of the build, and
returns ``Built``: the netlist sections it adds (elements with comment lines) and its probes, the
nodes and branches a result may name (fields of ``layout.Layout``)."""

from __future__ import annotations

import abc

from dataclasses import dataclass, field
from typing import Mapping

from generator.model import units
from generator.model.model import Model
from generator.model.options import Experiment
from generator.model.variants import Step
from generator.netlist.circuit import Section
from generator.netlist.layout import PROBE_FIELDS


@dataclass(frozen=True)
class Context:
    """The build a block is part of: the model, the experiment, the unit convention, the initial
    conditions by element name (empty: none given) and the period."""

    model: Model
    experiment: Experiment
    conv: units.Convention
    ic: Mapping[str, float]
    period_s: float

    @property
    def data(self):
        return self.model.data


@dataclass
class Built:
    """A block's sections and probes (Layout field -> entries)."""

    sections: list[Section] = field(default_factory=list)
    probes: dict[str, dict | set] = field(default_factory=dict)

    def probe(self, name: str, key: str, value: object = None) -> None:
        """Add one probe: ``key -> value`` to the mapping ``name`` (or ``key`` to the set ``heart_elements``)."""
        if name not in PROBE_FIELDS:
            raise KeyError(f"{name} is not a probe field of Layout (layout.PROBE_FIELDS)")
        if name == "heart_elements":
            self.probes.setdefault(name, set()).add(key)
        else:
            self.probes.setdefault(name, {})[key] = value


class Block(abc.ABC):
    """The base of the blocks: ``build(step, ctx)`` returns its ``Built``."""

    #: the name a variant's loop calls it by (``variants.step(<name>, ...)``)
    name = ""

    @abc.abstractmethod
    def build(self, step: Step, ctx: Context) -> Built:
        """The sections and probes of this block for ``step`` of the loop."""
