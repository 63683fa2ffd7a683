"""The key numbers the interactive page shows, each against its model's reference band.

The rows are the notebook view's (``simulation.display.KEY_NUMBERS``, ``key_rows``: one list for both):
the physiological model beside its targets (data/physiological/targets.csv), the bands ``hemospice
simulate`` prints beside its key table; the paper model beside the paper's numbers with the tolerances
the validation holds them to (data/paper_targets.csv): value +- tolerance. Every value is read from a
summary the way the targets read it (``results.target_values``).
"""

from __future__ import annotations

import functools
import html
from dataclasses import dataclass

from generator.model import variants
from generator.results import target_values
from generator.simulation import display


@dataclass(frozen=True)
class Row:
    name: str  # the target's name (a key of results.target_values.VALUES)
    unit: str
    low: float | None
    high: float | None
    source: str
    label: str = ""  # the quantity in words (display.KEY_NUMBERS)

    def value(self, summary: dict) -> float | None:
        return target_values.shown(summary, self.name)

    def met(self, value: float | None) -> bool | None:
        if value is None or self.low is None:
            return None
        return self.low <= value <= self.high


@functools.cache
def rows(variant_name: str) -> tuple[Row, ...]:
    """The rows of a model variant (``display.key_rows``): those shown for every model, and those with a band."""
    return tuple(Row(name, unit, *(band or (None, None, "")), label=label)
                 for name, label, unit, band in display.key_rows(variants.VARIANTS[variant_name]))


def _number(x: float | None) -> str:
    return "-" if x is None else f"{x:.3g}" if abs(x) < 10 else f"{x:.1f}"


def table_html(variant_name: str, summary: dict | None, baseline: dict | None) -> str:
    """The key numbers as an HTML table: value (id ``hs-<name>``), baseline, band, within it."""
    head = ("<table class='hs-numbers' id='hs-numbers'><thead><tr><th>quantity</th><th>shown</th><th>baseline</th>"
            "<th>reference band</th><th></th></tr></thead><tbody>")
    body = []
    for r in rows(variant_name):
        v = r.value(summary) if summary is not None else None
        b = r.value(baseline) if baseline is not None else None
        band = "" if r.low is None else f"{r.low:g} - {r.high:g}"
        met = r.met(v)
        mark = "" if met is None else ("<span style='color:#1a7f37'>in band</span>" if met else
                                       "<span style='color:#c62828'>outside</span>")
        label = html.escape(f"{r.label} ({r.unit})" if r.unit else r.label)
        body.append(f"<tr title='{html.escape(r.source)}'><td>{label}</td><td id='hs-{r.name}' "
                    f"data-value='{'' if v is None else repr(v)}'>{_number(v)}</td><td>{_number(b)}</td>"
                    f"<td>{band}</td><td>{mark}</td></tr>")
    return head + "".join(body) + "</tbody></table>"
