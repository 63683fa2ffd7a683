"""Issue 22, the command line's rough edges: --model where a model is built, shipped scenarios and cohorts
by name, the optional extras checked before any work, the repository-maintenance commands apart."""

from __future__ import annotations

import csv
import re
import subprocess
import sys
from pathlib import Path

import pytest

import generator as hs
from conftest import ROOT
from generator import cli, extras, resources
from generator.cli import parser as cli_parser
from generator.cli.arguments import model_from_args
from generator.io import shipped
from simulators import require_ngspice

SCENARIO = "carotid_stenosis_70"
NAMED = "stenosis.r_int_carotid.area_reduction_percent"


# --- --model --------------------------------------------------------------------------------

@pytest.mark.parametrize("argv", [["elements"], ["generate"], ["simulate"], ["compare", SCENARIO],
                                  ["sweep", SCENARIO, "--parameter", NAMED, "--values", "50"]])
def test_every_command_that_builds_a_model_takes_the_model_options(argv):
    """sweep had no --model (compare had, without --convention, --compartments ...): one set of options."""
    args = cli_parser.build_parser().parse_args(argv + ["--model", "physiological", "--compartments", "2"])
    model = model_from_args(args)
    assert (model.variant.name, model.options.compartments) == ("physiological", 2)


@pytest.mark.parametrize("argv,whose", [(["cohort", "healthy_adults"], "the cohort file's"),
                                        (["sensitivity", "sensitivity_physiological"], "the study file's"),
                                        (["plot", "results"], "the results folder's")])
def test_a_command_whose_file_fixes_the_model_refuses_model(argv, whose, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv + ["--model", "paper"]) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert f"option --model: hemospice {argv[0]} takes no --model: the model is {whose} own (set it there)" in err
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(SystemExit):
        cli.main([argv[0], "--help"])
    assert f"not taken: the model is {whose} own" in capsys.readouterr().out


# --- shipped files by name ------------------------------------------------------------------------

def test_shipped_scenarios_and_cohorts_are_found_by_name_and_a_path_still_works():
    assert shipped.find(SCENARIO) == resources.SCENARIO_DIR / f"{SCENARIO}.toml"
    assert shipped.find("healthy_adults", "cohort") == resources.COHORT_DIR / "healthy_adults.toml"
    assert shipped.find("sensitivity_physiological", "sensitivity study").name == "sensitivity_physiological.toml"
    assert shipped.find("my/own.toml") == Path("my/own.toml") and shipped.find("x.toml") == Path("x.toml")
    assert hs.load_scenario(SCENARIO).name == "70 % stenosis of the right internal carotid artery"
    assert hs.load_scenario(SCENARIO, hs.Model.of_identity("physiological")).sites[-1] == "r_int_carotid"
    assert hs.load_cohort("healthy_adults").model == "physiological"


def test_an_unknown_name_lists_the_shipped_ones_with_the_closest(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["compare", "carotid_stenosis70"]) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert ("scenario 'carotid_stenosis70': no such shipped scenario (did you mean 'carotid_stenosis_70'?) and no "
            "such file ('hemospice scenarios' lists the shipped ones)") in err
    assert "allowed: aortic_stiffening, aortic_valve_stenosis, carotid_stenosis_70," in err
    assert cli.main(["cohort", "healthy_adult"]) == cli.Exit.BAD_INPUT
    assert "no such shipped cohort (did you mean 'healthy_adults'?)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    # the old README's form, from a folder without scenarios/ (an installed package): the name it means
    assert cli.main(["compare", "scenarios/carotid_stenosis_70.toml"]) == cli.Exit.BAD_INPUT
    assert ("scenarios/carotid_stenosis_70.toml: no such file; a scenario of that name is shipped: give its name, "
            "'carotid_stenosis_70'") in capsys.readouterr().err


def test_shipped_files_are_found_where_an_installed_package_keeps_them(tmp_path, monkeypatch):
    """Installed, the files sit in generator/_resources/: found there by name (resources, read at call time)."""
    (tmp_path / "scenarios").mkdir()
    (tmp_path / "cohorts").mkdir()
    (tmp_path / "scenarios" / "mine.toml").write_text('name = "my scenario"\n[heart_rate]\nhz = 2.0\n')
    (tmp_path / "cohorts" / "group.toml").write_text('name = "my group"\nmodel = "paper"\n')
    monkeypatch.setattr(resources, "SCENARIO_DIR", tmp_path / "scenarios")
    monkeypatch.setattr(resources, "COHORT_DIR", tmp_path / "cohorts")
    assert shipped.find("mine") == tmp_path / "scenarios" / "mine.toml"
    assert shipped.find("group", "cohort") == tmp_path / "cohorts" / "group.toml"
    assert f"scenarios ({tmp_path / 'scenarios'}):\n  mine  my scenario\n" in shipped.listing()


def test_the_scenarios_command_lists_every_shipped_file_with_its_description(capsys):
    assert cli.main(["scenarios"]) == cli.Exit.DONE
    out = capsys.readouterr().out
    for folder in (ROOT / "scenarios", ROOT / "cohorts"):
        for f in folder.glob("*.toml"):
            assert re.search(rf"^  {f.stem} +\S", out, re.M), f.stem
    assert re.search(r"^  carotid_stenosis_70 +70 % stenosis of the right internal carotid artery$", out, re.M)
    assert re.search(r"^  healthy_adults +healthy adults 25-75 y, physiological model$", out, re.M)
    assert "sensitivity studies (" in out and "cohorts (" in out


def test_cohorts_ship_in_the_package():
    """setup.py copies cohorts/*.toml into the wheel, MANIFEST.in into the sdist (check-install.sh runs them)."""
    assert '"cohorts": ("*.toml",)' in (ROOT / "setup.py").read_text()
    assert "recursive-include cohorts *.toml" in (ROOT / "MANIFEST.in").read_text()


@pytest.mark.simulator
def test_a_shipped_scenario_runs_by_name_and_the_named_path_means_what_the_api_means(tmp_path, monkeypatch, capsys):
    """compare and sweep find carotid_stenosis_70 by name; the sweep's named path sets the scenario's stenosis,
    and gives what hs.sweep gives for the same path on the model (one grammar, one meaning)."""
    require_ngspice()
    monkeypatch.chdir(tmp_path)
    assert cli.main(["sweep", SCENARIO, "--parameter", NAMED, "--values", "50", "--jobs", "1"]) == cli.Exit.DONE
    row, = csv.DictReader((tmp_path / "results" / "sweep" / SCENARIO / "sweep.csv").open())
    assert float(row[NAMED]) == 50
    api, = hs.sweep(hs.Model.default(), NAMED, [50]).rows
    assert float(row["cardiac_output_ml_s"]) == pytest.approx(api["cardiac_output_ml_s"], rel=1e-6)
    capsys.readouterr()
    assert cli.main(["compare", SCENARIO, "--no-figures"]) == cli.Exit.DONE
    assert "70 % stenosis of the right internal carotid artery" in capsys.readouterr().out
    assert (tmp_path / "results" / "compare" / SCENARIO / "comparison.csv").is_file()


# --- one grammar of parameter paths ---------------------------------------------------------------

def test_the_old_position_form_is_refused_with_the_named_path(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert cli.main(["sweep", SCENARIO, "--parameter", "stenosis.0.area_reduction_percent", "--values", "50"]) == 2
    assert f"(did you mean '{NAMED}'?)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(hs.InputError, match=r"a stenosis is named by its vessel, not by a position"):
        hs.sweep(hs.Model.default(), "stenosis.0.area_reduction_percent", [50])


def test_the_benchmark_sweeps_a_path_of_the_grammar(dataset):
    from generator.io import tomlfile
    from generator.model import scenario_paths
    from generator.reports import benchmark

    _, raw = tomlfile.read(resources.SCENARIO_DIR / benchmark.SWEEP_SCENARIO, "scenario")
    assert scenario_paths.split(raw, hs.Model(dataset), [benchmark.SWEEP_PARAMETER]) == ([benchmark.SWEEP_PARAMETER], [])


# --- optional extras --------------------------------------------------------------------------------

def _without(modules: list[str], argv: list[str], cwd: Path) -> subprocess.CompletedProcess:
    """``hemospice argv`` in a process where ``modules`` cannot be imported (sys.modules[name] = None)."""
    code = (f"import sys\nfor m in {modules!r}: sys.modules[m] = None\n"
            f"from generator.cli import main\nsys.exit(main({argv!r}))")
    return subprocess.run([sys.executable, "-c", code], cwd=cwd, capture_output=True, text=True,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"}, timeout=120)


def test_a_cohort_without_pyarrow_stops_before_any_subject(tmp_path):
    """It simulated every subject, then died with exit 3 (ModuleNotFoundError: No module named 'pyarrow')."""
    cohort = tmp_path / "two.toml"
    cohort.write_text('name = "two"\nmodel = "paper"\nsubjects = 2\nseed = 1\n\n[[parameter]]\npath = "heart_rate_hz"\n'
                      'distribution = "normal"\nmean = 1.2\nsd = 0.05\n')
    run = _without(["pyarrow"], ["cohort", str(cohort), "--jobs", "1"], tmp_path)
    assert run.returncode == 2, run.stderr
    assert run.stderr == ("hemospice: error: hemospice cohort needs pyarrow (Parquet tables), which is not installed: "
                          "pip install 'hemospice[studies]'\n")
    assert run.stdout == "" and sorted(p.name for p in tmp_path.iterdir()) == ["two.toml"]  # no subject, no folder


@pytest.mark.parametrize("modules,argv,line", [
    (["SALib"], ["sensitivity", "sensitivity_physiological"],
     "hemospice sensitivity needs SALib (sensitivity analysis), which is not installed: pip install 'hemospice[studies]'"),
    (["distributed"], ["sweep", SCENARIO, "--parameter", NAMED, "--values", "50", "--engine", "dask"],
     "hemospice sweep needs distributed (the Dask engine), which is not installed: pip install 'hemospice[studies]'"),
])
def test_a_command_needing_an_extra_names_its_pip_line(tmp_path, modules, argv, line):
    run = _without(modules, argv, tmp_path)
    assert (run.returncode, run.stderr) == (2, f"hemospice: error: {line}\n")
    assert run.stdout == "" and list(tmp_path.iterdir()) == []


def test_missing_extras_are_named_together_and_a_new_one_registers(monkeypatch):
    monkeypatch.setattr(extras, "MODULES", dict(extras.MODULES))
    extras.register("hemospice_no_such_module", "serve", "the interactive page")
    with pytest.raises(extras.MissingExtra) as e:
        extras.require(["hemospice_no_such_module", "json", "hemospice_no_such_module"], "hemospice serve")
    assert str(e.value) == ("hemospice serve needs hemospice_no_such_module (the interactive page), which is not "
                            "installed: pip install 'hemospice[serve]'")
    extras.require(["json"], "x")  # installed: nothing


# --- repository maintenance -----------------------------------------------------------------------

def test_help_lists_the_maintenance_commands_apart(capsys):
    with pytest.raises(SystemExit):
        cli.main(["--help"])
    out = capsys.readouterr().out
    users, maintenance = out.split("repository maintenance", 1)
    for name in cli_parser.MAINTENANCE:
        assert not re.search(rf"^ +{name} ", users, re.M) and re.search(rf"^  {name} +\S", maintenance, re.M), name
    for name in ("simulate", "compare", "sweep", "cohort", "scenarios", "summarise"):
        assert re.search(rf"^ +{name}\s", users, re.M), name


def test_the_readme_lists_every_command_in_its_group():
    text = (ROOT / "README.md").read_text().split("## Commands", 1)[1].split("```", 2)[1]
    users, maintenance = text.split("repository maintenance", 1)
    commands = cli_parser.build_parser()._subparsers._group_actions[0].choices
    for name in commands:
        assert re.search(rf"^  {name} ", maintenance if name in cli_parser.MAINTENANCE else users, re.M), name


@pytest.mark.parametrize("argv", [["validate"], ["verify", "--quick"], ["physiology"], ["gallery"], ["netlists"],
                                  ["calibrate", "--write"]])
def test_maintenance_is_refused_from_an_installed_package(argv, tmp_path, monkeypatch, capsys):
    """Installed (no checkout), they would write into site-packages (calibrate --write, netlists) or a docs/
    folder in the current one: refused, exit 2, nothing written."""
    monkeypatch.setattr(resources, "CHECKOUT", None)
    monkeypatch.setattr(resources, "PACKAGE_DIR", ROOT)  # the shipped data are the package's own
    monkeypatch.chdir(tmp_path)
    assert cli.main(argv) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert f"hemospice: error: hemospice {' '.join(argv[:1] + (['--write'] if '--write' in argv else []))} is " \
           "repository maintenance: it rewrites a source checkout's docs/, data/ and netlists/, and this hemospice " \
           "is an installed package without one" in err
    assert list(tmp_path.iterdir()) == []


def test_the_library_names_the_pandas_line_the_same_way(monkeypatch):
    from generator.studies.cohort import CohortResult
    from generator.studies.compare import Sweep

    monkeypatch.setitem(sys.modules, "pandas", None)
    with pytest.raises(extras.MissingExtra, match=r"^Sweep.to_dataframe needs pandas \(DataFrames\), which is not "
                                                  r"installed: pip install 'hemospice\[pandas\]'$"):
        Sweep(("x",), [{"x": 1.0}], 0.0, 1).to_dataframe()
    with pytest.raises(extras.MissingExtra, match=r"^CohortResult.to_dataframe needs pandas"):
        CohortResult(None, [{"x": 1.0}], None, 0.0, "local").to_dataframe()
