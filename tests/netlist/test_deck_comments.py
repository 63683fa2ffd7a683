"""A deck's comment lines are read by a person (issue 22): what the line is, its units and its source, within
the variant's ``deck_comment_limit`` (the physiological model's ran up to 2 391 characters of how a value was
looked up); a long source note becomes its citation and the data file and row that hold it in full."""

import pytest

import generator as hs
from conftest import ROOT
from generator.model import variants
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.blocks import base

LIMIT = 150  # characters, "* " included


def long_comments(text: str, limit: int) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("*") and len(line) > limit]


def test_the_physiological_limit_is_150_characters():
    assert variants.PHYSIOLOGICAL.deck_comment_limit == LIMIT


def test_the_committed_physiological_deck_has_readable_comments():
    text = (ROOT / "netlists" / "hemospice_physiological.cir").read_text()
    assert not long_comments(text, LIMIT), long_comments(text, LIMIT)[0][:200]
    assert "* source: paper Table 1 row 1; in full: vessels.csv, physiological/geometry.csv, " \
           "physiological/wave_speeds.csv, topology.csv, row asc_aorta" in text.splitlines()
    assert "* source: in full in physiological/elastance.csv, rows of chamber left" in text.splitlines()


def test_a_generated_physiological_deck_with_changes_has_readable_comments(tmp_path):
    model = (hs.Model.physiological().with_stenosis("r_int_carotid", 70).with_valve_stenosis("aortic", 2.0)
             .with_heart_rate(1.5))
    text = assemble.deck(model, Experiment(), tmp_path)
    assert not long_comments(text, LIMIT), long_comments(text, LIMIT)[0][:200]


def test_the_paper_decks_keep_their_source_notes_as_committed():
    """The paper decks are committed byte for byte (scripts/check_identical.py): their variant has no limit,
    and their only lines over 150 characters are the data's source notes."""
    assert variants.PAPER.deck_comment_limit is None
    for name in ("hemospice_paper.cir", "hemospice_consistent.cir"):
        long = long_comments((ROOT / "netlists" / name).read_text(), LIMIT)
        assert long and all(line.startswith(("* source: ", "* beat source: ")) for line in long), name
        assert max(map(len, long)) == 299


class _Variant:
    def __init__(self, limit):
        self.deck_comment_limit = limit


class _Ctx:
    def __init__(self, limit, dataset):
        self.model = type("M", (), {"variant": _Variant(limit)})()
        self.data = dataset


@pytest.mark.parametrize("note, expected", [
    ("paper Table 1 row 3", "source: paper Table 1 row 3"),
    ("paper Table 1 row 3; " + "x" * 200, "source: paper Table 1 row 3; in full: physiological/beds.csv, row b"),
    ("reference flow 2 ml/s (2 %; of it): " + "y" * 200,
     "source: reference flow 2 ml/s (2 %; of it); in full: physiological/beds.csv, row b"),
    ("Ees: " + "z" * 200, "source: in full in physiological/beds.csv, row b"),
])
def test_a_long_source_note_becomes_its_citation_and_where_it_is(note, expected):
    ctx = _Ctx(100, hs.Model.physiological().data)
    assert base.source_line(ctx, note, ("beds",), "b") == expected
    assert base.source_line(_Ctx(None, ctx.data), note, ("beds",), "b") == f"source: {note}"  # no limit: as written
