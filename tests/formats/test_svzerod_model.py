"""svZeroDSolver's configuration into a hemospice tree folder (generator/formats/svzerod_model.py and
svzerod_tree.py): the
round trips of the paper and the physiological model (names, parents, R, L, C, beds), the inversion by
hand, what is refused (zero R, L or C; a non-empty folder), names made legal, and one simulation of an
imported tree."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import generator as hs
from generator import cli
from generator.errors import InputError
from generator.formats import svzerod, svzerod_tree
from generator.model import units
from generator.model.model import Model
from generator.netlist import compartments, open_tree
from simulators import require_ngspice

PERIOD = 0.8203445447087776
USER_TREE = Path(__file__).resolve().parents[1] / "data" / "user_tree"  # three vessels


def synthetic_config(model: Model) -> dict:
    """The export of ``model`` with a synthetic inflow (no simulation), its convention noted as ``export`` does."""
    t = np.linspace(0.0, PERIOD, 101)
    q = (100.0 + 300.0 * np.maximum(np.sin(2 * np.pi * t / PERIOD), 0.0)) * units.M3_PER_ML
    t, q = open_tree.periodic_inflow(t[:-1], q[:-1], PERIOD, 100)
    config = svzerod.to_config(open_tree.build(model, t, q, units.mmhg_to_pa(5.0)))
    config["hemospice"]["convention"] = model.convention
    return config


def totals(model: Model, name: str) -> tuple[float, float, float]:
    """R, L, C of a whole vessel as the model builds it (its compartments summed)."""
    parts = compartments.parts(model, model.vessel(name), compartments.count(model, name))
    return (sum(p.r_pa_s_per_m3 for p in parts), sum(p.l_pa_s2_per_m3 for p in parts), sum(p.c_m3_per_pa for p in parts))


def parents(model: Model) -> dict[str, str | None]:
    return {v.name: v.parent for v in model.data.vessels}


def file_totals(config: dict, name: str) -> tuple[float, float, float]:
    """R, L, C (SI) of a vessel's compartments ``<name>_<k>`` in the file, summed."""
    mine = [v["zero_d_element_values"] for v in config["vessels"] if v["vessel_name"].rsplit("_", 1)[0] == name
            and v["vessel_name"].rsplit("_", 1)[1].isdigit()]
    return tuple(sum(v[k] for v in mine) / units.CGS_PER_SI[kind]
                 for k, kind in (("R_poiseuille", "resistance"), ("L", "inertance"), ("C", "compliance")))


@pytest.fixture(scope="module")
def paper(tmp_path_factory):
    original = Model.default()
    config = synthetic_config(original)
    folder = tmp_path_factory.mktemp("paper") / "tree"
    return original, config, hs.from_svzerod(config, tree=folder), folder


@pytest.fixture(scope="module")
def physiological(tmp_path_factory):
    original = Model.physiological()
    config = synthetic_config(original)
    folder = tmp_path_factory.mktemp("physiological") / "tree"
    svzerod_tree.import_tree(config, folder)
    return original, config, Model.load(folder, convention="consistent"), folder


def test_paper_model_round_trip_gives_its_vessels_parents_and_rlc(paper):
    original, _, model, _ = paper
    assert model.convention == "paper"  # the file's hemospice.convention: its L carry the paper label
    assert parents(model) == parents(original) and len(parents(model)) == 36  # the export's order: the tree's
    for name in original.vessel_names:
        for got, want in zip(totals(model, name), totals(original, name)):
            assert got == pytest.approx(want, rel=1e-9), name


def test_paper_inversion_of_asc_aorta_by_hand_gives_table_1s_geometry(paper):
    _, config, model, folder = paper
    v = next(x for x in config["vessels"] if x["vessel_name"] == "asc_aorta_1")["zero_d_element_values"]
    rho, mu, e = 1050.0, 0.0035, 0.4e6  # data/blood.csv; Table 1's modulus of asc_aorta
    r, l, c = v["R_poiseuille"] / 1e-5, v["L"] / 1e-5 * 1e9, v["C"] / 1e5  # cgs -> SI; the paper label undone
    area = 32 * math.pi * mu * l / (9 * rho * r)
    length = 4 * l * area / (9 * rho)
    radius = math.sqrt(area / math.pi)
    h = 3 * math.pi * length * radius ** 3 / (2 * e * c)
    assert area * 1e4 == pytest.approx(6.60507, rel=1e-9) and length * 100 == pytest.approx(5.5, rel=1e-9)
    # Table 1's radius column is not sqrt(area / pi) (1.449987 cm, 7.7e-7 larger): its C came from that radius,
    # so h comes back as Table 1's 0.163 cm times (sqrt(A / pi) / 1.449987)^3
    assert h * 100 == pytest.approx(0.163 * (radius * 100 / 1.449987) ** 3, rel=1e-9)
    row = next(x for x in (folder / "vessels.csv").read_text().splitlines() if x.startswith("asc_aorta,"))
    a_cm2, l_cm, h_cm, e_mpa = (float(x) for x in row.split(",")[1:5])
    assert (a_cm2, l_cm, h_cm, e_mpa) == pytest.approx((area * 1e4, length * 100, h * 100, 0.4), rel=1e-12)
    p = model.vessel("asc_aorta").properties
    assert p.radius_m == pytest.approx(radius, rel=1e-12) and p.thickness_m == pytest.approx(h, rel=1e-12)


def test_paper_periphery_is_left_to_the_paper_models_own_blocks(paper):
    _, config, model, folder = paper
    assert not (folder / "physiological").exists() and model.data.beds == ()
    rcr = next(b for b in config["boundary_conditions"] if b["bc_name"] == "periphery")["bc_values"]
    own = open_tree._periphery_outlet(model, 0.0)  # the loaded tree's arterioles and capillaries as an RCR
    assert (own.rp, own.c * 1e5, own.rd * 1e-5) == pytest.approx((rcr["Rp"], rcr["C"], rcr["Rd"]), rel=1e-9)
    readme = (folder / "README.md").read_text()
    assert ("the outlet periphery (RCR Rp 0 dyn s/cm^5, C 0.00014 cm^5/dyn, Rd 858.2789598 dyn s/cm^5), where 21 "
            "terminal vessels end") in readme
    # the shipped blocks' values in both units: blocks.csv holds 0.0014 ml/Pa and 72 + 13.82789598 Pa s/ml
    assert "(shipped blocks.csv: C 0.00014 cm^5/dyn = 0.0014 ml/Pa, R 858.2789598 dyn s/cm^5 = 85.82789598 Pa s/ml" in readme
    assert "the same values; so this tree is for `--model paper`" in readme
    assert "the inflow (flow over a period of 0.8203445447 s, 101 points)" in readme
    assert "each outlet's Pd (periphery 6666.119371 dyn/cm^2)" in readme and "stenosis coefficients: none" in readme


def test_physiological_round_trip_gives_names_parents_beds_and_the_paper_variants_rlc(physiological):
    original, config, model, folder = physiological
    assert parents(model) == parents(original) and len(parents(model)) == 36  # the export's order: the tree's
    rcr = {b["bc_name"]: b["bc_values"] for b in config["boundary_conditions"] if b["bc_type"] == "RCR"}
    assert model.data.beds == ()  # the paper model does not read beds.csv
    beds = {b.name: b for b in Model.named("physiological", data_dir=folder).data.beds}
    assert sorted(beds) == sorted(rcr) and len(beds) == 33
    for name, v in rcr.items():  # R1 = Rp, R2 = Rd, C (cgs -> SI)
        b = beds[name]
        assert (b.r1_pa_s_per_m3, b.r2_pa_s_per_m3, b.c_m3_per_pa) == pytest.approx(
            (v["Rp"] * 1e5, v["Rd"] * 1e5, v["C"] / 1e5), rel=1e-12), name
    where = {b.name: (b.attach_to, b.attach_fraction) for b in original.data.beds}
    assert {n: b.attach_to for n, b in beds.items()} == {n: w[0] for n, w in where.items()}
    for n, b in beds.items():  # a side bed's place from the inverted lengths of the compartments before it
        assert b.attach_fraction == pytest.approx(where[n][1], abs=0.01), n
    params = Model.named("physiological", data_dir=folder).data.parameters
    assert params["bed_resistance_scale"].value == 1 and params["bed_compliance_scale"].value == 1
    ratios = []
    for name in original.vessel_names:  # the paper variant on the tree: formulas (1), (3) the file's R, C
        (r, l, c), (fr, fl, fc) = totals(model, name), file_totals(config, name)
        assert (r, c) == pytest.approx((fr, fc), rel=1e-9), name
        ratios.append(l / fl)
    # its formula (2) of the tube whose Womersley inertance is the file's L: 9/4 over Re[1 / (1 - F10)], 1 to 4/3
    assert 9 / 4 / (4 / 3) < min(ratios) < 1.70 and 2.0 < max(ratios) < 9 / 4


def test_physiological_variant_of_the_imported_tree_reproduces_r_l_and_c(physiological):
    """The womersley law (the file's hemospice.model) inverts L as the physiological model made it, so its
    variant on the tree gives the file's L back as it does R and C (a uniform tube integrated)."""
    _, config, _, folder = physiological
    model = Model.named("physiological", data_dir=folder)
    for name in model.vessel_names:
        assert totals(model, name) == pytest.approx(file_totals(config, name), rel=1e-9), name
    readme = (folder / "README.md").read_text()
    assert "Inertance law: womersley at the heart rate 1.219 Hz (the file's hemospice.model: physiological)" in readme


UNIFORM_RADIUS = 1e-6  # Table 1's radius column within this of sqrt(area / pi)


def test_physiological_export_gives_its_models_geometry_back(physiological):
    """A uniform vessel of the physiological model comes back as it is: A and l to 1e-6 (where Table 1's radius
    column, which its Womersley number is taken from, is sqrt(A / pi) to 1e-6; four forearm rows are 1.3e-5 to
    1.9e-5 off it and come back to 2e-6), E h as C keeps it (E is 0.4 MPa, Table 1's may be 0.8 or 1.6). A tapered one
    comes back as the uniform tube of its R and L: an area between its outlet's and inlet's, a shorter length."""
    original, _, model, _ = physiological
    uniform = tapered = 0
    for name in original.vessel_names:
        v, back = original.vessel(name), model.vessel(name).properties
        p = v.properties
        if p.taper_area_ratio == 1.0 and len(v.segments) <= 1:
            off = abs(p.radius_m / math.sqrt(p.area_m2 / math.pi) - 1)
            tol = 1e-6 if off < UNIFORM_RADIUS else 2e-6
            assert (back.area_m2, back.length_m) == pytest.approx((p.area_m2, p.length_m), rel=tol), name
            # C = 3 pi l r^3 / (2 E h) kept: E h scales with l r^3 (r = sqrt(A / pi), not the radius column)
            assert back.modulus_pa * back.thickness_m == pytest.approx(p.modulus_pa * p.thickness_m * back.length_m / p.length_m
                                                                       * (back.radius_m / p.radius_m) ** 3, rel=1e-9), name
            uniform += 1
        else:
            assert p.area_m2 * p.taper_area_ratio < back.area_m2 < p.area_m2 and back.length_m < p.length_m, name
            tapered += 1
    assert (uniform, tapered) == (27, 9)
    asc = model.vessel("asc_aorta").properties  # the physiological model's 9.1 cm, 7.99 -> 4.74 cm2
    assert (asc.area_m2 * 1e4, asc.length_m * 100) == pytest.approx((6.01687, 8.89334), rel=1e-5)


def config_of(vessels, junctions=(), outlets=None):
    """A configuration of BloodVessels ``(name, R, C, L)`` in series from INFLOW to an RCR (cgs)."""
    vs = []
    for i, (name, r, c, l) in enumerate(vessels):
        bc = {"inlet": "INFLOW"} if i == 0 else {}
        if i == len(vessels) - 1:
            bc["outlet"] = "OUT"
        vs.append({"vessel_id": i, "vessel_name": name, "zero_d_element_type": "BloodVessel", "boundary_conditions": bc,
                   "zero_d_element_values": {"R_poiseuille": r, "C": c, "L": l}})
    js = list(junctions) or [{"junction_name": f"J{i}", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [i],
                              "outlet_vessels": [i + 1]} for i in range(len(vessels) - 1)]
    return {"boundary_conditions": [
        {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [5.0, 5.0], "t": [0.0, 1.0]}},
        outlets or {"bc_name": "OUT", "bc_type": "RCR", "bc_values": {"Rp": 100.0, "C": 1e-4, "Rd": 1000.0, "Pd": 0.0}}],
        "junctions": js, "vessels": vs}


AORTA = (0.11, 1.2e-4, 8 / 9)  # cgs R, C, L of about the ascending aorta (6.8 cm2, 5.8 cm) by the poiseuille law
# (L = rho l / A: a file without hemospice.model): inside every range


def test_r_only_vessels_are_refused_every_one_named(tmp_path):
    config = config_of([("branch0_seg0", 100.0, 0.0, 0.0), ("branch0_seg1", 50.0, 1e-4, 0.0)])
    folder = tmp_path / "tree"
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config, tree=folder)
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 2
    assert "vessel 0 (branch0_seg0): L and C = 0: no geometry gives it" in problems[0]
    assert "vessel 1 (branch0_seg1): L = 0: no geometry gives it" in problems[1]
    assert all("the deck import (without --tree) still works for it" in p for p in problems)
    assert not folder.exists() and list(tmp_path.iterdir()) == []


def test_names_are_made_legal_and_compartments_merge(tmp_path):
    config = config_of([("Aorta.Root", *AORTA), ("seg_1", *AORTA), ("seg_2", *AORTA), ("seg", *AORTA),
                        ("arterioles", *AORTA)])
    config["vessels"][1]["zero_d_element_values"]["stenosis_coefficient"] = 0.25
    svzerod_tree.import_tree(config, tmp_path / "tree")
    model = Model.load(tmp_path / "tree", convention="consistent")
    assert model.vessel_names == ["aorta_root", "seg", "seg_2", "arterioles_2"]
    assert [v.parent for v in model.data.vessels] == [None, "aorta_root", "seg", "seg_2"]
    r, l, c = totals(model, "seg")  # seg_1 + seg_2
    # the file's L is rho l / A (the poiseuille law: no hemospice.model); the paper model's formula (2) 9/4 of it
    assert (r * 1e-5, l * 1e-5, c * 1e5) == pytest.approx((2 * AORTA[0], 9 / 4 * 2 * AORTA[2], 2 * AORTA[1]), rel=1e-9)
    readme = (tmp_path / "tree" / "README.md").read_text()
    assert "- `Aorta.Root` -> `aorta_root`: not a hemospice name" in readme
    assert "- `seg` -> `seg_2`: the name of another vessel or bed" in readme
    assert "- `arterioles` -> `arterioles_2`: a name of the loop's circuit (arterioles)" in readme
    assert "- `seg`: seg_1, seg_2" in readme
    assert "- stenosis coefficients: seg_1 0.25 dyn s^2/cm^8. Not in the tree" in readme
    beds = (tmp_path / "tree" / "physiological" / "beds.csv").read_text().splitlines()
    assert beds[1].startswith("out,arterioles_2,,10,100,0.001,")  # R1 = Rp, R2 = Rd (x 0.1), C (x 10)
    svzerod_tree.import_tree(config, tmp_path / "again")  # the same configuration: the same bytes
    written = sorted(p.relative_to(tmp_path / "tree") for p in (tmp_path / "tree").rglob("*") if p.is_file())
    assert written == sorted(p.relative_to(tmp_path / "again") for p in (tmp_path / "again").rglob("*") if p.is_file())
    assert all((tmp_path / "tree" / f).read_bytes() == (tmp_path / "again" / f).read_bytes() for f in written)


def test_vessels_are_written_parents_first_and_a_loop_is_refused(tmp_path):
    config = config_of([("a", *AORTA), ("b_2", *AORTA), ("b_1", *AORTA)])  # b_2 before b_1: no compartments
    svzerod_tree.import_tree(config, tmp_path / "kept")
    assert Model.load(tmp_path / "kept").vessel_names == ["a", "b_2", "b_1"]
    config = config_of([("a", *AORTA), ("b", *AORTA), ("c", *AORTA)])
    config["vessels"] = config["vessels"][::-1]  # the file lists the leaf first
    model = svzerod_tree.import_tree(config, tmp_path / "tree")
    assert model.vessel_names == ["a", "b", "c"] and [v.parent for v in model.data.vessels] == [None, "a", "b"]
    config = config_of([("a", *AORTA), ("x", *AORTA), ("y", *AORTA)], junctions=[
        {"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [2], "outlet_vessels": [1]},
        {"junction_name": "J1", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [1], "outlet_vessels": [2]}])
    config["vessels"][2]["boundary_conditions"] = {}
    config["vessels"][0]["boundary_conditions"]["outlet"] = "OUT"
    with pytest.raises(InputError) as err:
        svzerod_tree.import_tree(config, tmp_path / "loop")
    assert "vessels the inflow does not reach (a loop): the network is not a tree (value 'x, y')" in str(err.value)
    assert not (tmp_path / "loop").exists()


def test_the_folder_is_written_whole_or_not_at_all(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where a deck would go without -o
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config_of([("a", *AORTA), ("b", *AORTA)])))
    folder = tmp_path / "tree"
    folder.mkdir()
    (folder / "mine.txt").write_text("mine")
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "refusing to write the tree folder" in err and "it is not empty (it holds mine.txt)" in err
    (folder / "physiological").mkdir()
    (folder / "physiological" / "old.csv").write_text("an older tree's")
    (folder / "vessels.csv").write_text("an older tree's")
    (folder / "sub").mkdir()  # --overwrite replaces a tree folder whole: a folder holding more is not replaced
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(folder), "--overwrite"]) == 2
    err = capsys.readouterr().err
    assert f"refusing to replace the folder {folder}: it holds mine.txt, sub, which no tree folder holds" in err
    assert (folder / "mine.txt").read_text() == "mine"
    (folder / "mine.txt").unlink()
    (folder / "sub").rmdir()
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(folder), "--overwrite"]) == 0
    out = capsys.readouterr().out
    assert f"wrote the tree folder {folder}: 2 vessels from 2 BloodVessels, 1 beds" in out
    assert f"simulate it: hemospice simulate --data {folder}; with its beds" in out  # no --convention: the folder's
    assert "convention: consistent (convention.csv: the folder's default" in out
    assert sorted(p.name for p in folder.iterdir()) == ["README.md", "blood.csv", "convention.csv", "physiological",
                                                        "topology.csv", "vessels.csv"]
    sha = __import__("hashlib").sha256(source.read_bytes()).hexdigest()
    assert f"Read from `case.json` (SHA-256 `{sha}`)" in (folder / "README.md").read_text()
    assert not (tmp_path / "case.cir").exists()  # --tree without -o: no deck
    assert cli.main(["import", "--format", "svzerod", str(source), "--convention", "paper"]) == 2
    assert "option --convention: only with --tree" in capsys.readouterr().err
    inside = folder / "case.json"
    inside.write_text(source.read_text())
    assert cli.main(["import", "--format", "svzerod", str(inside), "--tree", str(folder), "--overwrite"]) == 2
    assert "it holds the input" in capsys.readouterr().err and inside.exists()
    huge = tmp_path / "huge.json"  # a geometry outside hemospice's ranges: refused after staging, nothing left
    huge.write_text(json.dumps(config_of([("a", 1e-9, 1e-3, 1.0)])))
    assert cli.main(["import", "--format", "svzerod", str(huge), "--tree", str(tmp_path / "t2")]) == 2
    err = capsys.readouterr().err
    assert "the tree inverted from it is refused by hemospice's checks" in err and str(tmp_path / "t2" / "vessels.csv") in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.json", "huge.json", "tree"]


@pytest.mark.simulator
def test_an_exported_small_tree_imported_simulates_to_a_steady_state(tmp_path, capsys):
    require_ngspice()
    x, folder = tmp_path / "x.json", tmp_path / "tree"
    assert cli.main(["export", "--format", "svzerod", "--data", str(USER_TREE), "-o", str(x)]) == 0
    assert json.loads(x.read_text())["hemospice"]["convention"] == "paper"
    assert cli.main(["import", "--format", "svzerod", str(x), "--tree", str(folder)]) == 0
    model = Model.load(folder)
    original = Model.load(USER_TREE)
    assert model.vessel_names == ["root", "left", "right"]
    for name in model.vessel_names:
        assert totals(model, name) == pytest.approx(totals(original, name), rel=1e-9)
    sol = hs.simulate(model)
    assert sol.summary["steady_state"] is True
    inflow = next(b for b in json.loads(x.read_text())["boundary_conditions"] if b["bc_type"] == "FLOW")["bc_values"]
    exported_output = np.trapezoid(inflow["Q"], inflow["t"]) / inflow["t"][-1]  # the original's cardiac output, ml/s
    assert sol.summary["cardiac_output_ml_s"] == pytest.approx(exported_output, rel=2e-3)


def test_what_a_tree_cannot_hold_is_refused_by_name(tmp_path):
    """A CRL vessel (C at its inlet: no tube of formulas (1)-(3)) and a second inflow (a further source): one
    InputError naming each; nothing written."""
    config = config_of([("a", *AORTA), ("b", *AORTA), ("c", *AORTA)])
    config["vessels"][1]["zero_d_element_type"] = "BloodVesselCRL"
    config["vessels"][2]["boundary_conditions"]["inlet"] = "SECOND"
    config["boundary_conditions"].append({"bc_name": "SECOND", "bc_type": "FLOW", "bc_values": {"Q": [1.0, 1.0], "t": [0.0, 1.0]}})
    folder = tmp_path / "tree"
    with pytest.raises(InputError) as err:
        svzerod_tree.import_tree(config, folder)
    text = str(err.value)
    assert "vessel 1 (b): a CRL vessel has no tube of formulas (1)-(3)" in text
    assert "sources: a tree folder is fed by hemospice's heart at its root alone" in text
    assert "the deck import (without --tree) still works for it" in text
    assert not folder.exists()


def test_a_negative_or_missing_r_l_c_is_said_as_it_is(tmp_path, capsys):
    """A negative R is not 'R = 0' (the deck import made it a 0 V source), a missing C is not 'C = 0': the problem gives
    the file's value or the missing key."""
    config = config_of([("root", *AORTA), ("neg", -100.0, *AORTA[1:]), ("nokey", *AORTA)])
    del config["vessels"][2]["zero_d_element_values"]["C"]
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config, tree=tmp_path / "tree")
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 1
    assert "vessels[1] (neg), zero_d_element_values: 'R_poiseuille' is negative (value '-100.0')" in problems[0]
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config))
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(tmp_path / "case.cir")]) == 2
    assert "'R_poiseuille' is negative" in capsys.readouterr().err and not (tmp_path / "case.cir").exists()
    config["vessels"][1]["zero_d_element_values"]["R_poiseuille"] = 0.0
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config, tree=tmp_path / "tree")
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 2
    assert "vessel 1 (neg): R = 0: no geometry gives it" in problems[0] and "(value 'R = 0')" in problems[0]
    assert "vessel 2 (nokey): C not > 0: no geometry gives it" in problems[1] and "(value 'no C')" in problems[1]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["case.json"]


def test_two_vessels_of_one_name_are_refused_not_merged(tmp_path):
    """Two vessels named 'left' (svZeroDSolver itself crashes on it) were written as a tree whose outlets were lost."""
    config = config_of([("root", *AORTA), ("left", *AORTA), ("left", *AORTA)])
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config, tree=tmp_path / "tree")
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 1
    assert "vessel_name 'left': 2 vessels share it (ids 1, 2)" in problems[0] and "give each its own" in problems[0]
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given, said", [
    ([1, 2], "svZeroDSolver configuration (given as a list): not a JSON object (a dict) (value 'list')"),
    ({"vessels": {}, "boundary_conditions": []}, "svZeroDSolver configuration (a configuration given as a dict): no "
     "list of vessels (value 'dict')"),
    ("entry", "svZeroDSolver configuration (a configuration given as a dict), vessels[2]: not a JSON object (value '5')"),
])
def test_a_dict_of_the_wrong_shape_is_an_input_error(tmp_path, given, said):
    """hs.from_svzerod of a list was a raw TypeError, of a dict without a vessel list a wrong 'time-varying outlet', of a
    vessel that is no object a raw AttributeError."""
    if given == "entry":
        given = config_of([("a", *AORTA), ("b", *AORTA)])
        given["vessels"].append(5)
    with pytest.raises(InputError) as err:
        hs.from_svzerod(given, tree=tmp_path / "tree")
    assert said in str(err.value).splitlines()[1]
    assert list(tmp_path.iterdir()) == []


def test_a_vessel_named_as_a_node_of_the_loop_is_renamed_not_refused(tmp_path):
    """aortic_root and venules are circuit nodes, not blocks: the import kept them and hemospice's checks then
    refused the whole tree; veins would name the block veins_1's node by its compartments."""
    config = config_of([("aortic_root", *AORTA), ("venules", *AORTA), ("veins", *AORTA)])
    svzerod_tree.import_tree(config, tmp_path / "tree")
    assert Model.load(tmp_path / "tree", convention="consistent").vessel_names == ["aortic_root_2", "venules_2", "veins_3"]
    readme = (tmp_path / "tree" / "README.md").read_text()
    assert "- `aortic_root` -> `aortic_root_2`: a name of the loop's circuit (aortic_root)" in readme
    assert "- `veins` -> `veins_3`: a name of the loop's circuit (veins_1)" in readme


def test_text_or_true_for_a_number_is_named_by_both_imports(tmp_path, capsys):
    """"R_poiseuille": "100" was 'malformed ... TypeError: unsupported operand'; true was read as 1."""
    config = config_of([("a", *AORTA), ("b", *AORTA)])
    config["vessels"][1]["zero_d_element_values"]["R_poiseuille"] = "0.11"
    config["boundary_conditions"][1]["bc_values"]["C"] = True
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config, tree=tmp_path / "tree")
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 2
    assert "vessels[1] (b), zero_d_element_values: 'R_poiseuille' is not a number (value '\"0.11\"')" in problems[0]
    assert "boundary_conditions[1] (OUT), bc_values: 'C' is not a number (value 'true')" in problems[1]
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config))
    assert cli.main(["import", "--format", "svzerod", str(source), "-o", str(tmp_path / "case.cir")]) == 2
    assert "'R_poiseuille' is not a number" in capsys.readouterr().err and not (tmp_path / "case.cir").exists()


def test_a_deck_that_cannot_be_written_leaves_no_tree_folder(tmp_path, capsys):
    """--tree DIR -o DECK over a file hemospice did not write: the tree folder was written, then the deck refused."""
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config_of([("a", *AORTA), ("b", *AORTA)])))
    foreign = tmp_path / "foreign.cir"
    foreign.write_text("* someone's own deck\n")
    args = ["import", "--format", "svzerod", str(source), "--tree", str(tmp_path / "tree"), "-o", str(foreign)]
    assert cli.main(args) == 2
    assert "refusing to write" in capsys.readouterr().err
    assert not (tmp_path / "tree").exists() and foreign.read_text() == "* someone's own deck\n"
    foreign.unlink()
    assert cli.main(args) == 0 and (tmp_path / "tree" / "vessels.csv").exists() and foreign.exists()


def test_a_bed_named_as_a_vessels_compartment_is_renamed(tmp_path):
    """An RCR named root_1 on the vessel root: hemospice names root's compartments root_1, root_2 ...; the tree was
    refused at validation ("bed name clashes with 'root_1'") instead of the bed renamed."""
    config = config_of([("root", *AORTA), ("leg", *AORTA)])
    config["boundary_conditions"][1]["bc_name"] = "root_1"
    config["vessels"][1]["boundary_conditions"]["outlet"] = "root_1"
    svzerod_tree.import_tree(config, tmp_path / "tree")
    beds = (tmp_path / "tree" / "physiological" / "beds.csv").read_text().splitlines()
    assert beds[1].startswith("root_1_2,leg,")
    assert "- `root_1` -> `root_1_2`: a compartment's name of a vessel" in (tmp_path / "tree" / "README.md").read_text()


def test_a_blood_vessel_junction_is_refused_by_name_not_as_a_vessel_without_c(tmp_path):
    """A BloodVesselJunction's outlet segments were reported as 'vessel None (J0_0): L and C not > 0'."""
    config = config_of([("a", *AORTA), ("b", *AORTA)], junctions=[
        {"junction_name": "J0", "junction_type": "BloodVesselJunction", "inlet_vessels": [0], "outlet_vessels": [1],
         "junction_values": {"R_poiseuille": [1.0], "L": [0.1], "stenosis_coefficient": [0.0]}}])
    with pytest.raises(InputError) as err:
        svzerod_tree.import_tree(config, tmp_path / "tree")
    problems = [str(p) for p in err.value.problems]
    assert len(problems) == 1 and "junction J0 (J0_0): a BloodVesselJunction's outlet has its own R and L" in problems[0]
    assert "vessel None" not in str(err.value) and not (tmp_path / "tree").exists()
