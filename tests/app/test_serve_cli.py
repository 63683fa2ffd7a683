"""``hemospice serve``: its arguments, and Panel checked for before any work."""

from __future__ import annotations

import sys

import pytest

from generator import app
from generator.cli import main
from generator.cli.parser import build_parser


def test_it_listens_on_this_computer_only_by_default():
    args = build_parser().parse_args(["serve"])
    assert (args.host, args.port, args.model, args.no_browser) == ("127.0.0.1", 5006, "physiological", False)
    args = build_parser().parse_args(["serve", "--host", "0.0.0.0", "--port", "0", "--model", "paper", "--no-browser"])
    assert (args.host, args.port, args.model, args.no_browser) == ("0.0.0.0", 0, "paper", True)


def test_a_bad_port_is_refused(capsys):
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(["serve", "--port", "70000"])
    assert exit_.value.code == 2
    assert "not a port number: '70000' (0 to 65535; 0: a free port)" in capsys.readouterr().err


def test_without_panel_it_exits_2_naming_the_extra_before_any_work(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "panel", None)  # import panel then raises ImportError
    monkeypatch.setattr(app, "serve", lambda **kw: pytest.fail("served without Panel"))
    assert main(["serve", "--no-browser"]) == 2
    err = capsys.readouterr().err
    assert "hemospice serve needs panel (the interactive page), which is not installed: pip install 'hemospice[serve]'" in err


def test_the_page_is_served_with_the_given_options(monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(app, "serve", lambda **kw: (calls.append(kw), kw["ready"]("http://127.0.0.1:5/")))
    assert main(["serve", "--no-browser", "--port", "5", "--model", "paper"]) == 0
    assert [{k: v for k, v in c.items() if k != "ready"} for c in calls] == [
        {"host": "127.0.0.1", "port": 5, "model_name": "paper", "open_browser": False}]
    assert "the interactive page is at http://127.0.0.1:5/" in capsys.readouterr().out


def test_hs_explore_is_there_without_importing_panel_until_called():
    import subprocess
    import sys
    from pathlib import Path

    code = ("import sys, generator as hs; f = hs.explore; import generator.cli.parser; "
            "print(f.__module__, 'panel' in sys.modules, 'bokeh' in sys.modules)")
    root = Path(__file__).resolve().parents[2]
    out = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                         env={"PYTHONPATH": str(root), "PATH": "/usr/bin:/bin"})
    assert out.stdout.split() == ["generator.app", "False", "False"], out.stderr
