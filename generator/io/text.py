"""Free text of an input file (a scenario's, cohort's or study's name, note and sources) that the tool
prints to the terminal and writes into its outputs: refused when it holds a character a terminal or a
file would not show as itself. Control characters (an escape sequence recolours, moves the cursor or
retitles a terminal; a carriage return overwrites the line shown), the invisible direction marks and
overrides that reorder what is shown (Unicode ``Cf``), and line and paragraph separators. A name is one
line; a note or a source may hold line breaks and tabs."""

from __future__ import annotations

import unicodedata

RULE = "printable text (no control characters, escape sequences or invisible format characters)"


def unprintable(text: str, lines: bool = False) -> str | None:
    """The first character of ``text`` that is not printable text, as ``U+001B``; None when there is none.
    ``lines``: a line break and a tab are allowed (a note)."""
    for ch in text:
        if lines and ch in "\n\t":
            continue
        if unicodedata.category(ch) in ("Cc", "Cf", "Zl", "Zp", "Cs"):
            return f"U+{ord(ch):04X}"
    return None
