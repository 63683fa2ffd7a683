#!/usr/bin/env python3
"""Benchmark (make benchmark): speed and scale, measured; the library does the work
(generator/reports/benchmark.py, whose docstring says what is measured).

    .venv/bin/python scripts/benchmark.py [--repeat 5] [--output docs/benchmark.md] [--only scaling]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from generator.reports import benchmark  # noqa: E402


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--repeat", type=int, default=5, help="runs per timing (median)")
    p.add_argument("--output", type=Path, default=Path("docs/benchmark.md"))
    p.add_argument("--only", choices=["scaling"], help="rewrite only this section of the output (between its markers)")
    args = p.parse_args()
    print(benchmark.main(args.output, args.repeat, args.only))
    return 0


if __name__ == "__main__":
    sys.exit(main())
