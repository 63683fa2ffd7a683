"""The element table reproduces Table 1; the tree is the 36-vessel body tree."""

import csv
import io

import pytest

from generator.netlist import compartments
from generator.model.model import Model
from generator.model.options import Experiment, Options

TABLE1_TOLERANCE = 1e-4  # 0.01 %
ROW7_C_TOLERANCE = 2e-3  # row 7's C is printed with three digits (0.000277)


def table(ds, **kw):
    text = compartments.element_table_csv(Model(ds, Options(**kw)))
    return list(csv.DictReader(io.StringIO(text)))


def test_table1_reproduced_paper_convention(dataset):
    rows = {r["vessel"]: r for r in table(dataset) if r["kind"] == "vessel"}
    failures = []
    for v in dataset.vessels:
        if v.mirrored:
            continue
        p, r = v.properties, rows[v.name]
        checks = [("R", float(r["R_ohm"]) / 1e3, p.paper_r_kohm, TABLE1_TOLERANCE),  # kOhm
                  ("C", float(r["C_F"]) * 1e6, p.paper_c_uf,
                   ROW7_C_TOLERANCE if p.table1_row == 7 else TABLE1_TOLERANCE),  # uF
                  ("L", float(r["L_H"]) * 1e6, p.paper_l_uh, TABLE1_TOLERANCE)]  # uH
        for what, ours, printed, tol in checks:
            if abs(ours / printed - 1) > tol:
                failures.append(f"row {p.table1_row} {v.name} {what}: ours {ours:.6g}, paper {printed:.6g}")
    assert not failures, "\n".join(failures)
    assert len([v for v in dataset.vessels if not v.mirrored]) == 28


def test_consistent_differs_only_in_inductance(dataset):
    paper, cons = table(dataset, convention="paper"), table(dataset, convention="consistent")
    assert len(paper) == len(cons)
    for a, b in zip(paper, cons):
        for col in compartments.ELEMENT_COLUMNS:
            if col != "L_H":
                assert a[col] == b[col], (a["vessel"], col)
        if float(a["L_H"]) > 0:
            assert float(b["L_H"]) / float(a["L_H"]) == pytest.approx(1e9, rel=1e-9)


def test_tree_has_36_reachable_vessels(dataset):
    names = [v.name for v in dataset.vessels]
    assert len(names) == 36 == len(set(names))
    mirrored = sorted(v.name for v in dataset.vessels if v.mirrored)
    assert mirrored == sorted(["l_renal", "l_common_iliac", "l_profundis", "l_femoral",
                               "l_ant_tibial_prox", "l_ant_tibial", "l_post_tibial", "l_peroneal"])
    for v in dataset.vessels:
        if v.mirrored:
            assert v.name.startswith("l_") and v.properties.vessel in ("r_" + v.name[2:],)
    # walk up from every vessel to the ascending aorta
    parent = {v.name: v.parent for v in dataset.vessels}
    for name in names:
        steps, node = 0, name
        while parent[node] is not None:
            node, steps = parent[node], steps + 1
            assert steps < 36
        assert node == "asc_aorta"
    assert len(dataset.terminal_vessels()) == 21
    assert dataset.children("asc_aorta") == ["brachiocephalic", "l_common_carotid", "l_brachial",
                                             "thoracic_aorta"]


@pytest.mark.parametrize("n", [1, 2, 7])
def test_element_table_split_keeps_totals(dataset, n):
    one, many = table(dataset), table(dataset, compartments=n)
    assert len(many) == 36 * n + len(dataset.blocks)
    for v in dataset.vessels:
        for col in ("R_ohm", "L_H", "C_F"):
            total = sum(float(r[col]) for r in many if r["vessel"] == v.name)
            assert total == pytest.approx(float(next(r[col] for r in one if r["vessel"] == v.name)), rel=1e-8)


def test_per_vessel_compartments(dataset):
    rows = table(dataset, compartments=1, compartments_for=(("thoracic_aorta", 4),))
    assert [r["compartment"] for r in rows if r["vessel"] == "thoracic_aorta"] == ["1", "2", "3", "4"]
    assert len(rows) == 36 + 3 + len(dataset.blocks)


def test_arteriole_block_is_the_papers(dataset):
    rows = {r["vessel"]: r for r in table(dataset)}
    assert float(rows["arterioles"]["R_ohm"]) == pytest.approx(72e3, rel=1e-12)  # 72 kOhm
    assert float(rows["arterioles"]["C_F"]) == pytest.approx(1.4e-6, rel=1e-12)  # 1.4 uF
    assert float(rows["left_ventricle"]["C_F"]) == pytest.approx(25e-6, rel=1e-12)
    assert float(rows["right_ventricle"]["C_F"]) == pytest.approx(150e-6, rel=1e-12)
    assert float(rows["left_atrium"]["C_F"]) == pytest.approx(101e-6, rel=1e-12)
    assert float(rows["right_atrium"]["C_F"]) == pytest.approx(216.45e-6, rel=1e-12)


def test_blood_properties_from_data(dataset):
    assert dataset.density_kg_m3 == 1050
    assert dataset.viscosity_pa_s == 0.0035
