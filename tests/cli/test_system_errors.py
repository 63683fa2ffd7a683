"""What the system refuses is not a bug (generator/cli/system_errors.py): a closed standard output stops
quietly (exit 1), a full one and a path the file system refuses are exit 2 with one line; other OSErrors
stay bugs (exit 3)."""

import errno
import os
import subprocess
import sys

import pytest

from conftest import ROOT
from generator import cli
from simulators import require_ngspice

LONG = "a" * 300  # a path component over NAME_MAX (255 bytes)


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    require_ngspice()
    folder = tmp_path_factory.mktemp("sys") / "r"
    assert cli.main(["simulate", "--no-figures", "--results", str(folder)]) == 0
    return folder


def _summarise(results, tmp_path, stdout, *extra):
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TMPDIR": str(tmp_path)}  # a crash log would land here
    return subprocess.run([sys.executable, "-m", "generator", "summarise", "--results", str(results), *extra],
                          stdout=stdout, stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT, timeout=120)


@pytest.mark.simulator
@pytest.mark.parametrize("extra", [(), ("--json",)])
def test_a_closed_standard_output_is_a_quiet_stop(results, tmp_path, extra):
    read, write = os.pipe()
    os.close(read)  # the reader is gone before the first byte (| head -c 10, at its most abrupt)
    try:
        done = _summarise(results, tmp_path, write, *extra)
    finally:
        os.close(write)
    assert (done.returncode, done.stderr) == (cli.Exit.OUTPUT_CLOSED, "")
    assert cli.Exit.OUTPUT_CLOSED == 1
    assert not list(tmp_path.glob("hemospice-crash-*"))


@pytest.mark.simulator
def test_a_full_standard_output_is_exit_2_in_one_line(results, tmp_path):
    with open("/dev/full", "w") as full:
        done = _summarise(results, tmp_path, full)
    assert done.returncode == cli.Exit.BAD_INPUT
    assert done.stderr == "hemospice: error: cannot write to standard output: No space left on device\n"
    assert not list(tmp_path.glob("hemospice-crash-*"))


def test_the_readme_says_what_a_closed_or_full_output_gives():
    section = (ROOT / "README.md").read_text().split("## Exit codes", 1)[1].split("\n## ", 1)[0]
    assert "or standard output was closed by its reader (`| head`): the\ncommand stops quietly; `2`" in section
    assert '"cannot write to standard output: No space' in section


@pytest.mark.parametrize("command", [["generate", "-o", "{long}/x.cir"], ["generate", "--data", "{long}"],
                                     ["elements", "--data", "{long}"]])
def test_a_name_too_long_is_bad_input_naming_the_path(tmp_path, capsys, command):
    long = tmp_path / LONG
    argv = [a.format(long=long) for a in command]
    assert cli.main(argv) == cli.Exit.BAD_INPUT
    err = capsys.readouterr().err
    assert err.startswith(f"hemospice: error: cannot use '{long}") and err.endswith("': File name too long\n")
    assert err.count("\n") == 1


def test_a_results_folder_name_too_long_is_bad_input(tmp_path, capsys):
    long = tmp_path / LONG
    assert cli.main(["compare", str(ROOT / "scenarios" / "aortic_stiffening.toml"), "--results", str(long)]) == 2
    err = capsys.readouterr().err
    assert err == f"hemospice: error: cannot use '{long}': File name too long\n"


@pytest.mark.parametrize("error, code, message", [
    (OSError(errno.EACCES, "Permission denied", "/x/y.cir"), 2, "cannot use '/x/y.cir': Permission denied"),
    (OSError(errno.EROFS, "Read-only file system", "/x"), 2, "cannot use '/x': Read-only file system"),
    (OSError(errno.ENOSPC, "No space left on device"), 2, "cannot write: No space left on device"),
    (OSError(errno.ENOENT, "No such file or directory", "/x"), 3, "internal error"),  # ours to have checked
    (OSError(errno.EBADF, "Bad file descriptor"), 3, "internal error"),
    (OSError(errno.EACCES, "Permission denied"), 3, "internal error"),  # no path, not a full disk: a bug
])
def test_which_oserrors_are_bad_input_and_which_are_bugs(monkeypatch, capsys, error, code, message):
    from generator.cli import parser

    def failing(args):
        raise error

    monkeypatch.setattr(parser, "cmd_elements", failing)
    assert cli.main(["elements"]) == code
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    if code == 3:
        os.unlink(err.rsplit("traceback kept in ", 1)[1].strip())
