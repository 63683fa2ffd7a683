"""Independent verification (generator/reports/verification.py): each check against its reference."""

import numpy as np
import pytest

from generator.run import engines as run_engines
from generator.reports import verification as v
from generator.model.model import Model
from generator.model.options import Experiment, Options
from conftest import ROOT
from simulators import gnucap_or_skip, require_ngspice

pytestmark = pytest.mark.simulator


@pytest.fixture(scope="module", autouse=True)
def _ngspice():
    require_ngspice()


# the tolerance of these tests, independent of the study's own ANALYTIC_TOL: 0.1 % of the step
ANALYTIC_TOLERANCE = 1e-3


@pytest.mark.parametrize("case", [v.rc_step, v.rlc_step, v.windkessel_decay, v.tree_dc_resistance],
                         ids=["rc_step", "rlc_step", "windkessel", "tree_dc_resistance"])
def test_analytic_case(dataset, case):
    check = case(dataset)
    assert check.measured <= ANALYTIC_TOLERANCE, f"{check.name}: error {check.measured:.3g} {check.unit} ({check.detail})"
    assert check.ok


def test_rc_step_is_the_papers_arteriole_block(dataset):
    """The R-C step's time constant is the paper's 72 kOhm x 1.4 uF (section 2.1), worked by hand."""
    check = v.rc_step(dataset)
    tau = float(check.detail.split("tau = ")[1].split(" s")[0])
    assert tau == pytest.approx(72e3 * 1.4e-6, rel=1e-9)


def test_tree_resistance_by_hand_matches_a_hand_sum(dataset):
    # two terminal branches of the brachiocephalic by hand: R_in(r_brachial) = R(r_brachial) + R(r_radial) || R(r_ulnar)
    from generator.netlist import compartments

    import csv
    import io

    table = csv.DictReader(io.StringIO(compartments.element_table_csv(Model(dataset))))
    rows = {r["vessel"]: float(r["R_ohm"]) for r in table if r["kind"] == "vessel"}
    by_hand = rows["r_brachial"] + 1 / (1 / rows["r_radial"] + 1 / rows["r_ulnar"])
    # Table 1 (kOhm): 14.25568 + 1 / (1/318.8472 + 1/104.2495) = 14.25568 + 78.5634 = 92.819 kOhm
    assert by_hand == pytest.approx(92819, rel=1e-4)


def test_conservation(dataset):
    failed = [c for c in v.conservation(dataset) if not c.ok]
    assert not failed, [(c.name, c.measured, c.detail) for c in failed]


@pytest.mark.parametrize("convention", ["paper", "consistent"])
def test_input_impedance(dataset, convention):
    check, curves = v.input_impedance(dataset, convention)
    assert check.ok, (check.measured, check.detail)
    assert curves["f_hz"][0] == pytest.approx(0.1) and curves["f_hz"][-1] == pytest.approx(25.0)


def test_exact_line_limits():
    # a line of zero length is its load; a matched line shows its characteristic impedance
    w = np.array([2 * np.pi])
    assert v.exact_line_impedance(1.0, 1.0, 1.0, 1e-12, 50.0 + 0j, w)[0] == pytest.approx(50.0)
    r, l, c = 1.0, 2.0, 3.0
    z0 = np.sqrt((r + 1j * w * l) / (1j * w * c))
    assert v.exact_line_impedance(r, l, c, 5.0, z0[0], w)[0] == pytest.approx(z0[0])


@pytest.mark.parametrize("vessel", ["thoracic_aorta", "r_femoral"])
def test_compartment_convergence_is_first_order(dataset, vessel):
    errors, order = v.vessel_convergence(dataset, vessel)
    values = [e for _, e in errors]
    assert all(b < a for a, b in zip(values, values[1:])), errors
    assert 0.9 <= order <= 1.1, order
    assert values[-1] < 0.1  # 64 compartments: under 10 % at the 10th harmonic


def test_gnucap_agrees_with_ngspice(dataset):
    gnucap_or_skip()
    result = v.gnucap_comparison(dataset)
    for site, d in result["sites"].items():
        assert d["max_abs_mmhg"] <= v.GNUCAP_EXPLAIN_MMHG, (site, d)
    # only the known, documented warnings
    assert all(w.endswith(("IKF ignored", "ISR ignored", "NR ignored", "ic: no match")) for w in result["warnings"]), \
        result["warnings"]


@pytest.mark.parametrize("text,value", [("1.5K", 1500.0), ("2.2u", 2.2e-6), ("3Meg", 3e6), ("-0.25m", -2.5e-4),
                                        ("120.05", 120.05), ("1.2E-3", 1.2e-3)])
def test_spice_number(text, value):
    assert run_engines.spice_number(text) == pytest.approx(value)


def test_paper_convention_compartment_count(dataset):
    """Paper convention: two compartments per vessel bring the aorta and the femoral within 1 mmHg
    of four (docs/verification.md, 'Compartments per vessel in the default model')."""
    rows = {r["n"]: r for r in v.default_model_convergence(dataset, "paper", counts=(1, 2, 4))}
    assert all(r["steady"] for r in rows.values())
    assert rows[2]["aorta_diff_mmhg"] <= 1.0 and rows[2]["femoral_diff_mmhg"] <= 1.0, rows[2]
    assert rows[1]["femoral_diff_mmhg"] > rows[2]["femoral_diff_mmhg"]  # refining converges


def _without_model_study(text: str) -> str:
    for title in ("## Compartments per vessel in the default model", "## Convergence of the physiological model",
                  "## Side by side with svZeroDSolver", "## svZeroDSolver's own test cases"):
        head, sep, rest = text.partition(title)
        if sep:
            text = head + rest[rest.index("\n## "):].lstrip("\n")
    return text


def test_verification_doc_matches_fresh_run(dataset):
    """docs/verification.md against a fresh run: every section but the default-model compartment
    study exactly (its slow consistent-convention rows are left out here); of that study, the
    paper-convention rows, recomputed."""
    require_ngspice()
    committed = (ROOT / "docs" / "verification.md").read_text()
    fresh = v.report(dataset, with_model_study=False) + "\n"
    assert _without_model_study(committed) == fresh, "docs/verification.md is stale: run 'make verification'"
    for r in v.default_model_convergence(dataset, "paper"):
        row = (f"| paper | {r['n']} | {r['steady']} | {r['beats']} | {r['aorta']} | {r['aorta_diff_mmhg']:.2f} | "
               f"{r['femoral_diff_mmhg']:.2f} |")
        assert row in committed, row
