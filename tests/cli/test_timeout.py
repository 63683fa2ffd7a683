"""``--timeout``: any positive time up to a day is honoured, however small; the rest refused."""

import pytest

from generator import cli
from simulators import require_ngspice


@pytest.mark.parametrize("value", ["0", "-1", "86401", "1e300", "inf", "nan", "abc"])
def test_a_timeout_out_of_range_is_refused_with_the_range(value, tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["simulate", "--timeout", value, "--results", str(tmp_path / "r")])
    assert e.value.code == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err.splitlines()[-1]
    assert err.startswith("hemospice simulate: error: argument --timeout: ")
    assert err.endswith(f"got {value!r}; allowed: > 0 and ≤ 86400 s (TIMEOUT_RANGE in generator/run/engines.py)")
    assert not (tmp_path / "r").exists()


@pytest.mark.simulator
def test_a_tiny_timeout_stops_simulate_with_the_simulator_failure_exit(tmp_path, capsys):
    """Before: ``--timeout 1e-9`` was ignored (checked only after a first wait of 0.25 s, longer
    than a whole run of the paper model's first two beats), and the run went on, exit 0."""
    require_ngspice()
    assert cli.main(["simulate", "--timeout", "1e-9", "--results", str(tmp_path / "r"), "--no-figures"]) \
        == cli.Exit.BAD_INPUT == 2
    err = capsys.readouterr().err
    assert err.startswith("hemospice: error: ngspice did not finish within 1e-09 s (deck and log kept in "), err
    assert not (tmp_path / "r").exists()


def test_the_api_refuses_a_timeout_out_of_range_before_anything_runs():
    import generator as hs

    with pytest.raises(hs.InputError, match=r"option --timeout: timeout out of range \(value '0'\); allowed: > 0 "
                                            r"and ≤ 86400 s"):
        hs.simulate(hs.Model.default(), timeout_s=0)
