"""The physiological model: its data, its circuit against hand-derived values, every target of
data/physiological/targets.csv and every flow share within its band, convergence, and
docs/physiology.md against a fresh run."""

import math

import numpy as np
import pytest

import generator as hs
from conftest import ROOT, edit
from generator.model import heart, units, variants
from generator.netlist import assemble, compartments
from generator.netlist.blocks import vessel as vessel_block
from generator.reports import physiology, verification
from simulators import require_ngspice

BANDS = physiology.load_targets()


@pytest.fixture(scope="module")
def model():
    return hs.Model.physiological()


@pytest.fixture(scope="module")
def solved(model):
    require_ngspice()
    return hs.simulate(model)


@pytest.fixture
def solved_once(monkeypatch, solved):
    """``simulate`` of the model as built, with no options, is ``solved`` (the same steady solve,
    deterministic): the convergence study and the variants of the report each began with it again."""
    from generator.simulation import solution

    real = solution.simulate

    def simulate(m, **options):
        return solved if m == solved.model and not options else real(m, **options)

    monkeypatch.setattr(solution, "simulate", simulate)


def test_model_is_the_tree_with_a_bed_per_terminal_vessel(model):
    assert model.variant is variants.PHYSIOLOGICAL and model.convention == "consistent"
    assert len(model.vessel_names) == 36
    attached = {b.attach_to for b in model.data.beds}
    assert set(model.terminal_vessels) <= attached  # all 21 terminal vessels end in a bed
    assert {"r_common_iliac", "l_common_iliac", "thoracic_aorta", "brachiocephalic", "asc_aorta", "r_femoral"} <= attached
    assert model.data.inertance == "womersley" and model.data.viscous_loss == "womersley"
    assert set(model.data.walls) == set(model.vessel_names)  # every vessel in a wall class
    assert "arterioles" not in model.data.blocks  # the beds hold the arteriolar resistance
    with pytest.raises(hs.InputError, match="the physiological model is built in the consistent convention"):
        model.with_options(convention="paper")


def _deck_values(model) -> dict:
    c, _ = assemble.build(model, state={})
    return {e.name: e.value for e in c.elements()}


def test_compartment_criterion_by_hand(model):
    """N = ceil(K l f / c): K per wavelength and f = max harmonic x heart rate from model.csv (read here),
    c = l / sqrt(L C) of the thoracic aorta with L and C summed from its elements in the deck (each
    compartment's L_inf plus its ladder's inductance at the heart rate, Im Z / w)."""
    import csv

    params = {r["parameter"]: float(r["value"]) for r in csv.DictReader(open(ROOT / "data" / "physiological" / "model.csv"))}
    values = _deck_values(model)
    n = sum(1 for name in values if name.startswith("R_thoracic_aorta_") and name.split("_")[-1].isdigit())
    w = 2 * math.pi * params["heart_rate"]
    inductance = 0.0
    for k in range(1, n + 1):
        rx, lx = values[f"R_thoracic_aorta_{k}_x"], values[f"L_thoracic_aorta_{k}_x"]
        z = rx * 1j * w * lx / (rx + 1j * w * lx)
        inductance += values[f"L_thoracic_aorta_{k}"] + z.imag / w
    capacitance = sum(values[name] for name in values if name.startswith("C_thoracic_aorta_"))
    length = model.vessel("thoracic_aorta").properties.length_m
    speed = length / math.sqrt(inductance * capacitance)
    f = params["max_harmonic"] * params["heart_rate"]
    assert n == math.ceil(params["compartments_per_wavelength"] * length * f / speed)
    assert compartments.count(model.with_options(compartments=2), "thoracic_aorta") == 2 * n


def test_bed_r1_is_the_characteristic_impedance(model):
    """A bed that ends its vessel: R1 = sqrt(L / C) of the vessel's last compartment, read from the
    deck (the ladder's first inductor, rho l / A, and twice the outlet's half capacitor); l_inf by
    hand; R1 + R2 = the bed's R1 + R2 x scale."""
    values = _deck_values(model)
    bed = next(b for b in model.data.beds if b.name == "r_renal_bed")
    n = compartments.count(model, "r_renal")
    area = model.vessel("r_renal").properties.area_m2
    conv = units.convention("consistent")
    assert values[f"L_r_renal_{n}"] == pytest.approx(
        conv.henry(1050 * model.vessel("r_renal").properties.length_m / n / area), rel=1e-6)
    assert values["R_r_renal_bed_1"] == pytest.approx(math.sqrt(values[f"L_r_renal_{n}"] / (2 * values[f"C_r_renal_{n}"])),
                                                      rel=1e-9)
    scale = model.data.parameters["bed_resistance_scale"].value
    assert values["R_r_renal_bed_1"] + values["R_r_renal_bed_2"] == pytest.approx(
        conv.ohm((bed.r1_pa_s_per_m3 + bed.r2_pa_s_per_m3) * scale), rel=1e-12)


def test_elastance_curve_peaks_at_ees(model):
    e = model.data.elastance["left"]
    t = np.linspace(0, model.period_s, 20001)
    curve = heart.elastance_mmhg_per_ml(t, e, model.period_s)
    assert curve.max() == pytest.approx(units.elastance_si_to_mmhg_per_ml(e.ees_pa_per_m3), rel=1e-9)
    assert curve[0] == pytest.approx(units.elastance_si_to_mmhg_per_ml(e.emin_pa_per_m3), rel=1e-9)


@pytest.mark.simulator
def test_ventricle_pressure_is_elastance_times_volume(model, solved):
    """The deck's B sources against the formula P = E(t) (V - V0), on the simulated beat."""
    t = solved.beats.time_s
    # the kept beats start at a beat boundary of the simulation
    for chamber, node in (("left", "left_ventricle"), ("right", "right_ventricle")):
        e = model.data.elastance[chamber]
        p = solved.pressure_mmhg(node, beats="all")
        v = solved.volume_ml(node, beats="all")
        expected = heart.elastance_mmhg_per_ml(t, e, model.period_s) * (v - e.v0_m3 * 1e6)
        assert np.max(np.abs(p - expected)) < 0.01 * np.max(p)


@pytest.mark.simulator
@pytest.mark.parametrize("band", BANDS, ids=[b.name for b in BANDS])
def test_target(solved, band):
    value = physiology.value(solved.summary, band.name)
    assert band.met(value), f"{band.name} = {value} outside [{band.low}, {band.high}] ({band.source})"


@pytest.mark.simulator
def test_flow_shares_within_their_band(solved):
    rows = physiology.share_rows(solved.summary, solved.model.data.flow_groups)
    assert len(rows) == 14
    outside = [(g, round(s, 2), r) for g, s, r, ok in rows if not ok]
    assert not outside, outside


@pytest.mark.simulator
def test_incisura_and_steady_state(solved):
    s = solved.summary
    assert s["steady_state"] is True
    assert s["incisura"]["depth_mmhg"] is not None and s["incisura"]["depth_mmhg"] >= 0.1
    # the notch comes after the end of ejection's start and before the beat's end
    assert 0.15 < s["incisura"]["time_s"] < 0.5


@pytest.mark.simulator
def test_converged_in_compartments_and_time_step(solved_once):
    study = verification.physiological_convergence()
    assert max(study["change"].values()) <= verification.CONVERGENCE_TOL_MMHG, study["change"]
    doc = (ROOT / "docs" / "verification.md").read_text()
    for line in verification.physiological_convergence_lines(study)[6:]:
        if line:
            assert line in doc, f"docs/verification.md is stale (make verification): {line}"


@pytest.mark.simulator
def test_physiology_doc_matches_fresh_run(solved, solved_once):
    paper = hs.simulate(hs.Model.default())
    fresh = physiology.report(solved, BANDS, paper.summary, physiology.run_variants(solved.model))
    committed = (ROOT / "docs" / "physiology.md").read_text()
    assert committed == fresh, "docs/physiology.md differs from a fresh run: run 'make physiology'"


def test_bad_bed_file_names_the_vessel(tmp_path):
    import shutil

    data = tmp_path / "data"
    shutil.copytree(ROOT / "data", data)
    edit(data / "physiological" / "beds.csv", "r_renal_bed,r_renal,", "r_renal_bed,r_renl,")
    with pytest.raises(hs.InputError) as e:
        hs.Model.load(data, overlay=data / "physiological", convention="consistent")
    text = str(e.value)
    assert "beds.csv, row 13, column 'attach_to': unknown vessel (did you mean 'r_renal'?) (value 'r_renl')" in text
    assert "terminal vessel 'r_renal' has no bed" not in text  # one problem, said once


def test_elastance_file_errors_are_named(tmp_path):
    import shutil

    data = tmp_path / "data"
    shutil.copytree(ROOT / "data", data)
    text = (data / "physiological" / "elastance.csv").read_text()
    (data / "physiological" / "elastance.csv").write_text(text.replace("left,Emin,", "left,Emni,", 1))
    with pytest.raises(hs.InputError) as e:
        hs.Model.load(data, overlay=data / "physiological", convention="consistent")
    assert "column 'parameter': unknown parameter (did you mean 'Emin'?) (value 'Emni')" in str(e.value)


@pytest.mark.simulator
def test_make_simulate_model_physiological_writes_the_set(tmp_path, capsys):
    from generator import cli
    import json

    require_ngspice()
    out = tmp_path / "results"
    assert cli.main(["simulate", "--model", "physiological", "--results", str(out)]) == 0
    printed = capsys.readouterr().out
    # its own key table: beside its target bands, not the paper's numbers
    assert "target band" in printed and "115-125 / 65-75" in printed and "paper" not in printed.splitlines()[0]
    s = json.loads((out / "summary.json").read_text())
    assert s["model"] == "physiological" and s["convention"] == "consistent" and s["steady_state"] is True
    for name in ("summary.json", "waveforms.csv", "deck.cir", "ngspice.log", "pv_loop.png", "aortic_root.png",
                 "paths.png", "flow_shares.png", "ascending_aorta.png"):
        assert (out / name).stat().st_size > 0, name
    # the published deck starts from the periodic state: ngspice runs it from any folder
    import subprocess

    proc = subprocess.run(["ngspice", "-b", "-r", str(tmp_path / "o.raw"), str(out / "deck.cir")], cwd=tmp_path,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:]
    # a person reads its comments: none longer than the variant's limit (issue 22: up to 2 391 characters)
    long = [line for line in (out / "deck.cir").read_text().splitlines()
            if line.startswith("*") and len(line) > hs.Model.physiological().variant.deck_comment_limit]
    assert not long, long[0][:200]


def test_young_tsai_coefficient_by_hand(model):
    """Kt rho / (2 A0^2) (A0/A1 - 1)^2 for a 90 % area stenosis of the internal carotid, in the deck."""
    from generator.io.files import number

    sten = model.with_stenosis("r_int_carotid", 90)
    a0 = sten.vessel("r_int_carotid").properties.area_m2
    k = 1.52 * 1050 / (2 * a0 ** 2) * (1 / 0.1 - 1) ** 2
    assert vessel_block.young_tsai_coefficient(sten.vessel("r_int_carotid"), sten.data) == pytest.approx(k, rel=1e-9)
    assert vessel_block.young_tsai_coefficient(model.vessel("r_int_carotid"), model.data) == 0.0  # no stenosis, no loss
    c, _ = assemble.build(sten, state={})
    conv = units.convention("consistent")
    card = next(e for e in c.elements() if e.name == "B_r_int_carotid_stenosis")
    assert card.expr == (f"V={number(conv.volt_per_pa * k / conv.amp_per_si ** 2)}"
                         "*abs(i(V_r_int_carotid_stenosis))*i(V_r_int_carotid_stenosis)")


@pytest.mark.simulator
def test_young_tsai_loss_lowers_the_flow_of_a_tight_stenosis(model):
    import dataclasses

    require_ngspice()
    sten = model.with_stenosis("r_int_carotid", 90)
    params = dict(sten.data.parameters)
    params["stenosis_kt"] = dataclasses.replace(params["stenosis_kt"], value=0.0)
    linear = dataclasses.replace(sten, data=dataclasses.replace(sten.data, parameters=params))
    q_yt = hs.simulate(sten).summary["terminal_bed_flow_ml_s"]["r_int_carotid"]
    q_lin = hs.simulate(linear).summary["terminal_bed_flow_ml_s"]["r_int_carotid"]
    # by hand: k = 1.52 rho / (2 A0^2) (1/0.1 - 1)^2 = 8.1e13 Pa s^2/m^6; at the mean flow, about 3.4 ml/s,
    # k Q^2 = 930 Pa = 7 mmHg against the bed's drop of about 100 mmHg: the flow falls by some 7 % more
    assert 0.85 * q_lin < q_yt < 0.98 * q_lin, (q_yt, q_lin)


def test_side_branch_beds_keep_their_own_r1_and_sit_along_their_vessel(model):
    """A bed ending its vessel takes the vessel's Zc as R1; a side branch keeps beds.csv's R1 (x the
    scale) and sits at the compartment boundary nearest its attach_fraction."""
    c, layout = assemble.build(model, state={})
    values = {e.name: e for e in c.elements()}
    scale = model.data.parameters["bed_resistance_scale"].value
    conv = units.convention("consistent")
    for name in ("r_vertebral_bed", "trunk_1_bed", "trunk_4_bed", "r_internal_iliac_bed", "r_thigh_bed",
                 "r_ant_tibial_branches_bed"):
        bed = next(b for b in model.data.beds if b.name == name)
        assert values[f"R_{name}_1"].value == pytest.approx(conv.ohm(bed.r1_pa_s_per_m3 * scale), rel=1e-12)
        assert values[f"R_{name}_1"].value + values[f"R_{name}_2"].value == pytest.approx(
            conv.ohm((bed.r1_pa_s_per_m3 + bed.r2_pa_s_per_m3) * scale), rel=1e-12)
    # the vessel is cut where the branch leaves: a compartment boundary at exactly its fraction, at any count
    for extra in (1, 2, 3):
        m = model.with_options(compartments=extra)
        n = compartments.count(m, "r_common_iliac")
        edges = compartments.compartment_bounds(m.data, m.vessel("r_common_iliac"), n)
        k = edges.index(next(b.attach_fraction for b in m.data.beds if b.name == "r_internal_iliac_bed"))
        c2, _ = assemble.build(m, state={})
        assert next(e for e in c2.elements() if e.name == "V_r_internal_iliac_bed").nodes[0] == f"r_common_iliac_{k}"
        assert len(edges) == n + 1 and edges[0] == 0.0 and edges[-1] == 1.0
    n = compartments.count(model, "r_femoral")
    edges = compartments.compartment_bounds(model.data, model.vessel("r_femoral"), n)
    assert values["V_r_thigh_bed"].nodes[0] == f"r_femoral_{edges.index(0.5)}"
    assert values["V_r_vertebral_bed"].nodes[0] == "brachiocephalic_out"
    assert values["V_trunk_4_bed"].nodes[0] == "thoracic_aorta_out"  # at the outlet, beside coeliac and aorta
    one = model.with_options(compartments_for={"r_femoral": 1})  # no inner node: the outlet
    c1, _ = assemble.build(one, state={})
    assert next(e for e in c1.elements() if e.name == "V_r_thigh_bed").nodes[0] == "r_femoral_out"


def test_wave_speed_file_sets_the_modulus(model):
    """wave_speeds.csv: the circuit's own speed length / sqrt(L C) of each row is the file's."""
    import csv

    rows = {r["vessel"]: float(r["wave_speed_m_s"]) for r in csv.DictReader(open(ROOT / "data/physiological/wave_speeds.csv"))}
    for name, c in rows.items():
        v = next(x for x in model.data.vessels if x.properties.vessel == name)
        assert compartments.wave_speed_m_s(model.data, v) == pytest.approx(c, rel=1e-9), name


def test_tapered_vessel_compartments_follow_the_taper(model):
    """The iliac (pwdb, 0.638 -> 0.344 cm2): each compartment integrates its own piece, so R rises and
    C falls downstream; the pieces add up to the whole vessel."""
    v = model.vessel("r_common_iliac")
    assert v.properties.taper_area_ratio == pytest.approx(0.3436 / 0.6382, rel=1e-6)
    parts = compartments.vessel_parts(model.data, v, 4)
    assert all(a.r_pa_s_per_m3 < b.r_pa_s_per_m3 for a, b in zip(parts, parts[1:]))
    assert all(a.c_m3_per_pa > b.c_m3_per_pa for a, b in zip(parts, parts[1:]))
    whole = compartments.vessel_rlc(model.data, v)
    assert sum(p.r_pa_s_per_m3 for p in parts) == pytest.approx(whole.r_pa_s_per_m3, rel=1e-9)
    assert sum(p.c_m3_per_pa for p in parts) == pytest.approx(whole.c_m3_per_pa, rel=1e-9)


def test_deck_shows_the_choices_and_the_walls(model):
    from generator.model.options import Experiment

    text = assemble.deck(model, Experiment(), ROOT / "netlists")
    assert "inertance: womersley (Womersley's, at 1.219 Hz); viscous loss: womersley" in text
    assert "Kelvin-Voigt wall (arteries): relaxation time" in text
    assert "R_asc_aorta_1_x" in text and "L_asc_aorta_1_x" in text  # the R || L ladder


def test_wall_and_choice_file_errors_are_named(tmp_path):
    import shutil

    data = tmp_path / "data"
    shutil.copytree(ROOT / "data", data)
    walls = (data / "physiological" / "walls.csv").read_text()
    (data / "physiological" / "walls.csv").write_text(walls.replace("asc_aorta brachiocephalic", "asc_aorta asc_aorta "
                                                                    "brachiocephalc", 1))
    choices = (data / "physiological" / "choices.csv").read_text()
    (data / "physiological" / "choices.csv").write_text(choices.replace("inertance,womersley", "inertance,formula2"))
    with pytest.raises(hs.InputError) as e:
        hs.Model.load(data, overlay=data / "physiological", convention="consistent")
    text = str(e.value)
    assert "walls.csv, row 1, column 'vessels': unknown vessel (did you mean 'brachiocephalic'?) (value 'brachiocephalc')" in text
    assert "vessel 'asc_aorta' is in two wall classes (first on row 1)" in text
    assert "Womersley's viscous loss needs Womersley's inertance" in text
    (data / "physiological" / "walls.csv").write_text(walls.replace(" brachiocephalic", "", 1))
    with pytest.raises(hs.InputError, match="walls.csv, column 'vessels': vessels in no wall class: brachiocephalic"):
        hs.Model.load(data, overlay=data / "physiological", convention="consistent")


def test_artery_flow_file_errors_are_named(tmp_path):
    text = (ROOT / "data" / "physiological" / "artery_flows.csv").read_text()
    bad = tmp_path / "artery_flows.csv"
    bad.write_text(text.replace("common_carotid,6.92", "common_carotd,6.92", 1).replace(",yes,\"238.84", ",maybe,\"238.84"))
    with pytest.raises(hs.InputError) as e:
        physiology.load_artery_flows(bad)
    text = str(e.value)
    assert "row 1, column 'artery': unknown artery (did you mean 'common_carotid'?) (value 'common_carotd')" in text
    assert "row 2, column 'stays_forward': stays_forward is 'yes' or blank (not measured) (value 'maybe')" in text


def test_the_tree_figure_draws_the_root_bands_and_the_femoral_limit_from_the_targets(monkeypatch, tmp_path):
    from generator.results import plots

    import dataclasses

    kept = []
    monkeypatch.setattr(plots, "save_figure", lambda fig, path: kept.append(fig) or path)
    moved = [dataclasses.replace(b, low=b.low + 1, high=b.high + 2, fit_value=b.fit_value + 1) for b in BANDS]
    monkeypatch.setattr(physiology, "load_targets", lambda path=None: moved)  # the figure follows the file
    entry = {"systolic_mmhg": 118.0, "diastolic_mmhg": 70.0, "mean_mmhg": 90.0}
    physiology.tree_figure({"tree_pressure_mmhg": {physiology.ROOT_SITE: entry, "common_femoral": entry}},
                           tmp_path / "tree.png")
    ax = kept[0].axes[0]
    bands = {b.name: b for b in moved}
    shaded = sorted(tuple(round(y, 6) for y in p.get_bbox().get_points()[:, 1]) for p in ax.patches)
    assert shaded == sorted((bands[n].low, bands[n].high) for n in ("aortic_root_systolic_mmhg", "aortic_root_diastolic_mmhg"))
    limit = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    assert [line.get_ydata()[0] for line in limit] == [118.0 + bands["femoral_minus_root_systolic_mmhg"].high]
    kept[0].canvas.draw()
    r = kept[0].canvas.get_renderer()
    assert not ax.get_legend().get_window_extent(r).overlaps(ax.get_window_extent(r))  # beside the bars
