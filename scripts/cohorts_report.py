#!/usr/bin/env python3
"""make cohorts: docs/cohorts.md (the library does the work: generator/reports/cohort_report.py)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from generator.reports import cohort_report  # noqa: E402

if __name__ == "__main__":
    print(cohort_report.main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("docs/cohorts.md")))
