"""Command line: ``python -m generator <command>`` (also installed as ``hemospice``).

Every command exits with one of ``Exit`` (the one list of exit codes; the README's "Exit codes"
says the same, and a test checks that they agree): 0 done, 2 on bad input (a HemospiceError) with
the message on stderr and nothing half-written.
"""

from __future__ import annotations

import os
import sys

from generator.cli.commands import default_netlist_path, netlist_text  # noqa: F401 (used by tests and scripts)
from generator.cli import extras
from generator.cli.arguments import check_fixed_model
from generator.cli.exits import Exit
from generator.cli.parser import build_parser
from generator.cli.system_errors import GuardedStdout, StdoutFailed, path_message, silence, stdout_message
from generator.errors import HemospiceError


class Terminated(BaseException):
    """SIGTERM or SIGHUP: unwinds like Ctrl-C, so every clean-up runs (ngspice killed, staging removed)."""

    def __init__(self, signum: int):
        super().__init__(signum)
        self.signum = signum


def _terminate(signum, frame):
    import signal

    for s in (signal.SIGTERM, signal.SIGHUP):  # the first signal decides; later ones do not interrupt the clean-up
        signal.signal(s, signal.SIG_IGN)
    raise Terminated(signum)


def main(argv: list[str] | None = None) -> int:
    """Run one command; its exit code is one of ``Exit``."""
    import signal

    args = build_parser().parse_args(argv)
    if getattr(args, "resolve_results", None):  # summarise RESULTS or --results RESULTS
        args.resolve_results(args)
    old = {s: signal.signal(s, _terminate) for s in (signal.SIGTERM, signal.SIGHUP)}
    stdout, sys.stdout = sys.stdout, GuardedStdout(sys.stdout)
    try:
        check_fixed_model(args)  # --model where a file fixes the model
        extras.check(args)  # an optional extra the command needs: exit 2 before any work
        code = args.func(args)
        sys.stdout.flush()  # a full or closed standard output is found here, not in Python's last flush
        return code
    except StdoutFailed as exc:  # closed by its reader (| head): a quiet stop; full (> /dev/full): exit 2
        silence(stdout)
        message = stdout_message(exc.error)
        if message is None:
            return Exit.OUTPUT_CLOSED
        print(f"hemospice: error: {message}", file=sys.stderr)
        return Exit.BAD_INPUT
    except OSError as exc:  # the system refuses a path the user gave (system_errors.py); else a bug
        message = path_message(exc)
        if message is None:
            return _bug(exc)
        print(f"hemospice: error: {message}", file=sys.stderr)
        return Exit.BAD_INPUT
    except HemospiceError as exc:
        print(f"hemospice: error: {exc}", file=sys.stderr)
        return Exit.BAD_INPUT
    except KeyboardInterrupt:
        print("hemospice: interrupted; earlier results are unchanged", file=sys.stderr)
        return Exit.INTERRUPTED
    except Terminated as exc:
        print(f"hemospice: stopped by signal {exc.signum}; earlier results are unchanged", file=sys.stderr)
        return Exit.SIGNAL_BASE + exc.signum
    except Exception as exc:  # anything else is a bug: one line, and the traceback kept
        return _bug(exc)
    finally:
        sys.stdout = stdout
        for s, handler in old.items():
            signal.signal(s, handler)


def _bug(exc: BaseException) -> int:
    """One line naming the bug, and its traceback kept in a file."""
    import tempfile
    import traceback

    fd, log = tempfile.mkstemp(prefix="hemospice-crash-", suffix=".log")
    with os.fdopen(fd, "w") as fh:
        fh.write(" ".join(sys.argv) + "\n" + traceback.format_exc())
    print(f"hemospice: internal error (a bug, please report it): {type(exc).__name__}: {exc}; "
          f"traceback kept in {log}", file=sys.stderr)
    return Exit.BUG

