"""``hemospice serve``: the interactive page (``generator.app``), its arguments and its command."""

from __future__ import annotations

import argparse

from generator.app import DEFAULT_HOST, DEFAULT_PORT
from generator.app.settings import MODELS
from generator.cli.exits import Exit
from generator.errors import InputError, Problem


def port_number(text: str) -> int:
    try:
        port = int(text, 10)
    except ValueError:
        port = -1
    if not 0 <= port <= 65535:
        raise argparse.ArgumentTypeError(f"not a port number: {text!r} (0 to 65535; 0: a free port)")
    return port


def add_serve_command(sub) -> None:
    p = sub.add_parser("serve", help="an interactive page in the browser: change the model, see its beats "
                                     "(needs pip install 'hemospice[serve]')")
    p.add_argument("--host", default=DEFAULT_HOST,
                   help="address to listen on (default: %(default)s, this computer only)")
    p.add_argument("--port", type=port_number, default=DEFAULT_PORT, help="port (default: %(default)s; 0: a free one)")
    p.add_argument("--model", default=MODELS[0], choices=MODELS, help="the model the page starts with "
                                                                        "(default: %(default)s)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.set_defaults(func=cmd_serve)


def cmd_serve(args: argparse.Namespace) -> int:
    from generator import app

    app.require_panel("hemospice serve")  # cli.main checked it too (cli/extras.py): exit 2, the pip line
    if not args.host.strip():
        raise InputError([Problem("option --host", "an empty address", allowed="an address such as 127.0.0.1")])

    def ready(address: str) -> None:
        print(f"hemospice: the interactive page is at {address} (Ctrl-C stops it)", flush=True)

    app.serve(host=args.host, port=args.port, model_name=args.model, open_browser=not args.no_browser, ready=ready)
    return Exit.DONE
