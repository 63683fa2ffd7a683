"""A tree of a user's own (docs/trees.md): any vessels, any topology, beds on any terminal, the circulation's
other files from the shipped data; its errors; the ADAN56 example tree."""

from __future__ import annotations

import inspect
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

import generator as hs
from generator import cli
from generator.errors import InputError
from generator.model.model import Model

ROOT = Path(__file__).resolve().parents[2]
TREE = ROOT / "tests" / "data" / "user_tree"
ADAN56 = ROOT / "data" / "trees" / "adan56"


def problems_of(folder: Path, physiological: bool = False) -> str:
    with pytest.raises(InputError) as info:
        Model.named("physiological", data_dir=folder) if physiological else Model.load(folder)
    return str(info.value)


@pytest.fixture
def tree_copy(tmp_path) -> Path:
    out = tmp_path / "tree"
    shutil.copytree(TREE, out)
    return out


def test_a_three_vessel_tree_loads_with_its_missing_columns_derived():
    m = Model.load(TREE)
    assert m.vessel_names == ["root", "left", "right"]
    assert m.terminal_vessels == ["left", "right"]
    root = m.data.vessel("root")
    assert root.parent is None and not root.mirrored  # no properties_of column: each vessel its own row
    assert root.properties.radius_m == pytest.approx(math.sqrt(5.0e-4 / math.pi), rel=1e-12)  # r = sqrt(A / pi)
    assert root.properties.table1_row is None
    # the circulation's other files come from the shipped data folder
    assert Path(m.data.files["blood"]) == ROOT / "data" / "blood.csv"
    assert Path(m.data.files["vessels"]) == TREE / "vessels.csv"


def test_the_physiological_model_of_a_tree_takes_its_beds_and_the_shipped_heart():
    m = Model.named("physiological", data_dir=TREE)
    assert [b.name for b in m.data.beds] == ["left_bed", "right_bed"]
    assert Path(m.data.files["elastance"]) == ROOT / "data" / "physiological" / "elastance.csv"
    assert "geometry" not in m.data.files and "walls" not in m.data.files  # Table 1's: never borrowed
    assert m.data.flow_groups == ()


@pytest.mark.parametrize("model", ["paper", "physiological"])
def test_a_three_vessel_tree_makes_a_valid_deck(tmp_path, model):
    deck = tmp_path / "tree.cir"
    assert cli.main(["generate", "--data", str(TREE), "--model", model, "-o", str(deck)]) == 0
    text = deck.read_text()
    assert "vessel root (no Table 1 row)" in text and "vessel left" in text and "vessel right" in text
    assert ("left_bed" in text) == (model == "physiological")
    assert "asc_aorta" not in text


def test_a_missing_required_column_names_it_and_what_to_give(tree_copy):
    text = (tree_copy / "vessels.csv").read_text().replace(",thickness_cm", "").replace(",0.15,", ",").replace(",0.08,", ",")
    (tree_copy / "vessels.csv").write_text(text)
    msg = problems_of(tree_copy)
    assert msg == (f"1 problem in the input:\n  - {tree_copy / 'vessels.csv'}, row 0, column 'thickness_cm': missing "
                   "column 'thickness_cm': each vessel's wall thickness in cm (no default: the compliance, formula (3), "
                   "is 1 / thickness)")
    # the physiological model: beds.csv's vessels are not called unknown because vessels.csv could not be read
    assert problems_of(tree_copy, physiological=True) == msg


def test_neither_area_nor_radius_is_one_problem_naming_both(tree_copy):
    text = (tree_copy / "vessels.csv").read_text().replace("vessel,area_cm2,", "vessel,")
    (tree_copy / "vessels.csv").write_text("\n".join(",".join(line.split(",")[:1] + line.split(",")[2:])
                                                     if i else line for i, line in enumerate(text.splitlines())) + "\n")
    msg = problems_of(tree_copy)
    assert ("vessels.csv, row 0, column 'area_cm2': missing column 'area_cm2' (or 'radius_cm'): each vessel's lumen, "
            "as its area in cm2 or its radius in cm (the other is derived, A = pi r^2)") in msg
    assert msg.startswith("1 problem in the input:")


def test_a_vessel_table_of_another_tree_with_table_1s_topology_says_so():
    """--vessels alone keeps Table 1's topology.csv: each of its 36 vessels lacks a row (as before; 28 rows,
    some vessels borrow another's), and one problem says that the two files are not one tree, and what to give."""
    with pytest.raises(InputError) as info:
        Model.load(vessels=TREE / "vessels.csv")
    msg = str(info.value)
    assert msg.startswith("37 problems in the input:\n  - " + f"{ROOT / 'data' / 'topology.csv'}, column 'vessel': not "
                          "the tree of")  # the one that says what to do first, not after 36 rows
    assert (f"{ROOT / 'data' / 'topology.csv'}, column 'vessel': not the tree of {TREE / 'vessels.csv'}: 28 rows it "
            "names are not there, and 3 rows there are in no vessel of it; give the tree's own topology.csv "
            "(--topology, or both files in one --data folder; docs/trees.md)") in msg


def test_an_unknown_parent_is_named_with_the_likely_one(tree_copy):
    path = tree_copy / "topology.csv"
    path.write_text(path.read_text().replace("right,root,", "right,rooot,"))
    msg = problems_of(tree_copy)
    assert (f"{path}, row 3, column 'parent': unknown parent vessel (did you mean 'root'?) (value 'rooot'); "
            "allowed: a vessel named in this file") in msg


def test_two_roots_are_refused(tree_copy):
    path = tree_copy / "topology.csv"
    path.write_text(path.read_text().replace("right,root,", "right,,"))
    assert ("column 'parent': the tree must have exactly one root (the vessel the aortic valve feeds: an empty "
            "parent); found 'root', 'right'; allowed: one vessel with an empty parent") in problems_of(tree_copy)


def test_a_terminal_without_a_bed_is_named(tree_copy):
    path = tree_copy / "physiological" / "beds.csv"
    path.write_text("\n".join(path.read_text().splitlines()[:2]) + "\n")
    assert ("beds.csv, column 'attach_to': terminal vessel 'right' has no bed; allowed: one bed per terminal vessel "
            "at least") in problems_of(tree_copy, physiological=True)


def test_the_adan56_tree_loads_with_a_windkessel_on_every_outlet():
    m = Model.named("physiological", data_dir=ADAN56)
    assert len(m.vessel_names) == 77 and m.data.vessels[0].name == "aortic_arch_i"
    assert sorted(b.attach_to for b in m.data.beds) == sorted(m.terminal_vessels)
    assert len(m.data.beds) == 31
    assert m.data.density_kg_m3 == 1060.0 and m.data.viscosity_pa_s == 0.004  # its own blood.csv
    arch = m.data.vessel("aortic_arch_i").properties  # geometry.csv: the inlet area and the taper of the file
    assert arch.area_m2 == pytest.approx(math.pi * 0.01595 ** 2, rel=1e-9)
    assert arch.taper_area_ratio == pytest.approx((0.0129524399 / 0.01595) ** 2, rel=1e-9)


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    from generator.simulation.solution import simulate

    sol = simulate(Model.named("physiological", data_dir=TREE))
    folder = tmp_path_factory.mktemp("user_tree") / "results"
    sol.save(folder)
    return sol, folder


@pytest.mark.simulator
def test_a_three_vessel_tree_reaches_a_periodic_steady_state(simulated):
    sol, folder = simulated
    s = sol.summary
    assert s["steady_state"] is True and s["plausibility"]["plausible"] is True
    assert (folder / "pressure_path.png").stat().st_size > 0 and (folder / "paths.png").stat().st_size > 0


@pytest.mark.simulator
def test_its_mean_pressure_is_the_output_times_the_resistance(simulated):
    """Mean root pressure minus mean venules pressure = cardiac output x the tree's DC resistance: the network
    from the root to the venules is linear and at a periodic steady state its L and C carry no mean, so the
    identity is exact up to the steady state's residual (largest beat change ~0.1 mmHg of ~100) and the
    trapezoid mean: 1 % is the tolerance. By hand: R = 8 pi mu l / A^2 (mu 0.0035 Pa s, data/blood.csv):
    root 0.0352, each branch 1.759 Pa s/ml; each bed R1 + R2 = 270 Pa s/ml x bed_resistance_scale (1.064268,
    the shipped data/physiological/model.csv, which this tree does not replace) = 287.35; two branches in
    parallel."""
    sol, _ = simulated
    w = sol.beat
    t = w.time_s
    mean = lambda y: float(np.trapezoid(y, t) / (t[-1] - t[0]))  # noqa: E731
    drop_pa = (mean(w.pressure("aortic_root")) - mean(w.pressure("venules"))) * 133.322
    r_root = 8 * math.pi * 0.0035 * 0.10 / 5.0e-4 ** 2 * 1e-6
    r_branch = 8 * math.pi * 0.0035 * 0.20 / 1.0e-4 ** 2 * 1e-6
    assert sol.model.data.parameters["bed_resistance_scale"].value == 1.064268
    r_total = r_root + (r_branch + 270.0 * 1.064268) / 2
    assert r_total == pytest.approx(144.591, abs=0.01)
    assert drop_pa == pytest.approx(sol.summary["cardiac_output_ml_s"] * r_total, rel=0.01)
    beds = sol.summary["bed_flow_ml_s"]
    assert beds["left_bed"] == pytest.approx(beds["right_bed"], rel=1e-6)  # a symmetric tree


@pytest.mark.simulator
def test_metrics_of_sites_this_tree_lacks_say_so(simulated):
    s = simulated[0].summary
    assert s["not_in_this_tree"]["pwv_cf_m_s"] == "not in this tree: r_common_carotid, r_common_iliac"
    assert s["not_in_this_tree"]["tree_pressure_mmhg.radial"] == "not in this tree: r_radial"
    assert "pwv_cf_m_s" not in s and "radial" not in s["tree_pressure_mmhg"]
    assert s["aorta_mean_mmhg"] == s["vessels"]["root"]["mean_mmhg"]  # the aorta's metrics at the tree's root


@pytest.mark.simulator
def test_ao_names_the_root_of_a_solution_of_this_tree(simulated):
    sol = simulated[0]
    assert (sol.pressure_mmhg("Ao") == sol.pressure_mmhg("root")).all()
    assert (sol.flow_ml_s("aorta") == sol.flow_ml_s("root")).all() and sol.flow_ml_s("Ao").max() > 100
    assert (sol.pressure_mmhg("AoR") == sol.pressure_mmhg("aortic_root")).all()  # the valve's outlet, on any tree
    import matplotlib

    matplotlib.use("Agg")
    lines = sol.plot().axes[0].get_lines()  # its default sites: asc_aorta and r_femoral were refused here
    assert [line.get_label().split(" (")[0] for line in lines] == ["left_ventricle", "root", "right_ventricle"]
    assert (lines[1].get_ydata() == sol.pressure_mmhg("root")).all()


@pytest.mark.simulator
@pytest.mark.slow
def test_the_adan56_tree_simulates_to_a_periodic_steady_state(tmp_path):
    """`hemospice simulate --data data/trees/adan56 --model physiological` (docs/trees.md's run): steady, a
    circulation, every outlet's bed carrying flow."""
    import json

    out = tmp_path / "adan56"
    assert cli.main(["simulate", "--data", str(ADAN56), "--model", "physiological", "--results", str(out),
                     "--no-figures"]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["steady_state"] is True and s["plausibility"]["plausible"] is True
    assert len(s["bed_flow_ml_s"]) == 31 and min(s["bed_flow_ml_s"].values()) > 0
    assert 60 < s["aortic_root_diastolic_mmhg"] < s["aortic_root_systolic_mmhg"] < 160


def test_the_physiological_model_on_a_tree_without_beds_says_what_to_give(tree_copy):
    """It said only 'physiological/beds.csv: cannot read the file: missing'."""
    shutil.rmtree(tree_copy / "physiological")
    msg = problems_of(tree_copy, physiological=True)
    assert (f"{tree_copy / 'physiological' / 'beds.csv'}: no such file: the physiological model needs a three-element "
            "Windkessel bed (R1, R2, C) on every terminal vessel (left, right), in the format of the shipped "
            "data/physiological/beds.csv (docs/trees.md); or --model paper, which needs none") in msg
    assert "cannot read the file" not in msg and msg.startswith("1 problem in the input"), msg
    Model.load(tree_copy)  # the paper model needs no beds


def test_the_key_table_of_a_tree_without_flow_groups_has_no_empty_output_line():
    """summarise on ADAN56 printed 'output to: ' and nothing after it (the tree has no flow_groups.csv)."""
    from generator.simulation.display import key_table
    from generator.simulation.summary import _synthetic_summary

    adan = _synthetic_summary(Model.named("physiological", data_dir=ADAN56))
    assert adan["flow_share_percent"] == {}
    assert "output to" not in key_table(adan) and "carotid-femoral PWV (m/s)       not in this tree" in key_table(adan)
    table1 = key_table(_synthetic_summary(Model.physiological()))
    assert "\noutput to: " in table1 and "output to: \n" not in table1


def test_ao_and_the_default_site_of_a_study_are_the_trees_root(tmp_path):
    """Ao and aorta named Table 1's asc_aorta (data/site_aliases.csv), and hs.compare, hs.sweep and a scenario's
    sites defaulted to it: on a user tree they are its root ('root' here), on Table 1's asc_aorta."""
    from generator.model import scenario, sites
    from generator.studies.compare import check_sites

    tree, table1 = Model.load(TREE), Model.default()
    assert tree.root_vessel == "root" and table1.root_vessel == "asc_aorta"
    assert check_sites(tree, ["Ao", "left"]) == ("root", "left") and check_sites(tree, ["AORTA"]) == ("root",)
    assert check_sites(tree) == ("root",) and check_sites(table1) == ("asc_aorta",)
    assert check_sites(table1, ["Ao"]) == ("asc_aorta",)
    assert sites.resolve("Ao", ["root", "left"], "root") == "root"
    assert sites.resolve("Ao", ["left"], "root") == "Ao"  # a call that does not take the root: its own error
    assert sites.note("Ao", "root") == ("; Ao is the tree's root (root), the aorta at the tree's root, the vessel the "
                                        "aortic valve feeds (Table 1's ascending aorta, asc_aorta)")
    # Table 1's root named on another tree (a notebook, a shipped scenario): the error says the tree's root and Ao
    assert sites.note("asc_aorta", "root") == ("; asc_aorta is Table 1's root vessel, not this tree's: its root is root "
                                               "(Ao names the root on any tree)")
    assert sites.note("asc_aorta", "asc_aorta") == ""
    file = tmp_path / "s.toml"
    file.write_text('name = "faster"\n[heart_rate]\nhz = 1.5\n')
    assert scenario.load(file, tree).sites == ["root"] and scenario.load(file, table1).sites == ["asc_aorta"]
    for default in (inspect.signature(f).parameters["sites"].default for f in (hs.compare, hs.sweep)):
        assert default is None  # check_sites(model, None): the root


def test_the_bands_beside_another_trees_numbers_are_marked_as_table_1s():
    """summarise and the notebook view showed Table 1's target bands beside ADAN56's numbers as its own, with an
    in-band verdict: they are marked as Table 1's tree's, without a verdict, and none beside a number the tree
    lacks."""
    import types

    from generator.cli.commands import _target_bands
    from generator.model.tables.targets import on_table1_tree
    from generator.simulation.display import key_table, solution_html
    from generator.simulation.summary import _synthetic_summary

    models = {"adan56": Model.named("physiological", data_dir=ADAN56), "user": Model.load(TREE),
              "table1": Model.physiological(), "paper": Model.default().with_stenosis("r_int_carotid", 50)}
    s = {name: _synthetic_summary(m) for name, m in models.items()}
    assert [on_table1_tree(s[n]) for n in models] == [False, False, True, True]
    note = "the target bands: set on Table 1's tree, not on this one; shown as a guide, not a check (docs/trees.md)"
    adan = key_table(s["adan56"], _target_bands(s["adan56"]))
    assert "hemospice   target band*\n" in adan and adan.endswith("\n* " + note)
    assert "carotid-femoral PWV (m/s)       not in this tree   -\n" in adan  # no band beside a number it lacks
    assert "aortic root mean (mmHg)                      2.0   85-95\n" in adan  # the band, marked by the *
    table1 = key_table(s["table1"], _target_bands(s["table1"]))
    assert "target band\n" in table1 and "*" not in table1
    user = key_table(s["user"])
    assert "hemospice      paper*\n" in user and user.endswith("\n* the paper's numbers: set on Table 1's tree, not on "
                                                                 "this one; shown as a guide, not a check (docs/trees.md)")
    assert "*" not in key_table(s["paper"])
    html = {n: solution_html(types.SimpleNamespace(summary=s[n], model=models[n])) for n in ("adan56", "table1")}
    assert "<th>reference (Table 1's tree)</th>" in html["adan56"] and "<th>reference</th>" in html["table1"]
    assert "<p>The references: set on Table 1's tree" in html["adan56"] and "set on Table 1" not in html["table1"]
    verdicts = lambda h: h.count("<td>yes</td>") + h.count("<strong>no</strong>")  # noqa: E731
    assert verdicts(html["adan56"]) == 0 and verdicts(html["table1"]) >= 5


def test_a_bed_without_its_vessel_says_what_to_give(tree_copy):
    """An empty attach_to was 'empty cell; allowed: text': nothing said that a vessel is wanted."""
    beds = tree_copy / "physiological" / "beds.csv"
    beds.write_text(beds.read_text() + "root_bed,,,50,220,0.004,test\n")
    msg = problems_of(tree_copy, physiological=True)
    assert msg == (f"1 problem in the input:\n  - {beds}, row 3, column 'attach_to': empty cell: the vessel of "
                   "topology.csv the bed sits on (at its outlet; attach_fraction places it along the vessel) "
                   "(value ''); allowed: text")
