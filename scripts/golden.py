#!/usr/bin/env python3
"""Regenerate the golden waveforms (tests/golden/) on purpose, and print what changed.

    .venv/bin/python scripts/golden.py        (make golden)
"""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from generator.model import data
from generator.reports import golden

GOLDEN = Path(__file__).resolve().parent.parent / "tests" / "golden"

def main() -> int:
    ds = data.load()
    for convention in ("paper", "consistent"):
        beat, metrics = golden.capture(ds, convention)
        beat_path, _ = golden.paths(GOLDEN, convention)
        if beat_path.exists():
            rows = golden.compare(*golden.load(GOLDEN, convention), beat, metrics)
            changed = [r for r in rows if r.difference != 0]
            print(f"{convention}: {len(changed)} of {len(rows)} compared quantities changed"
                  + (f", {sum(not r.ok for r in rows)} beyond the regression tolerance:" if changed else ""))
            if changed:
                print(golden.table(changed, only_failures=False))
        else:
            print(f"{convention}: no golden files yet")
        golden.write(GOLDEN, convention, beat, metrics)
        print(f"wrote {beat_path} and its metrics")
    return 0


if __name__ == "__main__":
    sys.exit(main())
