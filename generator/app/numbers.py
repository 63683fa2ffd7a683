"""The key numbers the interactive page shows, each against its model's reference band.

The physiological model: its targets (data/physiological/targets.csv, ``physiological_targets``),
the bands ``hemospice simulate`` prints beside its key table. The paper model: the paper's numbers
with the tolerances the validation holds them to (data/paper_targets.csv, ``tables.targets``):
value +- tolerance. Every value is read from a summary the way the targets read it
(``physiological_targets.VALUES``).
"""

from __future__ import annotations

import functools
import html
from dataclasses import dataclass

from generator import resources
from generator.model import variants
from generator.model.tables import targets as paper_targets
from generator.studies import physiological_targets

# the physiological targets the page shows (of targets.csv), in this order
PHYSIOLOGICAL_KEYS = ("aortic_root_systolic_mmhg", "aortic_root_diastolic_mmhg", "aortic_root_mean_mmhg",
                      "cardiac_output_ml_s", "lv_edv_ml", "lv_ejection_fraction", "peak_aortic_flow_ml_s",
                      "ejection_time_s", "pwv_cf_m_s", "characteristic_impedance_mmhg_s_per_ml",
                      "input_resistance_mmhg_s_per_ml", "brachial_minus_root_systolic_mmhg", "ankle_brachial_index",
                      "right_atrium_mean_mmhg", "left_atrium_mean_mmhg", "pulmonary_artery_mean_mmhg")
ALWAYS = (("aorta_systolic_mmhg", "mmHg"), ("aorta_diastolic_mmhg", "mmHg"))  # asc_aorta: shown for every model


@dataclass(frozen=True)
class Row:
    name: str  # the target's name (a key of physiological_targets.VALUES)
    unit: str
    low: float | None
    high: float | None
    source: str

    def value(self, summary: dict) -> float | None:
        try:
            return physiological_targets.value(summary, self.name)
        except (KeyError, TypeError, ZeroDivisionError):
            return None

    def met(self, value: float | None) -> bool | None:
        if value is None or self.low is None:
            return None
        return self.low <= value <= self.high


@functools.cache
def rows(variant_name: str) -> tuple[Row, ...]:
    """The rows of a model variant: ALWAYS, then its targets with their bands."""
    variant = variants.VARIANTS[variant_name]
    if variant.targets:
        path = variant.overlay_dir(resources.DATA_DIR) / variant.targets
        bands = {b.name: b for b in physiological_targets.load_targets(path)}
        banded = [Row(n, bands[n].unit, bands[n].low, bands[n].high, bands[n].source) for n in PHYSIOLOGICAL_KEYS
                  if n in bands]
    else:
        banded = [Row(t.name, t.unit, *t.band(), t.source)
                  for t in paper_targets.load_targets() if t.name in physiological_targets.VALUES]
    named = {r.name for r in banded}
    return tuple([Row(n, u, None, None, "") for n, u in ALWAYS if n not in named] + banded)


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
        label = html.escape(f"{r.name} ({r.unit})")
        body.append(f"<tr title='{html.escape(r.source)}'><td>{label}</td><td id='hs-{r.name}' "
                    f"data-value='{'' if v is None else repr(v)}'>{_number(v)}</td><td>{_number(b)}</td>"
                    f"<td>{band}</td><td>{mark}</td></tr>")
    return head + "".join(body) + "</tbody></table>"
