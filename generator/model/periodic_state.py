"""The stored periodic steady state, read and written in one place: ``periodic_state/<identity>.csv``
(columns element, ic, unit) of each named model, the start its committed netlist and ``simulate`` use
where element names match (``generator/netlist/initial_state.py``). Not physiology: a computed start."""

from __future__ import annotations

import re
from pathlib import Path

from generator.errors import Problem
from generator.io.csvschema import Column, read_table, unique
from generator.io.files import number


STATE_DIR = "periodic_state"
STATE_UNITS = ("V", "A")
STATE_COLUMNS = (Column("element", "str"), Column("ic", "float", minimum=-1e6, minimum_inclusive=True, maximum=1e6),
                 Column("unit", "str"))
ELEMENT_NAME = re.compile(r"^([CL]_[A-Za-z0-9_]{1,200}|v\([a-z0-9_]{1,200}\))$")


def load_periodic_states(folder: Path, problems: list[Problem]) -> dict[str, dict[str, float]]:
    """``<folder>/<netlist name>.csv`` (columns element, ic, unit): the periodic steady state
    that ``make netlists`` stored, by element name. Not physiology: a computed start that the
    circuit builder uses where the element names match (generator/netlist/initial_state.py)."""
    out: dict[str, dict[str, float]] = {}
    for path in sorted(folder.glob("*.csv")):
        table = read_table(path, STATE_COLUMNS, problems)
        unique(table, "element", problems)
        state: dict[str, float] = {}
        for row in table.rows:
            n, name, unit = int(row["_row"]), row["element"], row["unit"]
            if name is not None and not ELEMENT_NAME.match(str(name)):
                problems.append(Problem(str(path), "not a capacitor, inductor or node of a netlist", n, "element",
                                        str(name), allowed="C_<name>, L_<name> or v(<node>) of the generated netlist"))
                continue
            want = unit_of(str(name))
            if unit is not None and unit != want:
                problems.append(Problem(str(path), "wrong unit for this element", n, "unit", str(unit),
                                        allowed=f"{want} (capacitors and nodes V, inductors A)"))
                continue
            if name is not None and row["ic"] is not None and unit is not None:
                state[str(name)] = float(row["ic"])
        out[path.stem] = state
    return out


def unit_of(element: str) -> str:
    """The unit of a stored value: A through an inductor, V across a capacitor or at a node."""
    return "A" if element.startswith("L_") else "V"


def table_text(state: dict[str, float]) -> str:
    """``state`` (element name -> IC) as the CSV that ``load_periodic_states`` reads back, sorted by name."""
    lines = ["element,ic,unit"] + [f"{name},{number(value)},{unit_of(name)}" for name, value in sorted(state.items())]
    return "\n".join(lines) + "\n"
