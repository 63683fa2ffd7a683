"""Packaging hook: the shipped data go into the wheel as package data.

The repository keeps the user's top level (``data/``, ``scenarios/``, ``cohorts/``, ``models/diodes.lib``);
an installed package has no repository around it, so ``build_py`` copies those files into
``generator/_resources/`` of the build, where ``generator.resources`` finds them. Everything
else about the package is in pyproject.toml.
"""

import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
SHIPPED = {"data": ("*.csv",), "data/physiological": ("*.csv",), "data/periodic_state": ("*.csv",),
           "data/physiological/periodic_state": ("*.csv",), "data/cohorts": ("*.csv",),
           "data/trees/adan56": ("*.csv", "*.md"), "data/trees/adan56/physiological": ("*.csv",), "scenarios": ("*.toml", "*.csv"),
           "cohorts": ("*.toml",), "models": ("diodes.lib",)}


class BuildWithResources(build_py):
    def run(self):
        super().run()
        target = Path(self.build_lib) / "generator" / "_resources"
        for folder, patterns in SHIPPED.items():
            for src in sorted(f for pattern in patterns for f in (ROOT / folder).glob(pattern)):
                dst = target / folder / src.name
                dst.parent.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(src, dst)


setup(cmdclass={"build_py": BuildWithResources})
