"""The blocks of the circulation, one class a module, and the one registry of their names.

A variant's loop (``generator.model.variants``) names its blocks by the keys of ``REGISTRY``;
``assemble.build`` runs them in that order. Each block's module states its equations, its
parameters (the data rows it reads) and its use in a loop; each returns its sections and probes
(``base.Built``).

A new block: a module here with a ``Block`` subclass, and one line below.
"""

from __future__ import annotations

from generator.errors import InputError, Problem, suggest
from generator.netlist.blocks.base import Block, Built, Context
from generator.netlist.blocks.bed import Beds
from generator.netlist.blocks.elastance_ventricle import ElastanceVentricle
from generator.netlist.blocks.lumped import Lumped
from generator.netlist.blocks.pwl_ventricle import PwlVentricle
from generator.netlist.blocks.valve import Valve
from generator.netlist.blocks.vessel import ArterialTree, WaveTree

REGISTRY: dict[str, Block] = {b.name: b for b in (
    PwlVentricle(),
    ElastanceVentricle(),
    Valve(),
    ArterialTree(),
    WaveTree(),
    Lumped(),
    Beds(),
)}

__all__ = ["REGISTRY", "Block", "Built", "Context", "block"]


def block(name: str) -> Block:
    """The registered block called ``name``."""
    if name not in REGISTRY:
        raise InputError([Problem("model variant", f"unknown block{suggest(name, REGISTRY)}", value=name,
                                  allowed=", ".join(REGISTRY))])
    return REGISTRY[name]
