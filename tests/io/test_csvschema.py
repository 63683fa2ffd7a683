"""The CSV schema engine under bad files: every problem collected with its file, row, column, value and range;
the wording tested."""

import csv

import pytest

from conftest import edit, load_problems, rewrite_column
from generator.errors import InputError
from generator.model import data


ROW1 = "asc_aorta,1,Ascending Aorta,6.60507,5.5,0.163,1.449987,0.4,"


def test_missing_column_suggests_the_renamed_one(data_copy):
    edit(data_copy / "vessels.csv", "thickness_cm", "thickness_mm")
    msg = load_problems(data_copy)
    assert ("vessels.csv, row 0, column 'thickness_cm': missing column 'thickness_cm' (did you mean 'thickness_mm'?): "
            "each vessel's wall thickness in cm (no default: the compliance, formula (3), is 1 / thickness)") in msg


def test_a_renamed_optional_column_is_named(data_copy):
    """area_cm2 may be left out (derived from radius_cm): renamed, it is an unknown column, with the name."""
    edit(data_copy / "vessels.csv", "area_cm2", "area_cm")
    msg = load_problems(data_copy)
    assert "vessels.csv, row 0, column 'area_cm': unknown column 'area_cm' (did you mean 'area_cm2'?)" in msg


def test_non_numeric_value(data_copy):
    edit(data_copy / "vessels.csv", ROW1, "asc_aorta,1,Ascending Aorta,6.60507,five,0.163,1.449987,0.4,")
    msg = load_problems(data_copy)
    assert ("vessels.csv, row 1, column 'length_cm': not a number (value 'five' cm); "
            "allowed: a finite number > 0.01 and ≤ 200 cm") in msg


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_non_finite_value(data_copy, bad):
    edit(data_copy / "vessels.csv", ROW1, f"asc_aorta,1,Ascending Aorta,6.60507,5.5,{bad},1.449987,0.4,")
    msg = load_problems(data_copy)
    assert f"row 1, column 'thickness_cm': not a finite number (value '{bad}' cm)" in msg


def test_empty_and_truncated_files(data_copy):
    (data_copy / "blood.csv").write_text("")
    text = (data_copy / "vessels.csv").read_text()
    (data_copy / "vessels.csv").write_text(text[: text.index("thoracic_aorta,2,") + 30])
    msg = load_problems(data_copy)
    assert "blood.csv: empty file: expected a header line and data rows" in msg
    assert "vessels.csv, row 2: has 3 cells, the header has 12" in msg


def test_wrong_encoding(data_copy):
    (data_copy / "blood.csv").write_bytes("parameter,value,unit,source\ndensity,1050,kg/m3,\xe9t\xe9\n".encode("latin-1"))
    assert "blood.csv: not UTF-8 text (byte 47); save the file as UTF-8" in load_problems(data_copy)


def test_invalid_name_alphabet(data_copy):
    edit(data_copy / "topology.csv", "coeliac,thoracic_aorta,coeliac,", "Coeliac;x,thoracic_aorta,coeliac,")
    msg = load_problems(data_copy)
    assert ("topology.csv, row 16, column 'vessel': not a valid name (value 'Coeliac;x'); "
            "allowed: lower-case letter, then up to 39 of a-z 0-9 _") in msg


def test_nul_bytes_are_refused(data_copy):
    rewrite_column(data_copy / "blocks.csv", "source", ["a\x00b"])
    with pytest.raises(InputError, match=r"blocks.csv: contains NUL bytes: not a text CSV file"):
        data.load(data_copy)


@pytest.mark.parametrize("sep", [";", "\t"])
def test_a_file_separated_by_semicolons_is_one_problem_that_says_so(data_copy, sep):
    """A spreadsheet saved with ';' (or tabs) was 5 'missing column' problems, none naming the separator."""
    path = data_copy / "vessels.csv"
    path.write_text(path.read_text().replace(",", sep))
    msg = load_problems(data_copy)
    assert f"vessels.csv, row 0: the columns are separated by {sep!r}, not by commas: hemospice reads comma-separated" in msg
    assert "vessels.csv, row 0, column 'vessel': missing column" not in msg
