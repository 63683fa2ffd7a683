"""Arguments refused by the command line before anything runs, each with its option named."""

from pathlib import Path

import pytest

from conftest import ROOT
from generator import cli


def test_jobs_and_values_checked_by_the_command_line(capsys):
    for argv in (["sweep", "x.toml", "--parameter", "a", "--values", "1", "--jobs", "0"],
                 ["sweep", "x.toml", "--parameter", "a", "--values", "1", "--jobs", "-3"],
                 ["simulate", "--timeout", "nan"]):
        with pytest.raises(SystemExit) as e:
            cli.main(argv)
        assert e.value.code == 2
    err = capsys.readouterr().err
    assert "must be 1 or more, got '0'" in err and "must be a positive finite number, got 'nan'" in err


def test_parameter2_needs_values2(capsys):
    path = ROOT / "scenarios" / "carotid_stenosis_70.toml"
    assert cli.main(["sweep", str(path), "--parameter", "stenosis.r_int_carotid.area_reduction_percent", "--values", "50",
                     "--parameter2", "stenosis.r_int_carotid.length_fraction"]) == 2
    assert "--parameter2 and --values2 go together" in capsys.readouterr().err


def test_sweep_arguments_that_make_no_sense(capsys):
    path = str(ROOT / "scenarios" / "carotid_stenosis_70.toml")
    p = "stenosis.r_int_carotid.area_reduction_percent"
    assert cli.main(["sweep", path, "--parameter", p, "--values", "10", "--jobs", "100000"]) == 2
    assert "worker count out of range (value '100000'); allowed: ≥ 1 and ≤ 64" in capsys.readouterr().err
    assert cli.main(["sweep", path, "--parameter", p, "--values", "10,20", "--parameter2", p, "--values2", "30"]) == 2
    assert "the two sweep parameters are the same" in capsys.readouterr().err
    assert cli.main(["generate", "-o", "/tmp/x.cir", "--compartments-for", "r_femoral=3",
                     "--compartments-for", "r_femoral=9"]) == 2
    assert "a vessel given twice (value 'r_femoral')" in capsys.readouterr().err


@pytest.mark.parametrize("words", [["0", "50", "70"], ["0,50,70"], ["0,50", "70"], ["-0.5", "1.5e-3"]])
def test_sweep_values_comma_or_space_separated(words):
    """`hemospice sweep ... --values 0 50 70` stopped with 'unrecognized arguments: 50 70'."""
    from generator.cli.parser import build_parser

    argv = ["sweep", "carotid_stenosis_70", "--parameter", "p", "--values", *words, "--parameter2", "q", "--values2", *words]
    args = build_parser().parse_args(argv)
    expected = [float(x) for w in words for x in w.split(",")]
    assert args.values == args.values2 == expected and args.scenario == "carotid_stenosis_70"


@pytest.mark.parametrize("command", ["simulate", "export", "plot", "calibrate"])
def test_the_data_option_says_its_default_is_the_shipped_data(command, capsys):
    """'(default: data/)' read, from an empty folder, as a data/ of the current folder."""
    with pytest.raises(SystemExit):
        cli.main([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "--data DATA folder of the data files (default: the shipped data, hemospice's own data/, not a data/ of " \
           "the current folder; a tree of your own: vessels.csv and topology.csv, docs/trees.md), or a shipped tree's name (adan56)" in text


def test_data_takes_a_shipped_tree_by_its_name(tmp_path, monkeypatch):
    """Installed, ADAN56 sat in no folder a user could name; --data adan56 finds the shipped one (resources.TREES_DIR),
    a folder of that name in the current one wins, and a path is taken as given."""
    from generator import resources
    from generator.cli.arguments import data_folder
    from generator.cli.parser import build_parser

    monkeypatch.chdir(tmp_path)
    assert (resources.TREES_DIR / "adan56" / "vessels.csv").is_file()
    args = build_parser().parse_args(["simulate", "--data", "adan56", "--model", "physiological"])
    assert args.data == resources.TREES_DIR / "adan56"
    assert cli.arguments.model_from_args(args).vessel_names[0] == "aortic_arch_i"
    (tmp_path / "adan56").mkdir()
    assert data_folder("adan56") == Path("adan56")  # the user's own folder of that name
    assert data_folder("nothing_here") == Path("nothing_here") and data_folder("x/adan56") == Path("x/adan56")
