"""The raw reader against ngspice output of a deck with a closed-form answer."""

import subprocess

import numpy as np
import pytest

from generator.io import rawfile
from generator.errors import SimulationError
from simulators import require_ngspice

# R = 1 kOhm, C = 1 uF, 1 V step at t = 0 (uic, C starts at 0 V): v(t) = 1 - exp(-t / 1 ms)
RC_DECK = """* rc step
V1 in 0 DC 1
R1 in out 1k
C1 out 0 1u IC=0
.tran 10u 5m 0 10u uic
.end
"""


def ngspice_raw(tmp_path, deck, ascii=False):
    ngspice = require_ngspice()
    (tmp_path / "d.cir").write_text(deck)
    env = {"SPICE_ASCIIRAWFILE": "1"} if ascii else {}
    import os
    subprocess.run([ngspice, "-b", "-r", "d.raw", "d.cir"], cwd=tmp_path, check=True, capture_output=True,
                   env={**os.environ, **env}, timeout=60)
    return rawfile.read(tmp_path / "d.raw")


@pytest.mark.simulator
@pytest.mark.parametrize("ascii", [False, True])
def test_rc_step_matches_closed_form(tmp_path, ascii):
    raw = ngspice_raw(tmp_path, RC_DECK, ascii)
    assert raw.plotname.lower().startswith("transient")
    t, v = raw["time"], raw["v(out)"]
    assert {"time", "v(in)", "v(out)", "i(v1)"} <= set(raw.names)
    expected = 1 - np.exp(-t / 1e-3)
    assert np.max(np.abs(v - expected)) <= 1e-3 * 1.0  # relative to the 1 V step
    # source current = -(1 - v) / R (ngspice: current into the + terminal)
    assert raw["i(v1)"][-1] == pytest.approx(-(1 - v[-1]) / 1e3, rel=1e-3)
    assert t[-1] == pytest.approx(5e-3)


@pytest.mark.simulator
def test_truncated_raw_file_is_a_clear_error(tmp_path):
    ngspice_raw(tmp_path, RC_DECK)
    data = (tmp_path / "d.raw").read_bytes()
    (tmp_path / "cut.raw").write_bytes(data[: len(data) - 100])
    with pytest.raises(SimulationError, match="raw file truncated"):
        rawfile.read(tmp_path / "cut.raw")
    (tmp_path / "head.raw").write_bytes(b"Title: x\nNo. Variables: 2\n")
    with pytest.raises(SimulationError, match="truncated raw header"):
        rawfile.read(tmp_path / "head.raw")


@pytest.mark.parametrize("mutate,message", [
    (lambda h: h.replace(b"No. Variables: 2", b"No. Variables: 0"), "impossible 'no. variables'"),
    (lambda h: h.replace(b"No. Variables: 2", b"No. Variables: x"), "'no. variables' is not a count"),
    (lambda h: h.replace(b"No. Variables: 2", b"No. Variables: 3"), "variable line 2 of 3 missing or malformed"),
    (lambda h: h.replace(b"\t1\tv(a)", b"\tv(a)"), "variable line 1 of 2 missing or malformed"),
])
def test_malformed_raw_files(tmp_path, mutate, message):
    header = (b"Title: t\nDate: x\nPlotname: Transient Analysis\nFlags: real\nNo. Variables: 2\nNo. Points: 2\n"
              b"Variables:\n\t0\ttime\ttime\n\t1\tv(a)\tvoltage\nValues:\n 0\t0\n\t1\n 1\t1\n\t2\n")
    path = tmp_path / "bad.raw"
    path.write_bytes(mutate(header))
    with pytest.raises(SimulationError, match=message):
        rawfile.read(path)


def test_nan_data_is_a_divergence(tmp_path):
    import numpy as np

    header = (b"Title: t\nDate: x\nPlotname: Transient Analysis\nFlags: real\nNo. Variables: 2\nNo. Points: 2\n"
              b"Variables:\n\t0\ttime\ttime\n\t1\tv(a)\tvoltage\nBinary:\n")
    path = tmp_path / "nan.raw"
    path.write_bytes(header + np.array([0.0, 1.0, 1.0, np.nan]).astype("<f8").tobytes())
    with pytest.raises(SimulationError, match="non-finite values"):
        rawfile.read(path)


def _complex_raw(path, frequency_imag, value):
    header = (b"Title: t\nDate: x\nPlotname: AC Analysis\nFlags: complex\nNo. Variables: 2\nNo. Points: 1\n"
              b"Variables:\n\t0\tfrequency\tfrequency\n\t1\tv(a)\tvoltage\nBinary:\n")
    path.write_bytes(header + np.array([2.5, frequency_imag, value.real, value.imag]).astype("<f8").tobytes())


def test_complex_scale_ignores_its_imaginary_half(tmp_path):
    """ngspice 39 leaves the imaginary half of the AC frequency scale unset (seen: NaN, 1e+260);
    the frequency is read as the real number it is, the data as written."""
    for garbage in (np.nan, -1.0000235534533385e+260, 0.0):
        _complex_raw(tmp_path / "ac.raw", garbage, 0.5 - 0.25j)
        raw = rawfile.read(tmp_path / "ac.raw")
        assert raw["frequency"].tolist() == [2.5 + 0j]
        assert raw["v(a)"].tolist() == [0.5 - 0.25j]
    _complex_raw(tmp_path / "nan.raw", 0.0, complex(0.5, np.nan))
    with pytest.raises(SimulationError, match="non-finite values"):
        rawfile.read(tmp_path / "nan.raw")
