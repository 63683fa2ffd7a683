"""Raw simulator vectors -> physiological waveforms. Where a volt becomes a mmHg.

Names of waveforms:
    pressure:<node>        mmHg   node voltage (1 V = 1 mmHg)
    flow:<element>         ml/s   current of an inductor or a valve flow meter
    volume:<chamber>       ml     stressed volume of a ventricle, C (P_v - P_act)

``Waveforms`` holds either the simulator's own time points in a window (with the two
window ends interpolated in), for metrics: integrals over valve flows, whose edges the
simulator resolves with small steps, stay exact there (resampling them on a uniform
grid overestimated the stroke volume by 0.18 %); or a uniform grid, for comparing a
beat with the one before.
"""

from __future__ import annotations

import csv
import io
import re
from dataclasses import dataclass

import numpy as np

from generator.model import units
from generator.netlist.circuit import GROUND, Circuit
from generator.errors import SimulationError
from generator.io.files import number
from generator.io.frozen import FrozenDict, frozen_array
from generator.io.rawfile import RawData


@dataclass(frozen=True)
class Waveforms:
    """Waveforms on a common time grid; immutable (its arrays ``writeable=False``, its mapping
    read-only: ``io.frozen``); a changed set is a new Waveforms."""

    time_s: np.ndarray
    series: dict[str, np.ndarray]  # name -> values on time_s

    def __post_init__(self) -> None:
        object.__setattr__(self, "time_s", frozen_array(np.asarray(self.time_s)))
        object.__setattr__(self, "series", FrozenDict({k: frozen_array(np.asarray(v)) for k, v in self.series.items()}))

    def __getitem__(self, name: str) -> np.ndarray:
        return self.series[name]

    def pressure(self, node: str) -> np.ndarray:
        return self.series[f"pressure:{node}"]

    def flow(self, element: str) -> np.ndarray:
        return self.series[f"flow:{element}"]

    def window(self, t0: float, t1: float) -> "Waveforms":
        """Samples with t0 <= t <= t1 (both ends included on the grid)."""
        eps = 1e-9 * max(1.0, abs(t1))
        m = (self.time_s >= t0 - eps) & (self.time_s <= t1 + eps)
        return Waveforms(self.time_s[m], {k: v[m] for k, v in self.series.items()})

    def to_csv(self) -> str:
        """CSV with a time_s column and one column per waveform, sorted names, fixed format
        (every waveform under its internal name: ``waveforms.csv`` of ``save(waveforms="all")``)."""
        names = sorted(self.series)
        return self.table_csv(["time_s"] + names, [self.time_s] + [self.series[n] for n in names])

    @staticmethod
    def table_csv(header: list[str], columns: list, digits: int = 9) -> str:
        """CSV of ``columns`` (time first) under ``header``: the time as f"{x:.9g}", each value with
        ``digits`` significant digits."""
        out = io.StringIO()
        csv.writer(out, lineterminator="\n").writerow(header)
        table = np.column_stack(columns)
        line = ",".join(["%.9g"] + [f"%.{digits}g"] * (table.shape[1] - 1))  # as f"{x:.9g}", a row at a time
        out.writelines(line % tuple(row) + "\n" for row in table.tolist())
        return out.getvalue()

    @staticmethod
    def from_csv(text: str) -> "Waveforms":
        """A waveforms.csv read back, its columns by their headers (``time_s`` or ``time (s)`` first:
        internal names or named sites, ``generator.results.sites``)."""
        rows = list(csv.reader(io.StringIO(text)))
        if not rows or not rows[0] or rows[0][0] not in TIME_COLUMNS:
            raise SimulationError("not a hemospice waveform CSV (first column must be time_s or 'time (s)')")
        width = len(rows[0])
        if len(rows) < 3 or any(len(r) != width for r in rows[1:]):
            raise SimulationError("not a complete hemospice waveform CSV (rows of unequal length or too few)")
        body = text[text.find("\n") + 1:]  # the numbers as this class writes them: ASCII decimals only
        try:
            if not _ASCII_NUMBERS.fullmatch(body):
                raise ValueError
            data = np.array([[float(x) for x in r] for r in rows[1:]])
        except ValueError:  # 1_0, Arabic-Indic or full-width digits (float() reads them), words
            raise SimulationError("the waveform CSV holds a cell that is not an ASCII decimal number") from None
        if not np.all(np.isfinite(data)):
            raise SimulationError("the waveform CSV holds non-finite values (NaN or infinity)")
        return Waveforms(data[:, 0], {n: data[:, i + 1] for i, n in enumerate(rows[0][1:])})


TIME_COLUMNS = ("time_s", "time (s)")  # every node under its internal name; the named sites
_ASCII_NUMBERS = re.compile(r"[!-^`-~\r\n]*")  # printable ASCII without blanks and '_' (1_0)


def _vector(raw: RawData, name: str) -> np.ndarray:
    try:
        return raw[name]
    except KeyError:
        raise SimulationError(f"the simulator output has no vector {name!r}") from None


def node_voltage(raw: RawData, node: str) -> np.ndarray:
    return np.zeros(len(raw["time"])) if node == GROUND else _vector(raw, f"v({node})")


def window_grid(t_raw: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """The simulator's time points strictly inside (t0, t1), and t0 and t1 themselves."""
    eps = 1e-9 * max(1.0, abs(t1))
    inside = t_raw[(t_raw > t0 + eps) & (t_raw < t1 - eps)]
    return np.concatenate([[t0], inside, [t1]])


def waveforms(raw: RawData, circuit: Circuit, layout, t0: float, t1: float,
              step_s: float | None = None) -> Waveforms:
    """Every node pressure, inductor and meter flow and ventricle volume in [t0, t1]: on the
    simulator's own time points (``step_s`` None) or on a uniform grid of ``step_s``."""
    conv = units.convention(layout.convention)
    t_raw = _vector(raw, "time")
    if step_s is None:
        grid = window_grid(t_raw, t0, t1)
    else:
        n = int(round((t1 - t0) / step_s))
        grid = t0 + step_s * np.arange(n + 1)
    series: dict[str, np.ndarray] = {}
    for node in circuit.nodes():
        series[f"pressure:{node}"] = units.volt_to_mmhg(np.interp(grid, t_raw, node_voltage(raw, node)))
    for e in circuit.elements():
        if e.kind in "LV" and not e.name.startswith(("V_left_ventricle", "V_right_ventricle")):
            series[f"flow:{e.name}"] = conv.flow_ml_s(np.interp(grid, t_raw, _vector(raw, f"i({e.name})")))
    caps = {e.name: e for e in circuit.elements()}
    for chamber, cap in layout.ventricle_cap.items():
        e = caps[cap]
        dv = node_voltage(raw, e.nodes[0]) - node_voltage(raw, e.nodes[1])
        series[f"volume:{chamber}_ventricle"] = conv.volume_ml(e.value * np.interp(grid, t_raw, dv))
    return Waveforms(grid, series)


def volume_ml(raw: RawData, element: str, t0: float, t1: float, convention: str) -> float:
    """Volume through an inductor or flow meter between t0 and t1, by the trapezoidal rule on
    the simulator's own time points, in ml."""
    t_raw = _vector(raw, "time")
    grid = window_grid(t_raw, t0, t1)
    current = np.interp(grid, t_raw, _vector(raw, f"i({element})"))
    return units.convention(convention).volume_ml(float(np.trapezoid(current, grid)))


def state_at(raw: RawData, circuit: Circuit, t: float) -> dict[str, float]:
    """Capacitor voltages and inductor currents at time t (linear interpolation), and every
    node voltage (keys ``v(<node>)``)."""
    t_raw = _vector(raw, "time")
    state: dict[str, float] = {}
    for node in circuit.nodes():
        if node != GROUND:
            state[f"v({node})"] = float(np.interp(t, t_raw, node_voltage(raw, node)))
    for e in circuit.elements():
        if e.kind == "C":
            v = node_voltage(raw, e.nodes[0]) - node_voltage(raw, e.nodes[1])
            state[e.name] = float(np.interp(t, t_raw, v))
        elif e.kind == "L":
            state[e.name] = float(np.interp(t, t_raw, _vector(raw, f"i({e.name})")))
    return state


def format_state(state: dict[str, float]) -> dict[str, float]:
    """State values rounded to the netlist's number format, so a written deck reproduces them."""
    return {k: float(number(v)) for k, v in state.items()}


def states_at(raw: RawData, circuit: Circuit, times: list[float]) -> list[dict[str, float]]:
    """``state_at`` at each of ``times``, every vector interpolated once for all of them (the same
    numbers: the steady solve's beat-end states, five at a time)."""
    t_raw = _vector(raw, "time")
    t = np.asarray(times, dtype=float)
    columns: dict[str, np.ndarray] = {}
    for node in circuit.nodes():
        if node != GROUND:
            columns[f"v({node})"] = np.interp(t, t_raw, node_voltage(raw, node))
    for e in circuit.elements():
        if e.kind == "C":
            columns[e.name] = np.interp(t, t_raw, node_voltage(raw, e.nodes[0]) - node_voltage(raw, e.nodes[1]))
        elif e.kind == "L":
            columns[e.name] = np.interp(t, t_raw, _vector(raw, f"i({e.name})"))
    return [{k: float(v[j]) for k, v in columns.items()} for j in range(len(t))]
