"""The named sites of ``waveforms.csv``: what a person reads, in columns named by site, quantity and unit.

A results set's ``waveforms.csv`` holds, by default (``waveforms="sites"``), one column a named
site and quantity, its header ``<site> <quantity> (<unit>)`` (docs/summary-schema.md, "waveforms.csv"):

    time (s)
    left_ventricle pressure (mmHg), left_ventricle volume (ml), right_ventricle ... (the chambers)
    left_atrium pressure (mmHg), right_atrium ..., aortic_root ..., pulm_root ... (heart nodes)
    aortic valve flow (ml/s), mitral ..., tricuspid ..., pulmonary ... (valves)
    <vessel> inlet pressure (mmHg)   where it leaves its parent (the aortic root for asc_aorta)
    <vessel> outlet pressure (mmHg)  the pressure summary.json reports for it (``Layout.vessel_node``)
    <vessel> inlet flow (ml/s)       through its first compartment
    <vessel> outlet flow (ml/s)      through its last compartment
    <bed> pressure (mmHg), <bed> inflow (ml/s)   each Windkessel bed (physiological model)
    <block> pressure (mmHg)          the periphery, veins and lungs (``blocks.csv``)

``waveforms="all"`` keeps every node, inductor and meter under its internal name
(``pressure:<node>``, ``flow:<element>``, ``volume:<chamber>``; ``generator.results.waveforms``), with
a ``time_s`` column. ``internal`` reads either back into the internal names a figure uses.
"""

from __future__ import annotations

from generator.errors import HemospiceError
from generator.results.waveforms import Waveforms

CHOICES = ("sites", "all")  # what waveforms.csv holds
SITE_DIGITS = 6  # significant digits of a named site's value (0.001 mmHg at 100 mmHg); time keeps 9, every node 9
TIME = "time (s)"
PRESSURE, FLOW, VOLUME = "pressure (mmHg)", "flow (ml/s)", "volume (ml)"
CHAMBERS = ("left_ventricle", "right_ventricle")
HEART_NODES = ("left_atrium", "right_atrium", "aortic_root", "pulm_root")


def columns(layout) -> list[tuple[str, str]]:
    """(column label, internal waveform name) of every named site of a built circuit, in the file's order."""
    out = []
    for chamber in CHAMBERS:
        out += [(f"{chamber} {PRESSURE}", f"pressure:{chamber}"), (f"{chamber} {VOLUME}", f"volume:{chamber}")]
    out += [(f"{node} {PRESSURE}", f"pressure:{node}") for node in HEART_NODES]
    out += [(f"{valve} valve {FLOW}", f"flow:{meter}") for valve, meter in layout.valve_meter.items()]
    for vessel, inflow in layout.vessel_flow.items():
        out += [(f"{vessel} inlet {PRESSURE}", f"pressure:{layout.vessel_inlet[vessel]}"),
                (f"{vessel} outlet {PRESSURE}", f"pressure:{layout.vessel_node[vessel]}"),
                (f"{vessel} inlet {FLOW}", f"flow:{inflow}"),
                (f"{vessel} outlet {FLOW}", f"flow:{layout.vessel_outflow[vessel]}")]
    for bed, meter in layout.bed_meter.items():
        out += [(f"{bed} {PRESSURE}", f"pressure:{layout.vessel_node[bed]}"), (f"{bed} in{FLOW}", f"flow:{meter}")]
    named = {label.split(" ")[0] for label, _ in out}
    out += [(f"{block} {PRESSURE}", f"pressure:{node}") for block, node in layout.vessel_node.items()
            if block not in named]
    return out


def select(w: Waveforms, layout, waveforms: str = "sites") -> tuple[list[str], list]:
    """(header, columns) of waveforms.csv: the named sites (``columns``) or every waveform (``all``)."""
    if waveforms == "all":
        names = sorted(w.series)
        return ["time_s"] + names, [w.time_s] + [w.series[n] for n in names]
    if waveforms != "sites":
        raise ValueError(f"waveforms must be one of {', '.join(CHOICES)}, not {waveforms!r}")
    pairs = columns(layout)
    return [TIME] + [label for label, _ in pairs], [w.time_s] + [w.series[key] for _, key in pairs]


def to_csv(w: Waveforms, layout, waveforms: str = "sites") -> str:
    """The text of waveforms.csv (``select``): fixed format, one row a simulator time point; the named
    sites' values with ``SITE_DIGITS`` significant digits, every node's (``all``) with 9."""
    header, table = select(w, layout, waveforms)
    return Waveforms.table_csv(header, table, SITE_DIGITS if waveforms == "sites" else 9)


def internal(w: Waveforms, layout) -> Waveforms:
    """Waveforms read from a waveforms.csv (``Waveforms.from_csv``) under the internal names a figure uses:
    a file of every node (``time_s`` first) as it is; a file of named sites mapped back by ``columns``
    (a column this model does not name is refused by name)."""
    if all(":" in name for name in w.series):  # pressure:<node>, flow:<element>, volume:<chamber>
        return w
    known = dict(columns(layout))
    unknown = [label for label in w.series if label not in known]
    if unknown:
        raise HemospiceError(f"column {unknown[0][:80]!r} is no named site of this model's waveforms "
                             f"({len(unknown)} such columns)")
    return Waveforms(w.time_s, {known[label]: values for label, values in w.series.items()})
