"""Raw simulator vectors -> physiological waveforms. Where a volt becomes a mmHg.

Names of waveforms:
    pressure:<node>        mmHg   node voltage (1 V = 1 mmHg)
    flow:<element>         ml/s   current of an inductor or a valve flow meter
    volume:<chamber>       ml     stressed volume of a ventricle, C (P_v - P_act)

``Waveforms`` holds a uniform time grid (resampled from the simulator's own time
points by linear interpolation; every PWL corner is a simulator time point).
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass

import numpy as np

from . import units
from .circuit import GROUND, Circuit
from .errors import SimulationError
from .fileio import number
from .rawfile import RawData


@dataclass
class Waveforms:
    time_s: np.ndarray
    series: dict[str, np.ndarray]  # name -> values on time_s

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
        """CSV with a time_s column and one column per waveform, sorted names, fixed format."""
        names = sorted(self.series)
        out = io.StringIO()
        w = csv.writer(out, lineterminator="\n")
        w.writerow(["time_s"] + names)
        cols = [self.time_s] + [self.series[n] for n in names]
        for i in range(len(self.time_s)):
            w.writerow([f"{c[i]:.9g}" for c in cols])
        return out.getvalue()

    @staticmethod
    def from_csv(text: str) -> "Waveforms":
        rows = list(csv.reader(io.StringIO(text)))
        if not rows or rows[0][0] != "time_s":
            raise SimulationError("not a hemospice waveform CSV (first column must be time_s)")
        data = np.array([[float(x) for x in r] for r in rows[1:]])
        return Waveforms(data[:, 0], {n: data[:, i + 1] for i, n in enumerate(rows[0][1:])})


def _vector(raw: RawData, name: str) -> np.ndarray:
    try:
        return raw[name]
    except KeyError:
        raise SimulationError(f"the simulator output has no vector {name!r}") from None


def node_voltage(raw: RawData, node: str) -> np.ndarray:
    return np.zeros(len(raw["time"])) if node == GROUND else _vector(raw, f"v({node})")


def waveforms(raw: RawData, circuit: Circuit, layout, t0: float, t1: float, step_s: float) -> Waveforms:
    """Every node pressure, inductor and meter flow and ventricle volume on a uniform grid in [t0, t1]."""
    conv = units.convention(layout.convention)
    t_raw = _vector(raw, "time")
    n = int(round((t1 - t0) / step_s))
    grid = t0 + step_s * np.arange(n + 1)
    series: dict[str, np.ndarray] = {}
    for node in circuit.nodes():
        series[f"pressure:{node}"] = np.interp(grid, t_raw, node_voltage(raw, node)) * units.VOLT_PER_MMHG
    for e in circuit.elements():
        if e.kind in "LV" and not e.name.startswith(("V_left_ventricle", "V_right_ventricle")):
            series[f"flow:{e.name}"] = conv.flow_ml_s(np.interp(grid, t_raw, _vector(raw, f"i({e.name})")))
    caps = {e.name: e for e in circuit.elements()}
    for chamber, cap in layout.ventricle_cap.items():
        e = caps[cap]
        dv = node_voltage(raw, e.nodes[0]) - node_voltage(raw, e.nodes[1])
        series[f"volume:{chamber}_ventricle"] = conv.volume_ml(e.value * np.interp(grid, t_raw, dv))
    return Waveforms(grid, series)


def state_at(raw: RawData, circuit: Circuit, t: float) -> dict[str, float]:
    """Capacitor voltages and inductor currents at time t (linear interpolation)."""
    t_raw = _vector(raw, "time")
    state: dict[str, float] = {}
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
