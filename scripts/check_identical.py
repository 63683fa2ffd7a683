#!/usr/bin/env python3
"""Show that the committed netlists and golden files are what this code makes, byte for byte.

    .venv/bin/python scripts/check_identical.py                  # against the checkout's files
    .venv/bin/python scripts/check_identical.py --save /tmp/before   # keep this code's files
    .venv/bin/python scripts/check_identical.py --against /tmp/before

Regenerates, in memory, every committed netlist (``netlists/hemospice_<identity>.cir`` of each
named model, ``variants.NAMED``) and both golden sets (``tests/golden/<convention>_beat.csv`` and
``_metrics.json``: two simulations, as ``make golden`` runs them), compares each with the file of
the same path in the checkout (or under ``--against``) and prints one line a file. Exit 0 when all
are identical, 1 otherwise. A refactoring that is meant to move no number saves the files of the
code before it and compares the code after it against them (docs/architecture.md): the committed
goldens may lag the code within the regression test's tolerances, the netlists may not.
"""

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from generator.model import data, variants  # noqa: E402
from generator.model.model import Model  # noqa: E402
from generator.model.options import Experiment  # noqa: E402
from generator.netlist import assemble  # noqa: E402
from generator.reports import golden  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--save", type=Path, help="also write the fresh files under this folder")
    p.add_argument("--against", type=Path, default=ROOT, help="compare with the files under this folder")
    args = p.parse_args(argv)
    fresh: dict[Path, str] = {}
    for identity in variants.NAMED:
        path = ROOT / "netlists" / f"hemospice_{identity}.cir"
        fresh[path] = assemble.deck(Model.of_identity(identity), Experiment(), path.parent)
    ds = data.load()
    for convention in ("paper", "consistent"):
        beat, metrics = golden.capture(ds, convention)
        beat_path, metrics_path = golden.paths(ROOT / "tests" / "golden", convention)
        fresh[beat_path] = beat
        fresh[metrics_path] = golden.metrics_text(metrics)
    differ = 0
    for path, text in fresh.items():
        rel = path.relative_to(ROOT)
        if args.save:
            (args.save / rel).parent.mkdir(parents=True, exist_ok=True)
            (args.save / rel).write_text(text)
        other = args.against / rel
        same = other.exists() and other.read_text() == text
        differ += not same
        print(f"{'identical' if same else 'DIFFERS  '}  {other}")
    print(f"{len(fresh) - differ} of {len(fresh)} files identical")
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
