"""Numbers as people write them: plain ASCII decimals in every file and argument (``io.numbers``),
and the API's one rule for a number it is given."""

import decimal
import fractions
import numbers as abc_numbers

import numpy as np
import pytest

from conftest import edit, load_problems
from generator import cli
from generator.errors import Problem
from generator.io import csvschema, numbers

# what Python's int() and float() read as a number and a person would not write as one
NOT_DECIMALS = ["1_0", "١٠", "１０", "۱۰", "0x10", "1e", ".", "+-1", "1 0", "½", "²"]


@pytest.mark.parametrize("text", NOT_DECIMALS)
def test_only_ascii_decimals_are_numbers(text):
    with pytest.raises(numbers.NotANumber, match="^not a number$"):
        numbers.decimal_number(text)
    with pytest.raises(numbers.NotANumber, match="^not a number$"):
        numbers.integer_number(text)


@pytest.mark.parametrize("text,value", [("10", 10.0), ("-0.5", -0.5), (".5", 0.5), ("1.", 1.0), ("+2", 2.0),
                                        ("1.5e-3", 1.5e-3), ("1E3", 1000.0), ("007", 7.0)])
def test_ascii_decimals_are_read(text, value):
    assert numbers.decimal_number(text) == value


@pytest.mark.parametrize("text", ["inf", "-Infinity", "nan", "NaN", "1e999"])
def test_non_finite_decimals_are_refused_as_such(text):
    with pytest.raises(numbers.NotANumber, match="^not a finite number$"):
        numbers.decimal_number(text)


@pytest.mark.parametrize("cell", ["1_0", "١٠", "１０"])
def test_number_cells_accept_no_underscores_or_other_digits(tmp_path, cell):
    """Python's float() reads '1_0' as 10 and '١٠', '１０' as 10: a cell was read so before."""
    f = tmp_path / "t.csv"
    f.write_text(f"name,length_cm,row\nx,{cell},{cell}\n", encoding="utf-8")
    problems: list[Problem] = []
    cols = [csvschema.Column("name", "str"), csvschema.Column("length_cm", unit="cm", minimum=0.01, maximum=200),
            csvschema.Column("row", "int")]
    table = csvschema.read_table(f, cols, problems)
    assert table.rows[0]["length_cm"] is None and table.rows[0]["row"] is None
    assert [str(p) for p in problems] == [
        f"{f}, row 1, column 'length_cm': not a number (value '{cell}' cm); allowed: a finite number > 0.01 and ≤ 200 cm",
        f"{f}, row 1, column 'row': not a number (value '{cell}'); allowed: an integer"]


def test_a_data_file_with_an_underscored_number_is_refused(data_copy):
    edit(data_copy / "model.csv", "heart_rate,1.219,Hz", "heart_rate,1_2,Hz")
    assert "model.csv, row 1, column 'value': not a number (value '1_2')" in load_problems(data_copy)


@pytest.mark.parametrize("argv,message", [
    (["generate", "--compartments", "1_0"], "argument --compartments: expected a whole number in ASCII digits, got '1_0'"),
    (["generate", "--beats", "١٠"], "argument --beats: expected a whole number in ASCII digits, got '١٠'"),
    (["simulate", "--steps-per-beat", "５００"], "argument --steps-per-beat: expected a whole number in ASCII digits"),
    (["simulate", "--timeout", "1_0"], "argument --timeout: expected an ASCII decimal number (12, -0.5, 1.5e-3), got '1_0'"),
    (["simulate", "--timeout", "inf"], "argument --timeout: must be a positive finite number, got 'inf'"),
    (["simulate", "--compartments-for", "r_femoral=٣"], "N must be a whole number in ASCII digits in 'r_femoral=٣'"),
    (["cohort", "c.toml", "--jobs", "１"], "argument --jobs: expected a whole number in ASCII digits, got '１'"),
    (["sweep", "s.toml", "--parameter", "heart_rate_hz", "--values", "1,2_0"],
     "argument --values: expected comma-separated numbers (an ASCII decimal number (12, -0.5, 1.5e-3) each): "
     "'2_0' is not a number"),
])
def test_arguments_are_ascii_decimals(capsys, argv, message):
    with pytest.raises(SystemExit) as e:
        cli.main(argv)
    assert e.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("value,expected", [
    (2, 2.0), (2.5, 2.5), (fractions.Fraction(3, 2), 1.5), (decimal.Decimal("0.8"), 0.8), (np.float64(0.8), 0.8),
    (np.float32(0.5), 0.5), (np.int64(3), 3.0), (np.array(0.8), 0.8), (np.array(3, dtype=np.int8), 3.0)])
def test_real_numbers_of_python_and_numpy_are_numbers(value, expected):
    x = numbers.real_number(value)
    assert type(x) is float and x == expected


@pytest.mark.parametrize("value,reason", [
    (True, "not a real number (a bool)"), (np.bool_(False), "not a real number (a bool)"),
    ("20", "not a real number (a str)"), (None, "not a real number (None)"), (1j, "not a real number (a complex)"),
    ([0.8], "not a real number (a list)"), ({"x": 1}, "not a real number (a dict)"),
    (np.array([0.8]), "not a real number (an array of shape (1,), dtype float64)"),
    (np.array(True), "not a real number (an array of shape (), dtype bool)"),
    (float("nan"), "not a finite number"), (float("inf"), "not a finite number"), (10 ** 400, "not a finite number"),
    (fractions.Fraction(10 ** 400), "not a finite number"), (decimal.Decimal("sNaN"), "not a finite number"),
    (decimal.Decimal("1e999"), "not a finite number")])
def test_other_values_are_refused_with_the_reason(value, reason):
    with pytest.raises(numbers.NotANumber) as e:
        numbers.real_number(value)
    assert e.value.reason == reason


@pytest.mark.parametrize("option", ["--steps-per-beat", "--beats", "--compartments", "--timeout"])
@pytest.mark.parametrize("text", [" 100", "100 ", "\t5", " 5 "])
def test_blanks_around_a_number_argument_are_refused(tmp_path, capsys, option, text):
    command = "simulate" if option == "--timeout" else "generate"
    out = str(tmp_path / "unused")  # nothing is written there: argparse refuses first
    with pytest.raises(SystemExit) as e:
        cli.main([command, f"{option}={text}", "-o" if command == "generate" else "--results", out])
    assert e.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {option}: expected " in err and f"got {text!r}" in err


def test_blanks_around_a_compartments_for_count_are_refused(tmp_path, capsys):
    with pytest.raises(SystemExit):
        cli.main(["generate", "--compartments-for", "r_femoral= 2", "-o", str(tmp_path / "unused")])
    assert "N must be a whole number in ASCII digits in 'r_femoral= 2'" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--steps-per-beat", "-0"], "option --steps-per-beat: steps_per_beat out of range (value '-0')"),
    (["--beats", "+00"], "option --beats: beats out of range (value '+00')"),
    (["--compartments", "-0"], "option --compartments: compartment count out of range (value '-0')"),
    (["--compartments-for", "r_femoral=+0"], "option --compartments-for r_femoral: compartment count out of range "
                                             "(value '+0')")])
def test_an_argument_out_of_range_is_shown_as_written(tmp_path, capsys, argv, message):
    assert cli.main(["generate", *argv, "-o", str(tmp_path / "x.cir")]) == 2
    assert message in capsys.readouterr().err


def test_a_written_int_is_an_int_everywhere_but_in_a_message():
    import pickle

    n = numbers.WrittenInt("+007")
    assert n == 7 and str(n) == "7" and f"{n}" == "7" and f"{n:03d}" == "007" and repr(n) == "7"
    assert numbers.shown(n) == "+007" and type(numbers.whole_number(n)) is int
    assert pickle.loads(pickle.dumps(n)).written == "+007"


@pytest.mark.parametrize("old, new, message", [
    ("initial_flow,100,", "initial_flow,1e-320,",
     "model.csv, row 3, column 'value': 'initial_flow' out of range (value '1e-320' ml/s)"),
    ("initial_flow,100,", "initial_flow,0.50000000000000000001,",
     "'initial_flow' out of range (value '0.50000000000000000001' ml/s)")])
def test_a_cell_out_of_range_is_shown_as_written(data_copy, old, new, message):
    edit(data_copy / "model.csv", old, new)
    assert message in load_problems(data_copy)


class _RaisingFloat(float):
    def __float__(self):
        raise RuntimeError("boom")


class _RaisingInt(int):
    def __float__(self):
        raise ValueError("no")

    def __int__(self):
        raise ValueError("no")


class _Registered:
    def __init__(self, raised=None, returned=None):
        self.raised, self.returned = raised, returned

    def __float__(self):
        if self.raised is not None:
            raise self.raised
        return self.returned

    __int__ = __float__


class _RaisingDecimal(decimal.Decimal):
    def __float__(self):
        raise MemoryError()


abc_numbers.Real.register(_Registered)
abc_numbers.Integral.register(_Registered)


@pytest.mark.parametrize("value,reason", [
    (_RaisingFloat(1.0), "not a real number (its float() raised RuntimeError)"),
    (_Registered(KeyError("k")), "not a real number (its float() raised KeyError)"),
    (_Registered(RecursionError()), "not a real number (its float() raised RecursionError)"),
    (_RaisingDecimal("1"), "not a real number (its float() raised MemoryError)"),
    (_RaisingInt(1), "not a real number (its float() raised ValueError)"),
    (_Registered(returned="12"), "not a real number (its float() raised TypeError)"),
    (np.timedelta64(1, "s"), "not a real number (a timedelta64)")])
def test_a_value_whose_conversion_raises_is_not_a_real_number(value, reason):
    with pytest.raises(numbers.NotANumber) as e:
        numbers.real_number(value)
    assert e.value.reason == reason


@pytest.mark.parametrize("value,reason", [
    (_RaisingInt(1), "not a whole number (its int() raised ValueError)"),
    (_Registered(KeyError("k")), "not a whole number (its int() raised KeyError)"),
    (_Registered(returned="12"), "not a whole number (its int() raised TypeError)"),
    (np.timedelta64(3, "s"), "not a whole number (a timedelta64)")])
def test_a_count_whose_conversion_raises_is_not_a_whole_number(value, reason):
    with pytest.raises(numbers.NotANumber) as e:
        numbers.whole_number(value)
    assert e.value.reason == reason


def test_a_value_is_shown_as_given_and_never_at_length():
    assert numbers.shown("20") == "20" and numbers.shown(2.0) == "2.0" and numbers.shown(fractions.Fraction(1, 3)) == "1/3"
    assert numbers.shown(10 ** 5000) == "a whole number of 16610 bits"  # str() of it raises
    deep: list = []
    for _ in range(10_000):
        deep = [deep]
    assert len(numbers.shown(deep)) <= 60 and len(numbers.shown(list(range(10 ** 5)))) <= 60


def test_a_toml_integer_of_more_digits_than_python_converts_is_our_error(tmp_path):
    """tomllib raised a raw ValueError (Python's 4300-digit limit of int()): an internal error, exit 3."""
    from generator.errors import InputError
    from generator.io import tomlfile

    f = tmp_path / "s.toml"
    f.write_text('name = "x"\n[heart_rate]\nhz = ' + "1" * 5000 + "\n")
    with pytest.raises(InputError, match="not a number as people write them: an integer of more than 4300 digits"):
        tomlfile.read(f, "scenario")
    f.write_text('name = "x"\n[heart_rate]\nhz = ' + "1" * 4000 + "\n")  # converted: refused as a value
    from generator.model import data, scenario
    with pytest.raises(InputError, match=r"'hz' not a finite number \(value '1111"):
        scenario.load(f, data.load())


@pytest.mark.parametrize("cell", ["1_0", "١٠", "１０", " 10", "ten"])
def test_a_waveform_csv_holds_ascii_decimals_only(cell):
    """Waveforms.from_csv read '1_0' and the other digits as 10, and raised a raw ValueError on a word."""
    from generator.errors import SimulationError
    from generator.results.waveforms import Waveforms

    good = "time_s,asc_aorta\n0,80\n0.5,120\n1,80\n"
    assert Waveforms.from_csv(good).series["asc_aorta"].tolist() == [80.0, 120.0, 80.0]
    with pytest.raises(SimulationError, match="the waveform CSV holds a cell that is not an ASCII decimal number"):
        Waveforms.from_csv(good.replace("120", cell))


def test_what_a_value_is_reads_as_english():
    assert [numbers.kind_of(v) for v in (1, "x", [1], None, ..., {1: 2})] == [
        "an int", "a str", "a list", "None", "an ellipsis", "a dict"]
