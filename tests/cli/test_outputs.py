"""Outputs never over inputs (generator/io/outputs.py): no command writes over a file the model reads,
the repository's own files, a file it did not write or a folder that is not a results folder, unless
given --overwrite; sweep and compare find an unwritable folder before they run anything."""

import os
import shutil

import pytest

from conftest import ROOT
from generator import cli, resources
from generator.errors import HemospiceError
from generator.io import outputs

ASK = "give another path, or --overwrite to write over it all the same"


def _refused(capsys, argv, path, why):
    assert cli.main([str(a) for a in argv]) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert f"hemospice: error: refusing to write {path}: {why}" in err and ASK in err, err


def test_generate_never_writes_over_the_models_own_input(data_copy, tmp_path, capsys):
    vessels = data_copy / "vessels.csv"
    before = vessels.read_bytes()
    _refused(capsys, ["generate", "--data", data_copy, "-o", vessels], vessels,
             f"it is an input of this run ({vessels})")
    (tmp_path / "linked.csv").symlink_to(vessels)  # another name for the same file
    os.link(data_copy / "blocks.csv", tmp_path / "hard.cir")  # and a hard link
    _refused(capsys, ["generate", "--data", data_copy, "-o", tmp_path / "linked.csv"], tmp_path / "linked.csv",
             "it is an input of this run")
    _refused(capsys, ["elements", "--data", data_copy, "-o", tmp_path / "hard.cir"], tmp_path / "hard.cir",
             f"it is an input of this run ({data_copy / 'blocks.csv'})")
    state = next((data_copy / "periodic_state").iterdir())  # the files of the stored states are read too
    _refused(capsys, ["generate", "--data", data_copy, "-o", state], state, "it is an input of this run")
    assert vessels.read_bytes() == before
    # asked in so many words
    assert cli.main(["generate", "--data", str(data_copy), "--overwrite", "-o", str(vessels)]) == 0
    assert vessels.read_text().startswith(outputs.NETLIST_MARK)


@pytest.mark.skipif(resources.CHECKOUT is None, reason="the checkout's own files")
def test_no_command_writes_over_the_repositorys_own_files(capsys):
    deck = ROOT / "tests" / "expected" / "two_vessels.cir"  # a netlist hemospice wrote, but a test's input
    toml = ROOT / "scenarios" / "carotid_stenosis_70.toml"
    init = ROOT / "generator" / "__init__.py"
    vessels = resources.DATA_DIR / "vessels.csv"
    kept = {p: p.read_bytes() for p in (deck, toml, init, vessels)}
    try:
        _refused(capsys, ["generate", "-o", deck], deck, "it is one of hemospice's own files (tests/)")
        _refused(capsys, ["elements", "-o", toml], toml, "it is one of hemospice's own files (scenarios/)")
        _refused(capsys, ["generate", "-o", init], init, "it is one of hemospice's own files (generator/)")
        _refused(capsys, ["generate", "-o", vessels], vessels, "it is an input of this run")  # the default --data
    finally:  # a failure must not leave the checkout broken
        changed = [p for p, b in kept.items() if p.read_bytes() != b]
        for p in changed:
            p.write_bytes(kept[p])
    assert not changed
    assert outputs.repository_part(ROOT / "netlists" / "hemospice_paper.cir") is None  # make netlists writes it
    assert outputs.repository_part(ROOT / "docs" / "validation.md") is None  # make validation writes it


def test_an_existing_file_hemospice_did_not_write_is_kept(tmp_path, capsys):
    notes = tmp_path / "notes.txt"
    notes.write_text("my notes\n")
    _refused(capsys, ["generate", "-o", notes], notes,
             "it exists and is not a netlist hemospice wrote (its first line does not start with '* hemospice')")
    _refused(capsys, ["elements", "-o", notes], notes, "it exists and is not an element table hemospice wrote")
    # the reports: refused before anything runs (no simulator is allowed in this test)
    _refused(capsys, ["validate", "--no-figures", "-o", notes], notes,
             "it exists and is not a validation report hemospice wrote")
    _refused(capsys, ["verify", "--quick", "-o", notes], notes, "it exists and is not a verification report")
    _refused(capsys, ["gallery", "-o", notes], notes, "it exists and is not a gallery report")
    _refused(capsys, ["physiology", "--no-figures", "-o", notes], notes, "it exists and is not a physiology report")
    (tmp_path / "n").mkdir()
    (tmp_path / "n" / "hemospice_paper.cir").write_text("mine\n")
    _refused(capsys, ["netlists", "--output-dir", tmp_path / "n"], tmp_path / "n" / "hemospice_paper.cir",
             "it exists and is not a netlist")
    assert notes.read_text() == "my notes\n"
    # its own kind of output is written again
    deck = tmp_path / "deck.cir"
    assert cli.main(["generate", "-o", str(deck)]) == 0 and cli.main(["generate", "-o", str(deck)]) == 0
    table = tmp_path / "elements.csv"
    assert cli.main(["elements", "-o", str(table)]) == 0 and cli.main(["elements", "-o", str(table)]) == 0


def _refused_folder(capsys, argv, folder, why):
    assert cli.main([str(a) for a in argv]) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert f"hemospice: error: refusing to write into {folder}: {why}" in err and ASK in err, err


def test_results_never_go_into_a_folder_that_is_not_a_results_folder(tmp_path, data_copy, capsys):
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "thesis.tex").write_text("x")
    (mine / "summary.json").write_text("{}")  # a name hemospice writes, in a folder that is not its
    scenario = ROOT / "scenarios" / "carotid_stenosis_70.toml"
    for argv in (["simulate"], ["compare", scenario], ["sweep", scenario, "--parameter",
                 "stenosis.r_int_carotid.area_reduction_percent", "--values", "10", "--jobs", "1"]):
        _refused_folder(capsys, argv + ["--results", mine], mine,
                        "it is not empty and not a hemospice results folder (it holds thesis.tex)")
    _refused_folder(capsys, ["simulate", "--data", data_copy, "--results", data_copy], data_copy,
                    f"it holds an input of this run ({data_copy / 'blocks.csv'}")
    own = tmp_path / "scenarios"
    own.mkdir()
    shutil.copy(scenario, own / "s.toml")
    _refused_folder(capsys, ["compare", own / "s.toml", "--results", own], own,
                    f"it holds an input of this run ({own / 's.toml'})")
    cohort = tmp_path / "c.toml"
    cohort.write_text('name = "c"\nmodel = "paper"\nsubjects = 2\nseed = 1\n[[parameter]]\npath = "heart_rate_hz"\n'
                      'distribution = "uniform"\nlow = 1.0\nhigh = 1.2\nsource = "a test"\n')
    _refused_folder(capsys, ["cohort", cohort, "--results", tmp_path], tmp_path,
                    f"it holds an input of this run ({cohort})")
    for overwrite in ([], ["--overwrite"]):
        assert cli.main(["simulate", "--results", str(cohort)] + overwrite) == cli.Exit.BAD_INPUT
        assert f"cannot write to the results folder {cohort}: it exists and is not a folder" in capsys.readouterr().err
    assert sorted(p.name for p in mine.iterdir()) == ["summary.json", "thesis.tex"]


def test_what_counts_as_a_results_folder(tmp_path):
    names = {"summary.json", "compare"}
    outputs.check_folder(tmp_path / "new", names)  # not there: made
    (tmp_path / "empty").mkdir()
    outputs.check_folder(tmp_path / "empty", names)
    ours = tmp_path / "ours"
    (ours / "compare").mkdir(parents=True)
    (ours / "summary.json").write_text("{}")
    (ours / ".run-abc").mkdir()
    outputs.check_folder(ours, names)  # only names hemospice writes
    (ours / "notes.txt").write_text("x")
    with pytest.raises(HemospiceError, match="not a hemospice results folder"):
        outputs.check_folder(ours, names)
    (ours / ".lock").write_text("")  # published into before: the user's file beside it is never touched
    outputs.check_folder(ours, names)
    outputs.check_folder(tmp_path / "empty", names, overwrite=True)


@pytest.mark.parametrize("command", ["sweep", "compare", "simulate"])
def test_an_unwritable_results_folder_is_found_before_anything_runs(tmp_path, capsys, command):
    """A path under a regular file cannot be made, as root too (chmod does not stop root)."""
    (tmp_path / "file").write_text("x")
    out = tmp_path / "file" / "results"
    scenario = ROOT / "scenarios" / "carotid_stenosis_70.toml"
    argv = {"sweep": ["sweep", scenario, "--parameter", "stenosis.r_int_carotid.area_reduction_percent", "--values", "10,50",
                      "--jobs", "1"],
            "compare": ["compare", scenario], "simulate": ["simulate"]}[command]
    # no simulator may start in this test (conftest): the check must come before the first point
    assert cli.main([str(a) for a in argv] + ["--results", str(out)]) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert f"hemospice: error: cannot write to the results folder {out}: Not a directory (checked before anything ran)" \
        in err, err


def test_the_writability_probe_leaves_nothing(tmp_path):
    outputs.check_writable(tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []


def test_an_installed_packages_own_files_are_protected(monkeypatch, tmp_path):
    monkeypatch.setattr(resources, "CHECKOUT", None)  # as after pip install: the package folder is its own
    assert outputs.repository_part(resources.PACKAGE_DIR / "__init__.py") == "the installed package"
    assert outputs.repository_part(tmp_path / "deck.cir") is None
    with pytest.raises(HemospiceError, match=r"it is one of hemospice's own files \(the installed package\)"):
        outputs.check_file(resources.PACKAGE_DIR / "__init__.py", outputs.NETLIST_MARK, "a netlist")


PATTERN = "would become an input of every later run on the data folder (--overwrite does not lift this); give another path"


@pytest.mark.parametrize("overwrite", [[], ["--overwrite"]])
def test_nothing_is_written_into_a_folder_the_model_reads_by_pattern(data_copy, tmp_path, capsys, overwrite):
    """generate -o D/periodic_state/x.csv and simulate --results D/periodic_state exited 0; every command on D
    then exited 2 (every *.csv there is read as a stored state). An overlay's CSV replaces a data file."""
    for f in (data_copy / "periodic_state").iterdir():
        f.unlink()  # an empty state folder: no input in it for rule 1 to find
    states, over = data_copy / "periodic_state", data_copy / "physiological"
    shutil.rmtree(over / "periodic_state")  # an overlay without states of its own: a results set would make them
    cases = [
        (["generate", "-o", states / "x.csv"], states / "x.csv",
         f"{states} is the data folder's periodic_state/ (every *.csv in it is read as a stored periodic state); "
         "a file written there (*.csv)"),
        (["simulate", "--no-figures", "--results", states], f"into {states}", f"{states} is the data folder's "
         "periodic_state/"),
        (["elements", "-o", over / "vessels.csv"], over / "vessels.csv",
         f"{over} is the physiological model's overlay (a CSV file there named as a data file replaces the data "
         "folder's)"),
        (["simulate", "--no-figures", "--results", over / "periodic_state"], f"into {over / 'periodic_state'}",
         f"{over / 'periodic_state'} is the physiological model's periodic_state/ (read in place of the data "
         "folder's once it exists"),
    ]
    for argv, path, why in cases:
        assert cli.main([str(a) for a in [*argv, "--data", data_copy, *overwrite]]) == cli.Exit.BAD_INPUT
        err = capsys.readouterr().err
        assert f"hemospice: error: refusing to write {path}: {why}" in err and PATTERN in err, err
    assert list(states.iterdir()) == [] and not (over / "vessels.csv").exists() and not (over / "periodic_state").exists()
    # a name not read there is written; and the data folder still loads
    assert cli.main(["generate", "--data", str(data_copy), "-o", str(states / "x.cir")]) == 0
    assert cli.main(["generate", "--data", str(data_copy), "-o", str(tmp_path / "y.cir")]) == 0
