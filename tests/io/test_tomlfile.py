"""Reading a TOML input file: nesting beyond MAX_NESTING is refused before tomllib parses it."""

import pytest

from generator import cli
from generator.errors import InputError
from generator.io import tomlfile


@pytest.mark.parametrize("text,depth,line", [
    ("a = [[1]]", 2, 1),
    ('a = "[[[["', 0, 1),  # brackets in a string are text
    ("a = '''[[[\n[[['''", 0, 1),
    ('a = "\\" [[" ', 0, 1),  # an escaped quote does not end the string
    ("a = {b = [1, {c = [2]}]}", 4, 1),
    ("# [[[[[\n[x]\n[[y]]", 2, 3),  # comments skipped; table headers are their brackets
    ("x = [\n[\n[1]]]", 3, 3),
])
def test_nesting_counts_brackets_outside_strings_and_comments(text, depth, line):
    assert tomlfile.nesting(text) == (depth, line)


def test_nesting_at_the_limit_is_read(tmp_path):
    path = tmp_path / "ok.toml"
    path.write_text("a = " + "[" * tomlfile.MAX_NESTING + "]" * tomlfile.MAX_NESTING + "\n")
    expected: list = []
    for _ in range(tomlfile.MAX_NESTING - 1):
        expected = [expected]
    assert tomlfile.read(path, "scenario")[1] == {"a": expected}


def test_deeper_nesting_is_refused_before_parsing(tmp_path):
    path = tmp_path / "deep.toml"
    path.write_text('name = "x"\nvalue = ' + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(InputError) as exc:
        tomlfile.read(path, "scenario")
    assert str(exc.value).endswith(
        f"{path}, line 2: nested too deeply: arrays and inline tables inside one another (value '5000'); "
        f"allowed: ≥ 1 and ≤ {tomlfile.MAX_NESTING} levels (MAX_NESTING in generator/io/tomlfile.py)")


@pytest.mark.parametrize("command", [["compare"], ["sweep", "--parameter", "x", "--values", "1"], ["cohort"],
                                     ["sensitivity"]])
def test_every_toml_command_exits_2_on_deep_nesting(command, tmp_path, capsys):
    """5 000 nested brackets raised RecursionError in tomllib: exit 3, "internal error"."""
    path = tmp_path / "deep.toml"
    path.write_text('name = "x"\nvalue = ' + "{a = " * 3000 + "1" + "}" * 3000 + "\n")
    assert cli.main([command[0], str(path), *command[1:], "--results", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}, line 2: nested too deeply" in err and "MAX_NESTING in generator/io/tomlfile.py" in err
    assert "internal error" not in err
    assert not (tmp_path / "out").exists()
