"""The commands end to end: what they write, what they refuse, and that a refusal writes nothing."""

import pytest

from conftest import edit
from generator import cli


def test_cli_bad_input_exits_2_and_writes_nothing(data_copy, tmp_path, capsys):
    edit(data_copy / "vessels.csv", "thickness_cm", "thickness_mm")
    out = tmp_path / "elements.csv"
    assert cli.main(["elements", "--data", str(data_copy), "-o", str(out)]) == 2
    assert "missing column 'thickness_cm'" in capsys.readouterr().err
    assert not out.exists()


def test_cli_writes_elements(tmp_path, capsys):
    out = tmp_path / "e.csv"
    assert cli.main(["elements", "--convention", "consistent", "--compartments", "2", "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert len(lines) == 1 + 36 * 2 + 11
    assert "consistent convention, 83 compartments" in capsys.readouterr().out


@pytest.mark.parametrize("argv,message", [
    (["generate", "--compartments", "1000000"], "compartment count out of range (value '1000000'); allowed: ≥ 1 and ≤ 1000"),
    (["generate", "--beats", "100000"], "beats out of range (value '100000'); allowed: ≥ 1 and ≤ 10000"),
    (["generate", "--steps-per-beat", "2000000"], "allowed: ≥ 20 and ≤ 1000000 (LIMITS"),
    (["generate", "--steps-per-beat", "1000000"], "time step below the limit"),
    (["simulate", "--compartments-for", "r_femoral=0"], "compartment count out of range (value '0')"),
])
def test_absurd_sizes_refused_before_running(argv, message, tmp_path, capsys):
    out = tmp_path / "x"
    assert cli.main(argv + (["-o", str(out)] if argv[0] == "generate" else ["--results", str(out)])) == 2
    err = capsys.readouterr().err
    assert message in err
    assert "generator/" in err  # says where the limit is set, so it can be changed
    assert not out.exists()
