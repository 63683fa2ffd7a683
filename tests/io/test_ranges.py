"""The one representation of a range: open and closed ends, the text every message uses, and the
closed bounds a sampler may reach."""

import math

from generator.io.ranges import Range, closed_range
from generator.model.model import CHANGE_RANGES
from generator.model.options import LIMITS
from generator.model import scenario, variants
from generator.model.tables.circulation import BLOOD_PARAMETERS
from generator.model.tables.overlay import ELASTANCE_PARAMETERS
from conftest import ROOT
import re


def test_ends_open_and_closed():
    r = Range(0.0, 100.0, True, False, "%")
    assert r.contains(0.0) and r.contains(99.9) and not r.contains(100.0) and not r.contains(-1e-12)
    assert r.text() == "≥ 0 and < 100 %"
    assert Range(0.01, 200, unit="cm").text() == "> 0.01 and ≤ 200 cm"
    assert Range(unit="cm").text() == "" and Range().contains(1e300)


def test_closed_bounds_move_an_open_end_inward_by_one_part_in_a_billion():
    lo, hi = Range(2.0, 100.0, False, False).closed()
    assert lo == 2.0 + 2e-9 and hi == 100.0 - 100e-9
    assert Range(None, 5.0).closed() == (-math.inf, 5.0)
    assert closed_range(1, 3).closed() == (1, 3)


def test_every_range_of_the_project_is_a_range():
    ranges = (list(CHANGE_RANGES.values()) + list(LIMITS.values()) + list(BLOOD_PARAMETERS.values())
              + list(ELASTANCE_PARAMETERS.values()) + list(scenario.RANGES.values())
              + [r for v in variants.VARIANTS.values() for r in v.parameters.values()])
    assert ranges and all(isinstance(r, Range) for r in ranges)
    assert CHANGE_RANGES["hz"].text() == "≥ 0.5 and ≤ 3.5 Hz"


# the earlier forms of a range: (low, low inclusive, high, high inclusive, unit), (unit, low, high),
# and an allowed text written by hand ("1 to 64")
OLD_FORMS = re.compile(r"""\(-?[\d.e_]+, (True|False), -?[\d.e_]+, (True|False)|\("[^"]*", -?[\d.e_]+, -?[\d.e_]+\)|"""
                       r"""allowed=f?"(\{[A-Z_]+\}|\d+) to """)


def test_no_range_is_written_in_an_earlier_form():
    hits = [f"{p.relative_to(ROOT)}:{n}" for p in sorted((ROOT / "generator").rglob("*.py"))
            for n, line in enumerate(p.read_text().splitlines(), start=1) if OLD_FORMS.search(line)]
    assert not hits, hits


def test_the_old_forms_are_found():
    for line in ('"hz": (0.5, True, 3.5, True, "Hz"),', '"heart_rate": ("Hz", 0.2, 5.0),',
                 'allowed=f"1 to {MAX_JOBS}")', 'allowed="1 to 64")'):
        assert OLD_FORMS.search(line), line
    assert not OLD_FORMS.search('"hz": Range(0.5, 3.5, True, True, "Hz"),')
