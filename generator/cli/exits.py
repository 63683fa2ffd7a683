"""The exit codes of every command (README, "Exit codes"; a test checks that both agree)."""

from __future__ import annotations

import enum


class Exit(enum.IntEnum):
    """The exit codes of every command (README, "Exit codes")."""

    DONE = 0
    CHECK_FAILED = 1  # compare/gallery --check with an unmet direction, failed sweep points or cohort subjects
    OUTPUT_CLOSED = 1  # standard output closed by its reader (| head): a quiet stop (cli/system_errors.py)
    BAD_INPUT = 2  # bad input or a simulator failure: one message naming file, row, column, value, range
    BUG = 3  # an internal error: one line, and the path of the kept traceback
    NOT_STEADY = 4  # simulate (or some cohort subjects) did not reach the periodic steady state
    IMPLAUSIBLE = 5  # simulate or compare: the result is no circulation (generator/simulation/plausibility.py)
    SIGNAL_BASE = 128  # 128 + N: stopped by signal N (SIGTERM, SIGHUP)
    INTERRUPTED = 130  # Ctrl-C
