"""Finding the simulators for tests: ngspice is required; gnucap may be absent (stated skip)."""

import shutil

import pytest


def require_ngspice() -> str:
    path = shutil.which("ngspice")
    if path is None:
        pytest.fail("ngspice is not installed: run 'make setup' (Debian: apt-get install ngspice libngspice0)")
    return path


def gnucap_or_skip() -> str:
    path = shutil.which("gnucap")
    if path is None:
        pytest.skip("gnucap is not installed (Debian: apt-get install gnucap); .ci/run installs it")
    return path
