"""Circuit -> SPICE netlist text. The only place SPICE syntax is written.

The paper model's deck is plain SPICE (SPICE3/PSpice subset) so that ngspice, gnucap,
LTspice and Xyce read it; the physiological model adds behavioural sources (``B`` cards
with V= / I= expressions of time, node voltages and source currents: ngspice, LTspice
and Xyce read them, gnucap does not). Both use: one title line, comment lines starting with ``*``, element
cards, ``+`` continuation lines, ``.include``, ``.options``, ``.tran ... uic``
and ``.end``. No ``.control`` block, no ``.param`` expressions, no PWL repeat.
Free text (sources, notes) only ever reaches comment lines, cleaned by
``comment``; names are validated identifiers; numbers are formatted by
``fileio.number``.
"""

from __future__ import annotations

import re
import unicodedata

from generator.errors import InputError, Problem
from generator.io.files import number
from generator.netlist.circuit import Circuit, Element

_UNSAFE = re.compile(r"[^\x20-\x7e]")
PWL_PAIRS_PER_LINE = 6
# An .include path is written bare when it is plain (the committed decks' ../models/diodes.lib) and
# double-quoted otherwise (spaces, non-ASCII letters, anything else): ngspice 39 and gnucap 2017.10
# read a double-quoted name (measured, tests/netlist/test_netlist_text.py); LTspice documents
# `.include <filename>` and reads quoted names. A bare name is cut at the first space.
_BARE_PATH = re.compile(r"[A-Za-z0-9._/+-]+")
# what no quoting gets past all of them (measured with ngspice 39 and gnucap 2017.10):
_UNWRITABLE = (
    (re.compile(r'"'), "a double quote ends the quoted name"),
    (re.compile(r";"), "ngspice (and LTspice) read ';' as the start of a comment, even inside quotes"),
    (re.compile(r"\\"), "gnucap reads '\\' inside a quoted name as an escape"),
    (re.compile(r"\s\$"), "ngspice reads '$' after a space as the start of a comment, even inside quotes"),
)


def comment(text: str) -> str:
    """One safe comment line: control characters and non-ASCII replaced, never a line break."""
    return "* " + _UNSAFE.sub("?", text).strip() if text.strip() else "*"


def include_target(path: str) -> str:
    """``path`` as an .include card writes it: bare when plain, else in double quotes (above);
    a path that no SPICE tool here could read back raises InputError naming the character."""
    reasons = [why for pattern, why in _UNWRITABLE if pattern.search(path)]
    control = sorted({f"U+{ord(ch):04X}" for ch in path if unicodedata.category(ch) in ("Cc", "Cs") and ch != "\t"})
    if control:
        reasons.append(f"control characters or undecodable bytes ({', '.join(control)}) cannot be written into a deck")
    if reasons:
        raise InputError([Problem("path of an .include in the deck", "a SPICE deck cannot name this path: "
                                  + "; ".join(reasons), value=path,
                                  allowed="any path without '\"', ';', '\\', '$' after a space, or control "
                                          "characters (move the folder, or rename it)")])
    return path if _BARE_PATH.fullmatch(path) else f'"{path}"'


def element_card(e: Element) -> list[str]:
    a, b = e.nodes
    if e.kind in "RLC":
        card = f"{e.name} {a} {b} {number(e.value)}"
        if e.ic is not None:
            card += f" IC={number(e.ic)}"
        return [card]
    if e.kind == "D":
        return [f"{e.name} {a} {b} {e.model}"]
    if e.kind == "X":
        return [f"{e.name} {a} {b} {e.model}"]
    if e.kind == "B":
        return [f"{e.name} {a} {b} {e.expr}"]
    if e.kind == "V" and e.pwl is None:
        return [f"{e.name} {a} {b} DC {number(e.value or 0.0)}"]
    if e.kind in "VI" and e.pwl is not None:
        pairs = [f"{number(t)} {number(v)}" for t, v in e.pwl]
        lines = [f"{e.name} {a} {b} PWL("]
        for i in range(0, len(pairs), PWL_PAIRS_PER_LINE):
            lines.append("+ " + " ".join(pairs[i:i + PWL_PAIRS_PER_LINE]))
        lines[-1] += ")"
        return lines
    raise ValueError(f"no card for element kind {e.kind}")  # circuit.check prevents this


def write(circuit: Circuit, analyses: list[str] | None = None) -> str:
    """The netlist text, byte-identical for identical circuits. ``analyses``: cards
    (for example ``.op`` or ``.ac dec 20 0.1 25``) written instead of the ``.tran``."""
    out = [circuit.title]
    out += [comment(line) for line in circuit.header]
    out.append("")
    for inc in circuit.includes:
        out.append(f".include {include_target(inc)}")
    if circuit.options:
        out.append(".options " + " ".join(f"{key}={value}" for key, value in circuit.options))
    for section in circuit.sections:
        out.append("")
        out.append(comment(f"--- {section.title} ---"))
        out += [comment(line) for line in section.comments]
        for e in section.elements:
            out += element_card(e)
    tstep, tstop, tmax = circuit.tran
    out.append("")
    if circuit.node_ic and analyses is None:
        out.append(comment("node voltages at the start (the periodic state; nodes no capacitor IC fixes)"))
        cells = [f"v({n})={number(v)}" for n, v in circuit.node_ic]
        out.append(".ic " + " ".join(cells[:6]))
        out += ["+ " + " ".join(cells[i:i + 6]) for i in range(6, len(cells), 6)]
    if analyses is None:
        out.append(f".tran {number(tstep)} {number(tstop)} 0 {number(tmax)}" + (" uic" if circuit.uic else ""))
    else:
        out += analyses
    out.append(".end")
    return "\n".join(out) + "\n"
