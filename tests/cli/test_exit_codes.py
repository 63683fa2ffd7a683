"""The exit codes: one list (``cli.Exit``), the README's "Exit codes" says the same, and a command
returns them."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT
from generator import cli
from simulators import require_ngspice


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


def test_a_bug_is_one_line_and_a_kept_traceback(monkeypatch, capsys):
    def broken(args):
        raise ValueError("something nobody expected")

    from generator.cli import parser

    monkeypatch.setattr(parser, "cmd_elements", broken)  # the parser's command of "elements"
    assert cli.main(["elements"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("hemospice: internal error (a bug, please report it): ValueError: something nobody expected")
    log = err.rsplit("traceback kept in ", 1)[1].strip()
    assert "Traceback" in open(log).read()
    os.unlink(log)


@pytest.mark.simulator
def test_not_steady_exits_4(tmp_path, monkeypatch, capsys):
    from generator.simulation import steady

    require_ngspice()
    monkeypatch.setattr(steady, "PRESSURE_TOL_MMHG", 0.0)  # never steady
    assert cli.main(["simulate", "--no-figures", "--results", str(tmp_path / "r")]) == 4
    assert "the periodic steady state was not reached" in capsys.readouterr().err
    assert json.loads((tmp_path / "r" / "summary.json").read_text())["steady_state"] is False


def _ngspice_runs(marker: str) -> list[str]:
    out = subprocess.run(["ps", "-ww", "-eo", "args"], capture_output=True, text=True).stdout.splitlines()
    return [line for line in out if line.startswith("ngspice") or "/ngspice " in line if marker in line]


@pytest.mark.simulator
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_stops_simulate_cleanly(tmp_path, sig):
    require_ngspice()
    out = tmp_path / "results"
    env = dict(os.environ, TMPDIR=str(tmp_path))  # the run's private folders, where this test can see them
    proc = subprocess.Popen([sys.executable, "-m", "generator", "simulate", "--model", "physiological",
                             "--results", str(out)], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30
    while not _ngspice_runs(str(tmp_path)) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "simulate ended before the test could signal it"
    proc.send_signal(sig)
    code = proc.wait(timeout=30)
    assert code == 128 + sig, proc.stderr.read()
    assert f"stopped by signal {int(sig)}" in proc.stderr.read()
    time.sleep(0.2)
    assert _ngspice_runs(str(tmp_path)) == []  # no ngspice left running
    assert not [p for p in tmp_path.rglob("*") if p.name.startswith(("hemospice-", ".run-"))]
    assert not out.exists() or not any(out.iterdir())


@pytest.mark.simulator
def test_ctrl_c_stops_a_sweep_and_its_workers(tmp_path):
    require_ngspice()
    env = dict(os.environ, TMPDIR=str(tmp_path))
    # 300 points (about 20 s uninterrupted): the sweep must still be running when the signal comes, also
    # on a loaded machine, where seeing the first ngspice run can take a while (30 points once finished first)
    values = ",".join(f"{v / 10:g}" for v in range(0, 900, 3))
    proc = subprocess.Popen([sys.executable, "-m", "generator", "sweep", str(ROOT / "scenarios" / "carotid_stenosis_70.toml"),
                             "--parameter", "stenosis.r_int_carotid.area_reduction_percent", "--values", values, "--jobs", "2",
                             "--results", str(tmp_path / "sweep")], cwd=ROOT, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            # Ctrl-C as a terminal gives it: a runner that started this test in the background
                            # (a shell's '&') passes SIGINT on ignored, and Python then never raises KeyboardInterrupt
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 60
    while not _ngspice_runs(str(tmp_path)) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before the test could interrupt it"
    proc.send_signal(signal.SIGINT)
    assert proc.wait(timeout=60) == 130, proc.stderr.read()
    time.sleep(0.3)
    assert _ngspice_runs(str(tmp_path)) == []  # the workers' ngspice runs are gone too
    assert not (tmp_path / "sweep" / "sweep.csv").exists()  # stopped, not finished


def test_the_first_signal_decides():
    """A second SIGTERM or SIGHUP during the clean-up does not interrupt it (nor change the exit code)."""
    old = {s: signal.getsignal(s) for s in (signal.SIGTERM, signal.SIGHUP)}
    try:
        with pytest.raises(cli.Terminated) as e:
            cli._terminate(signal.SIGHUP, None)
        assert e.value.signum == signal.SIGHUP
        assert signal.getsignal(signal.SIGTERM) == signal.SIG_IGN and signal.getsignal(signal.SIGHUP) == signal.SIG_IGN
    finally:
        for s, h in old.items():
            signal.signal(s, h)
