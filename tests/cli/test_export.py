"""hemospice export --format svzerod: the file, standard output, the guard on a foreign file."""

import json

import pytest

from generator import cli
from generator.formats import svzerod
from simulators import require_ngspice

pytestmark = pytest.mark.simulator


def test_export_writes_the_svzerod_file_and_the_same_text_to_stdout(tmp_path, capsys):
    require_ngspice()
    out = tmp_path / "tree.json"
    assert cli.main(["export", "--format", "svzerod", "-o", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    text = out.read_text()
    config = json.loads(text)
    assert text.startswith(svzerod.MARK)
    assert config["hemospice"]["model"] == "paper" and config["hemospice"]["units"]["flow"] == "cm^3/s"
    assert {b["bc_type"] for b in config["boundary_conditions"]} == {"FLOW", "RCR"}
    inflow = next(b for b in config["boundary_conditions"] if b["bc_type"] == "FLOW")["bc_values"]
    assert 90 < sum(inflow["Q"][:-1]) / (len(inflow["Q"]) - 1) < 110  # the paper model's ~100 ml/s output
    assert cli.main(["export", "--format", "svzerod"]) == 0
    assert capsys.readouterr().out == text  # deterministic: the same bytes
    assert cli.main(["export", "--format", "svzerod", "-o", str(out)]) == 0  # its own file: written over


def test_export_refuses_to_write_over_a_file_it_did_not_write(tmp_path, capsys):
    out = tmp_path / "case.json"
    out.write_text('{"vessels": []}\n')
    assert cli.main(["export", "--format", "svzerod", "-o", str(out)]) == 2
    assert "is not an svZeroDSolver file hemospice wrote" in capsys.readouterr().err
    assert out.read_text() == '{"vessels": []}\n'


def test_export_needs_a_known_format(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["export", "--format", "fmu"])
    assert exc.value.code == 2
    assert "invalid choice: 'fmu'" in capsys.readouterr().err
