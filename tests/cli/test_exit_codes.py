"""The exit codes: one list (``cli.Exit``), the README's "Exit codes" says the same, and a command
returns them."""

import re

from conftest import ROOT
from generator import cli


def test_the_readme_lists_exactly_the_exit_codes():
    text = (ROOT / "README.md").read_text()
    section = text.split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    listed = set(re.findall(r"`(\d+(?: \+ N)?)`", section))
    expected = {str(int(e)) for e in cli.Exit if e is not cli.Exit.SIGNAL_BASE} | {f"{int(cli.Exit.SIGNAL_BASE)} + N"}
    assert listed == expected


def test_bad_input_and_done(tmp_path, capsys):
    assert cli.main(["generate", "--compartments", "0", "-o", str(tmp_path / "x.cir")]) == cli.Exit.BAD_INPUT == 2
    assert "hemospice: error" in capsys.readouterr().err
    assert cli.main(["generate", "-o", str(tmp_path / "y.cir")]) == cli.Exit.DONE == 0
    assert (tmp_path / "y.cir").exists() and not (tmp_path / "x.cir").exists()


def test_a_bug_is_exit_3_with_the_traceback_kept(monkeypatch, tmp_path, capsys):
    def broken(args):
        raise ZeroDivisionError("boom")

    parser = cli.build_parser()
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    parser._subparsers._group_actions[0].choices["generate"].set_defaults(func=broken)
    assert cli.main(["generate", "-o", str(tmp_path / "z.cir")]) == cli.Exit.BUG == 3
    err = capsys.readouterr().err
    log = re.search(r"traceback kept in (\S+)", err).group(1)
    assert "ZeroDivisionError: boom" in open(log).read()
