"""The inertance law of the svZeroDSolver import into a tree (generator/formats/svzerod_inversion.py;
docs/svzerod.md, "The inversion"): paper, poiseuille, womersley, chosen by the file or by the option."""

import json
import math

import numpy as np
import pytest

import generator as hs
from generator import cli
from generator.errors import InputError
from generator.formats import svzerod_inversion as inv
from generator.model import physics

RHO, MU, E = 1050.0, 0.0035, 0.4e6  # data/blood.csv; Table 1's modulus of asc_aorta
CGS = (1e5, 1e5, 1e-5)  # R, L, C: SI = cgs x this (units.CGS_PER_SI: 1 Pa s/ml = 10 dyn s/cm^5)


def config(r=0.11, c=1.2e-4, l=0.9, meta=None, period=1.0):
    """Two BloodVessels (cgs R, C, L) in series from a FLOW inflow over ``period`` to an RCR."""
    vs = [{"vessel_id": i, "vessel_name": n, "zero_d_element_type": "BloodVessel", "boundary_conditions": bc,
           "zero_d_element_values": {"R_poiseuille": r, "C": c, "L": l}}
          for i, (n, bc) in enumerate((("root", {"inlet": "INFLOW"}), ("leaf", {"outlet": "OUT"})))]
    out = {"boundary_conditions": [
        {"bc_name": "INFLOW", "bc_type": "FLOW", "bc_values": {"Q": [5.0, 5.0], "t": [0.0, period]}},
        {"bc_name": "OUT", "bc_type": "RCR", "bc_values": {"Rp": 100.0, "C": 1e-4, "Rd": 1000.0, "Pd": 0.0}}],
        "junctions": [{"junction_name": "J0", "junction_type": "NORMAL_JUNCTION", "inlet_vessels": [0],
                       "outlet_vessels": [1]}], "vessels": vs}
    if meta is not None:
        out["hemospice"] = meta
    return out


def vessel_row(folder, name="root"):
    row = next(x for x in (folder / "vessels.csv").read_text().splitlines() if x.startswith(name + ","))
    return [float(x) for x in row.split(",")[1:4]]  # area cm2, length cm, thickness cm


def test_poiseuille_law_of_a_file_without_metadata_by_hand(tmp_path, capsys):
    """SimVascular's generator writes L = rho l / (pi r^2), R = 8 mu l / (pi r^4): A = 8 pi mu L / (rho R)."""
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config()))
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(tmp_path / "tree")]) == 0
    out = capsys.readouterr().out
    why = "no hemospice.model in the file: L = rho l / A, as SimVascular's generator of svZeroDSolver vessels writes it"
    assert f"inertance law: poiseuille ({why})" in out
    r, l, c = 0.11 * CGS[0], 0.9 * CGS[1], 1.2e-4 * CGS[2]
    area = 8 * math.pi * MU * l / (RHO * r)
    length = l * area / RHO
    h = 3 * math.pi * length * (area / math.pi) ** 1.5 / (2 * E * c)
    assert vessel_row(tmp_path / "tree") == pytest.approx([area * 1e4, length * 100, h * 100], rel=1e-13)
    assert (area * 1e4, length * 100) == pytest.approx((6.85438, 5.87519), rel=1e-5)  # about the ascending aorta
    readme = (tmp_path / "tree" / "README.md").read_text()
    assert f"Inertance law: poiseuille ({why}): each L is L = rho l / A (a flat profile)" in readme
    assert "A = 8 pi mu L / (rho R), l = L A / rho" in readme
    assert "inverted from R, L, C by formulas (1), (3) and the poiseuille inertance" in (
        tmp_path / "tree" / "vessels.csv").read_text()


def test_the_option_overrides_the_file_and_an_unknown_law_is_refused(tmp_path, capsys):
    hs.from_svzerod(config(), tree=tmp_path / "paper", inertance_law="paper")
    r, l = 0.11 * CGS[0], 0.9 * CGS[1]
    area = 32 * math.pi * MU * l / (9 * RHO * r)
    assert vessel_row(tmp_path / "paper")[:2] == pytest.approx([area * 1e4, 4 * l * area / (9 * RHO) * 100], rel=1e-13)
    assert "Inertance law: paper (--inertance-law): each L is formula (2), L = 9 rho l / (4 A)" in (
        tmp_path / "paper" / "README.md").read_text()
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config(), tree=tmp_path / "bad", inertance_law="womersly")
    assert ("option --inertance-law: unknown inertance law (did you mean 'womersley'?) (value 'womersly'); "
            "allowed: paper, poiseuille, womersley") in str(err.value)
    assert not (tmp_path / "bad").exists()
    source = tmp_path / "case.json"
    source.write_text(json.dumps(config()))
    assert cli.main(["import", "--format", "svzerod", str(source), "--inertance-law", "paper"]) == 2
    assert "option --inertance-law: only with --tree" in capsys.readouterr().err
    assert cli.main(["import", "--format", "svzerod", str(source), "--tree", str(tmp_path / "cli"),
                     "--inertance-law", "paper"]) == 0
    assert "inertance law: paper (--inertance-law)" in capsys.readouterr().out
    assert vessel_row(tmp_path / "cli") == vessel_row(tmp_path / "paper")


@pytest.mark.parametrize("model, law", [("paper", "paper"), ("physiological", "womersley"), ("adan56", "poiseuille")])
def test_the_default_law_follows_the_files_hemospice_model(model, law):
    got = inv.law(config(meta={"model": model}), None, 0.8)
    assert got.name == law and (got.omega_rad_s == pytest.approx(2 * math.pi / 0.8) if law == "womersley"
                                else got.omega_rad_s is None)
    assert got.why == ("the file's hemospice.model adan56 has no law of its own: L = rho l / A" if model == "adan56"
                       else f"the file's hemospice.model: {model}")


def test_womersleys_equation_rises_with_alpha_so_its_root_is_unique():
    """alpha^2 Re[1 / (1 - F10(alpha))] strictly increasing over the bracket (the module's claim)."""
    alpha = np.geomspace(*inv.ALPHA_BRACKET, 20001)
    g = np.array([a * a * physics.womersley_impedance_factor(a).real for a in alpha])
    assert np.all(np.diff(g) > 0)


@pytest.mark.parametrize("radius_cm", [0.02, 0.3, 1.45])  # alpha 0.2, 3.0, 14.6 at 1.219 Hz
def test_womersley_law_inverts_the_physiological_tube(radius_cm):
    omega = 2 * math.pi * 1.219
    area, length, h = math.pi * (radius_cm / 100) ** 2, 0.07, 0.001
    rlc = physics.vessel_rlc(length, area, math.sqrt(area / math.pi), h, E, MU, RHO, omega)
    shipped = type("B", (), {"density": RHO, "viscosity": MU, "modulus": E})
    g = inv.invert(rlc.r_pa_s_per_m3, rlc.l_pa_s2_per_m3, rlc.c_m3_per_pa, shipped, inv.Law("womersley", "", omega))
    assert (g.area, g.length, g.thickness) == pytest.approx((area, length, h), rel=1e-12)


def test_a_file_no_womersley_tube_gives_is_refused(tmp_path):
    """L / R so small the Womersley number would be below the bracket's 1e-4."""
    with pytest.raises(InputError) as err:
        hs.from_svzerod(config(l=1e-12, meta={"model": "physiological"}), tree=tmp_path / "t")
    text = str(err.value)
    assert "vessel root: no tube of the inertance law womersley gives its L / R: 8 omega L / R" in text
    assert "no Womersley number alpha from 0.0001 to 100000 gives it" in text and "vessel leaf" in text
    assert "allowed: another --inertance-law (paper, poiseuille)" in text and not (tmp_path / "t").exists()


def test_a_womersley_file_at_another_heart_rate_says_the_tree_keeps_the_shipped_one(tmp_path):
    hs.from_svzerod(config(meta={"model": "physiological"}, period=1.0), tree=tmp_path / "t")
    readme = (tmp_path / "t" / "README.md").read_text()
    assert "Inertance law: womersley at the heart rate 1 Hz (the file's hemospice.model: physiological)" in readme
    assert ("The tree keeps the shipped heart rate 1.219 Hz (model.csv), not the file's 1 Hz: `--model physiological` "
            "takes Womersley's inertance at that rate, so its L is not the file's (R and C are)") in readme
    hs.from_svzerod(config(meta={"model": "physiological"}, period=1 / 1.219), tree=tmp_path / "same")
    assert "The tree keeps the shipped heart rate" not in (tmp_path / "same" / "README.md").read_text()
