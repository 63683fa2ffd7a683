"""A small reader of SPICE raw files (ngspice binary and ASCII, real data).

Why our own: PySpice reads raw data only through its shared-library backend and
spicelib pulls in a large dependency for one function. The format is short: a
text header (Title, Date, Plotname, Flags, No. Variables, No. Points, Variables)
then ``Binary:`` with float64 rows (point-major) or ``Values:`` in ASCII.
Real (transient, operating point) and complex (AC) plots are read; complex
data come back as complex128 (ngspice stores each value as a real/imaginary pair). Tested in tests/io/test_rawfile.py against decks with
hand-derivable results.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from generator.errors import SimulationError


@dataclass
class RawData:
    plotname: str
    names: list[str]  # lower-case, as ngspice writes them: time, v(node) or node, l_x#branch
    data: np.ndarray  # shape (points, variables); complex128 for AC plots

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.data[:, self.names.index(name.lower())]
        except ValueError:
            raise KeyError(name) from None

    def __contains__(self, name: str) -> bool:
        return name.lower() in self.names


def read(path: Path | str) -> RawData:
    """The last plot of a raw file."""
    raw = Path(path).read_bytes()
    plots = []
    pos = 0
    while pos < len(raw):
        plot, pos = _read_plot(raw, pos, str(path))
        plots.append(plot)
    if not plots:
        raise SimulationError(f"{path}: empty raw file")
    return plots[-1]


def _read_plot(raw: bytes, pos: int, where: str) -> tuple[RawData, int]:
    header: dict[str, str] = {}
    names: list[str] = []
    n_vars = n_points = None
    while True:
        end = raw.find(b"\n", pos)
        if end < 0:
            raise SimulationError(f"{where}: truncated raw header")
        line = raw[pos:end].decode("latin-1").rstrip("\r")
        pos = end + 1
        key, _, value = line.partition(":")
        key = key.strip().lower()
        if key == "variables":
            if n_vars is None:
                raise SimulationError(f"{where}: 'Variables' before 'No. Variables'")
            for k in range(n_vars):
                end = raw.find(b"\n", pos)
                fields = raw[pos:end].decode("latin-1").split() if end >= 0 else []
                if len(fields) < 2 or fields[0] != str(k):
                    raise SimulationError(f"{where}: variable line {k} of {n_vars} missing or malformed")
                pos = end + 1
                names.append(fields[1].lower())
            continue
        if key in ("binary", "values"):
            break
        header[key] = value.strip()
        try:
            if key == "no. variables":
                n_vars = int(value)
            elif key == "no. points":
                n_points = int(value)
        except ValueError:
            raise SimulationError(f"{where}: {key!r} is not a count: {value.strip()!r}") from None
        if (key == "no. variables" and n_vars < 1) or (key == "no. points" and n_points < 0):
            raise SimulationError(f"{where}: impossible {key!r}: {value.strip()}")
    if n_vars is None or n_points is None:
        raise SimulationError(f"{where}: raw header lacks variable or point counts")
    is_complex = "complex" in header.get("flags", "").lower()
    if key == "binary":
        width = 2 if is_complex else 1
        size = n_vars * n_points * 8 * width
        if len(raw) - pos < size:
            raise SimulationError(f"{where}: raw file truncated ({len(raw) - pos} of {size} data bytes)")
        flat = np.frombuffer(raw, dtype="<f8", count=n_vars * n_points * width, offset=pos)
        if is_complex:
            pairs = flat.reshape(n_points, n_vars, 2).copy()
            # the scale (frequency) is real: ngspice 39 writes its imaginary half from memory it
            # never set (mostly 0, sometimes any double, NaN in about 1 run in 2 000 here)
            pairs[:, 0, 1] = 0.0
            data = pairs[:, :, 0] + 1j * pairs[:, :, 1]
        else:
            data = flat.reshape(n_points, n_vars)
        pos += size
    else:
        if is_complex:
            raise SimulationError(f"{where}: ASCII complex raw data are not supported; use binary raw files")
        tokens = []
        text_end = raw.find(b"Title:", pos)
        chunk = raw[pos: text_end if text_end >= 0 else len(raw)].decode("latin-1").split()
        # ASCII: each point is "index value" then n_vars-1 values
        i = 0
        for _ in range(n_points):
            i += 1  # point index
            tokens.extend(float(t) for t in chunk[i:i + n_vars])
            i += n_vars
        data = np.array(tokens).reshape(n_points, n_vars)
        pos = text_end if text_end >= 0 else len(raw)
    data = np.array(data)
    if not np.all(np.isfinite(data)):
        raise SimulationError(f"{where}: the simulator wrote non-finite values (NaN or infinity): it diverged")
    return RawData(header.get("plotname", ""), names, data), pos
