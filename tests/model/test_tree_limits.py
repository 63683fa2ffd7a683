"""The size of a tree is bounded before any work: vessel rows (MAX_VESSELS), the depth (MAX_DEPTH),
every CSV's rows (MAX_ROWS), the compartments of the whole tree (MAX_TOTAL_COMPARTMENTS)."""

import csv

import pytest

from generator import cli
from generator.errors import InputError
from generator.io import csvschema
from generator.model import data
from generator.model.tables.tree import MAX_DEPTH, MAX_VESSELS
from generator.reports.scaling import synthetic_tree


def _problems(tree, data_dir=None) -> str:
    with pytest.raises(InputError) as exc:
        data.load(data_dir or data.DATA_DIR, vessels=tree / "vessels.csv", topology=tree / "topology.csv")
    return str(exc.value)


def test_more_vessels_than_the_limit_are_refused_before_their_cells_are_read(tmp_path):
    # vessels.csv has 8 rows fewer than topology.csv (mirrored vessels share a row)
    tree = synthetic_tree(tmp_path / "tree", MAX_VESSELS + 9, "wide")
    msg = _problems(tree)
    limit = f"allowed: ≥ 1 and ≤ {MAX_VESSELS} (MAX_VESSELS in generator/model/tables/tree.py)"
    assert msg.startswith("2 problems in the input:")
    assert f"{tree / 'topology.csv'}: too many vessels (value '{MAX_VESSELS + 9}'); {limit}" in msg
    assert f"{tree / 'vessels.csv'}: too many vessel rows (value '{MAX_VESSELS + 1}'); {limit}" in msg


def test_the_limit_itself_loads(tmp_path):
    tree = synthetic_tree(tmp_path / "tree", MAX_VESSELS, "deep")
    ds = data.load(vessels=tree / "vessels.csv", topology=tree / "topology.csv")
    assert len(ds.vessels) == MAX_VESSELS


def test_a_tree_deeper_than_the_limit_is_refused(tmp_path):
    tree = synthetic_tree(tmp_path / "tree", 36 + MAX_DEPTH, "deep")  # chains of the longest allowed
    rows = list(csv.DictReader(open(tree / "topology.csv")))
    ends = [r for r in rows if r["vessel"].startswith("x")]
    # the first vessel of the second chain hangs from the end of the first: one level too deep
    second = next(i for i, r in enumerate(ends) if i and r["parent"] == "r_radial")
    ends[second]["parent"] = ends[second - 1]["vessel"]
    with open(tree / "topology.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    msg = _problems(tree)
    assert (f"column 'parent': tree too deep: '{ends[-1]['vessel']}' is {MAX_DEPTH + len(ends) - second} vessels "
            f"from the root; allowed: ≥ 1 and ≤ {MAX_DEPTH} vessels on a path from 'asc_aorta' "
            "(MAX_DEPTH in generator/model/tables/tree.py)") in msg
    assert "1 problem in the input" in msg


def test_a_cycle_below_a_long_path_is_reported_once(tmp_path):
    tree = synthetic_tree(tmp_path / "tree", 36 + 500, "deep")
    text = (tree / "topology.csv").read_text()
    (tree / "topology.csv").write_text(text.replace("x0,r_radial,", "x0,x499,"))
    msg = _problems(tree)
    assert msg.count("cycle in the tree") == 1
    assert "cycle in the tree: x0 -> x499 -> x498 -> " in msg and "-> x1 -> x0 (value 'x499')" in msg


def test_any_csv_has_a_row_limit_before_its_cells_are_parsed(tmp_path):
    path = tmp_path / "big.csv"
    path.write_text("name\n" + "a\n" * (csvschema.MAX_ROWS + 1))
    problems = []
    table = csvschema.read_table(path, (csvschema.Column("name", "str"),), problems)
    assert table.rows == []
    assert [str(p) for p in problems] == [
        f"{path}: too many data rows (value '{csvschema.MAX_ROWS + 1}'); allowed: ≥ 1 and ≤ "
        f"{csvschema.MAX_ROWS} (MAX_ROWS in generator/io/csvschema.py)"]


@pytest.mark.parametrize("argv", [
    ["--model", "physiological", "--compartments", "1000"],  # the wavelength criterion times 1000
    ["--compartments", "400"],  # 136 vessels
])
def test_too_many_compartments_in_the_tree_are_refused_before_building(argv, tmp_path, capsys):
    tree = synthetic_tree(tmp_path / "tree", 136, "wide")
    if "physiological" not in argv:
        argv = argv + ["--vessels", str(tree / "vessels.csv"), "--topology", str(tree / "topology.csv")]
    out = tmp_path / "deck.cir"
    assert cli.main(["generate", *argv, "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert "option --compartments: too many compartments in the tree (" in err
    assert "allowed: ≥ 1 and ≤ 40000 in all (MAX_TOTAL_COMPARTMENTS in generator/model/options.py)" in err
    assert not out.exists()
    if "physiological" not in argv:
        assert "(136 vessels) (value '54400')" in err


def test_only_the_first_misspelt_names_get_a_suggestion(tmp_path):
    """Each suggestion compares a name with every vessel: 3 000 misspelt parents took a minute, 10 000
    would take ten (quadratic in the file); every problem is still listed."""
    import re

    from generator.errors import MAX_SUGGESTIONS

    tree = synthetic_tree(tmp_path / "tree", 336, "wide")
    text = (tree / "topology.csv").read_text()
    (tree / "topology.csv").write_text(re.sub(r"^(x\d+),(x\d+),", r"\1,\2_,", text, flags=re.M))
    msg = _problems(tree)
    assert msg.startswith("299 problems in the input:")
    assert msg.count("unknown parent vessel") == 299
    assert msg.count("unknown parent vessel (did you mean 'x") == MAX_SUGGESTIONS
    assert "row 38, column 'parent': unknown parent vessel (did you mean 'x0'?) (value 'x0_')" in msg


@pytest.mark.parametrize("points", [1000, 1001])
def test_a_ventricle_beat_has_a_point_limit(points, tmp_path):
    """98 000 beat points (under the file caps) made every beat as many simulator steps: a run of
    100 steps a beat went past 120 s. At most MAX_BEAT_POINTS a beat; the limit itself loads."""
    import shutil

    from generator.model.tables.circulation import MAX_BEAT_POINTS
    assert MAX_BEAT_POINTS == 1000
    folder = tmp_path / "data"
    shutil.copytree(data.DATA_DIR, folder)
    with open(data.DATA_DIR / "ventricle_sources.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    right = [r for r in rows if r["chamber"] == "right"]
    p0 = rows[0]["pressure_mmhg"]
    left = [{"chamber": "left", "t_fraction": repr(k / (points - 1)), "pressure_mmhg": p0 if k in (0, points - 1)
             else "10", "source": "a test"} for k in range(points)]
    with open(folder / "ventricle_sources.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(left + right)
    if points <= MAX_BEAT_POINTS:
        assert len(data.load(folder).beats["left"].t_fraction) == points
        return
    with pytest.raises(InputError) as exc:
        data.load(folder)
    assert (f"{folder / 'ventricle_sources.csv'}, row 1001, column 't_fraction': too many points in the left beat: "
            "each is a breakpoint the simulator steps to in every beat (value '1001 points'); allowed: at most 1000 "
            "a beat (MAX_BEAT_POINTS in generator/model/tables/circulation.py)") in str(exc.value)
