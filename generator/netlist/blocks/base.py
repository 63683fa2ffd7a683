"""What every block gets and returns.

A block (one class a module of this package, registered in ``blocks.REGISTRY`` under the name a
variant's loop uses) is made from its ``Step`` of the loop and the ``Context`` of the build, and
returns ``Built``: the netlist sections it adds (elements with comment lines) and its probes, the
nodes and branches a result may name (fields of ``layout.Layout``)."""

from __future__ import annotations

import abc
from pathlib import Path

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


def first_clause(note: str, separator: str) -> str:
    """``note`` up to its first ``separator`` outside brackets (all of it when there is none)."""
    depth = 0
    for i, ch in enumerate(note):
        depth += (ch in "([") - (ch in ")]")
        if ch == separator and depth == 0:
            return note[:i].strip()
    return note.strip()


def data_file(ctx: Context, role: str) -> str:
    """A data file's name within its data folder (``physiological/beds.csv``): the same in any checkout."""
    files = ctx.data.files
    path, root = Path(files[role]), Path(files["blood"]).parent  # blood.csv lies in the data folder itself
    return path.relative_to(root).as_posix() if path.is_relative_to(root) else path.name


def source_line(ctx: Context, note: str, roles: tuple[str, ...], row: str) -> str:
    """The comment line of a source note: ``source: <note>`` when it fits the variant's
    ``deck_comment_limit`` (none: always); else its citation (its first clause, up to a ';' or a ':')
    and where the whole note is (the data files of ``roles``, ``row``), or only where it is (a citation of
    fewer than three words, such as ``Ees``, says nothing)."""
    limit = ctx.model.variant.deck_comment_limit
    line = f"source: {note}"
    if limit is None or len(line) + 2 <= limit:
        return line
    where = f"{', '.join(data_file(ctx, r) for r in roles)}, {row if row.startswith('rows ') else 'row ' + row}"
    for separator in ";:":
        clause = first_clause(note, separator)
        cited = f"source: {clause}; in full: {where}"
        if len(clause.split()) >= 3 and len(cited) + 2 <= limit:
            return cited
    return f"source: in full in {where}"
