"""The netlist generator: exact text, element counts, checks, valve sets, committed decks."""

import re
import subprocess
from collections import Counter

import pytest

from conftest import ROOT
from generator import cli
from generator.errors import CircuitError, InputError
from generator.model import data
from generator.model.model import Model
from generator.model.options import Experiment, Options
from generator.netlist import assemble
from generator.netlist import circuit
from generator.netlist import compartments
from generator.netlist import text as netlist
from generator.netlist.circuit import Circuit, Element, Section
from simulators import gnucap_or_skip, require_ngspice


TWO = ROOT / "tests" / "data" / "two_vessels"


def build(ds, **kw):
    exp = kw.pop("experiment", Experiment())
    c, layout = assemble.build(Model(ds, Options(**kw)), exp)
    circuit.check(c)
    return c, layout


def test_two_vessel_deck_matches_hand_written_file():
    ds = data.load(TWO)
    c, layout = assemble.build(Model(ds), Experiment(beats=1, steps_per_beat=100), state={})
    state = {e.name: (-2.0 if e.name in layout.ventricle_cap.values() else 10.0 if e.kind == "C" else 0.001)
             for e in c.elements() if e.kind in "CL"}
    c = assemble.with_state(c, state)
    circuit.check(c)
    expected = (ROOT / "tests" / "expected" / "two_vessels.cir").read_text()
    assert netlist.write(c) == expected


@pytest.mark.parametrize("n", [1, 3])
def test_element_count_of_full_model(dataset, n):
    c, _ = build(dataset, compartments=n)
    kinds = Counter(e.kind for e in c.elements())
    # vessels: R, L, C per compartment. Blocks: 9 with R and C (arterioles, capillaries,
    # veins_1, veins_2, right_atrium, pulm_arteries, pulm_capillaries, pulm_veins, left_atrium),
    # 3 of them with L (veins_1, veins_2, pulm_arteries); ventricles: 1 C and 1 PWL source each;
    # valves: 1 flow meter each; diodes: SD41 x3 (D), 120NQ045 subcircuit x1 (X) in the default set;
    # the two valve-fed compartments (ascending aorta, pulmonary arteries) have one more C (pi-section).
    assert kinds == {"R": 36 * n + 9, "L": 36 * n + 3, "C": 36 * n + 9 + 2 + 2, "V": 2 + 4, "D": 3, "X": 1}


def test_names_carry_the_vessel(dataset):
    c, layout = build(dataset)
    names = {e.name for e in c.elements()}
    assert {"R_asc_aorta_1", "L_asc_aorta_1", "C_asc_aorta_1", "R_l_femoral_1", "C_arterioles"} <= names
    r = next(e for e in c.elements() if e.name == "R_asc_aorta_1")
    assert r.nodes == ("aortic_root", "asc_aorta_1_mid")
    assert layout.vessel_node["asc_aorta"] == "asc_aorta_out"
    # terminal vessels drain into the arteriole block
    for v in dataset.terminal_vessels():
        assert next(e for e in c.elements() if e.name == f"L_{v}_1").nodes[1] == "arterioles_in"


def test_valve_sets(dataset):
    models = lambda vs: {e.name: e.model for e in build(dataset, valve_set=vs)[0].elements() if e.kind in "DX"}
    assert models("paper") == {"D_aortic": "SD41", "D_mitral": "SD41", "X_tricuspid": "D120NQ045",
                               "X_pulmonary": "QSCH5545"}
    assert models("default") == {"D_aortic": "SD41", "D_mitral": "SD41", "X_tricuspid": "D120NQ045",
                                 "D_pulmonary": "SD41"}
    assert set(models("ideal").values()) == {"VALVE_IDEAL"}
    with pytest.raises(InputError, match=r"unknown valve set \(did you mean 'paper'\?\)"):
        build(dataset, valve_set="papr")


def test_every_valve_model_is_in_the_library():
    lib = (ROOT / "models" / "diodes.lib").read_text()
    defined = set(re.findall(r"^\.(?:model|subckt)\s+(\S+)", lib, flags=re.M | re.I))
    assert set(data.VALVE_MODELS) <= defined


def test_paper_and_consistent_decks_differ_only_in_inductors_labels_and_step(dataset):
    # the step differs by design: Paper.steps_per_beat (variants.py)
    a = netlist.write(build(dataset, convention="paper")[0]).splitlines()
    b = netlist.write(build(dataset, convention="consistent")[0]).splitlines()
    assert len(a) == len(b)
    for x, y in zip(a, b):  # and the initial state: each convention starts from its own periodic state
        x, y = re.sub(r" IC=\S+$", "", x), re.sub(r" IC=\S+$", "", y)
        if x != y:
            assert x.startswith(("L_", "*", ".tran", ".ic", "+ v(")), (x, y)


def test_deck_is_portable_syntax(dataset):
    text = netlist.write(build(dataset)[0])
    lines = text.splitlines()
    assert lines[0].startswith("*") and lines[-1] == ".end"
    dot_cards = {l.split()[0].lower() for l in lines if l.startswith(".")}
    assert dot_cards == {".include", ".options", ".ic", ".tran", ".end"}
    assert ".control" not in text.lower() and "r=" not in text.lower() and "repeat" not in text.lower()
    assert re.search(r"^\.tran .* uic$", text, flags=re.M)


def _tiny(elements, uic=True):
    return Circuit("* t", [], [], [Section("s", [], elements)], (1e-3, 1e-2, 1e-3), uic=uic)


def test_check_names_dangling_and_floating_nodes():
    c = _tiny([Element("V1", ("a", "0"), 1.0), Element("R1", ("a", "b"), 1.0), Element("R2", ("b", "c"), 1.0),
               Element("R3", ("x", "y"), 1.0), Element("R4", ("y", "x"), 1.0)])
    with pytest.raises(CircuitError) as info:
        circuit.check(c)
    msg = str(info.value)
    assert "dangling nodes (one element terminal only): c" in msg
    assert "nodes not connected to ground at all: x, y" in msg


def test_check_values_and_duplicate_names():
    c = _tiny([Element("V1", ("a", "0"), 1.0), Element("R1", ("a", "0"), 0.0), Element("r1", ("a", "0"), 1.0),
               Element("C1", ("a", "0"), float("inf"), ic=0.0)])
    with pytest.raises(CircuitError) as info:
        circuit.check(c)
    msg = str(info.value)
    assert "element R1: value 0.0 must be positive and finite" in msg
    assert "duplicate element name 'r1' (SPICE ignores case; also 'R1')" in msg
    assert "element C1: value inf must be positive and finite" in msg


def test_check_capacitive_island_needs_initial_state():
    island = [Element("V1", ("a", "0"), 1.0), Element("C1", ("a", "b"), 1e-6), Element("R1", ("b", "c"), 1.0),
              Element("C2", ("c", "0"), 1e-6)]
    with pytest.raises(CircuitError, match=r"no DC path to ground and no initial state \(capacitors without "
                                           r"an initial condition: C1, C2\) for nodes: b, c"):
        circuit.check(_tiny(island))
    with_ic = [Element(e.name, e.nodes, e.value, ic=0.0 if e.kind == "C" else None) for e in island]
    circuit.check(_tiny(with_ic))
    with pytest.raises(CircuitError, match=r"analysis does not use uic"):
        circuit.check(_tiny(with_ic, uic=False))


def test_generated_netlist_passes_checks_for_split_vessels(dataset):
    c, _ = build(dataset, compartments=2, compartments_for=(("thoracic_aorta", 5),))
    assert sum(1 for e in c.elements() if e.name.startswith("C_thoracic_aorta_")) == 5


def test_committed_netlists_are_fresh(dataset):
    stale = []
    models = {"paper": Model(dataset, Options(convention="paper")),
              "consistent": Model(dataset, Options(convention="consistent")), "physiological": Model.physiological()}
    for name, model in models.items():
        path = cli.default_netlist_path(name)
        fresh = cli.netlist_text(model, Experiment(), path)
        if not path.exists() or path.read_text() != fresh:
            stale.append(str(path))
    assert not stale, f"stale netlists (run 'make netlists'): {stale}"


def test_generate_is_byte_identical(tmp_path):
    a, b = tmp_path / "a.cir", tmp_path / "b.cir"
    assert cli.main(["generate", "-o", str(a)]) == 0
    assert cli.main(["generate", "-o", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()


def test_a_deck_generated_elsewhere_has_the_library_beside_it_and_the_committed_ones_keep_theirs(tmp_path, capsys):
    """`generate -o some/dir/deck.cir` included the shipped library by its path relative to the deck (into
    site-packages, installed): the deck includes diodes.lib by its name and a copy lies beside it, as in a
    results set; the decks of the checkout's netlists/ still include ../models/diodes.lib, byte for byte."""
    out = tmp_path / "some" / "dir" / "deck.cir"
    assert cli.main(["generate", "-o", str(out)]) == 0
    assert capsys.readouterr().out == f"wrote {out} (with diodes.lib beside it)\n"
    assert re.findall(r"^\.include .*$", out.read_text(), flags=re.M) == [".include diodes.lib"]
    assert (out.parent / "diodes.lib").read_bytes() == (ROOT / "models" / "diodes.lib").read_bytes()
    committed = ROOT / "netlists" / "hemospice_paper.cir"
    assert assemble.deck_files(Model.default(), Experiment(), committed) == {committed: committed.read_text()}
    in_models = assemble.deck_files(Model.default(), Experiment(), ROOT / "models" / "deck.cir")
    assert list(in_models) == [ROOT / "models" / "deck.cir"]  # beside the shipped library itself: no copy
    # a diodes.lib of someone else's beside the deck: refused, nothing written
    other = tmp_path / "other"
    other.mkdir()
    (other / "diodes.lib").write_text(".model D D\n")
    assert cli.main(["generate", "-o", str(other / "deck.cir")]) == 2
    err = capsys.readouterr().err
    assert f"refusing to write {other / 'diodes.lib'}: it exists and is not a diode library hemospice wrote" in err
    assert not (other / "deck.cir").exists() and (other / "diodes.lib").read_text() == ".model D D\n"


@pytest.mark.simulator
@pytest.mark.parametrize("name", ["hemospice_paper.cir", "hemospice_consistent.cir", "hemospice_physiological.cir"])
def test_committed_netlist_runs_in_ngspice_from_any_folder(name, tmp_path):
    ngspice = require_ngspice()
    deck = ROOT / "netlists" / name
    proc = subprocess.run([ngspice, "-b", "-r", str(tmp_path / "out.raw"), str(deck)], cwd=tmp_path,
                          capture_output=True, text=True, timeout=120)
    output = proc.stdout + proc.stderr
    assert proc.returncode == 0, output
    errors = [l for l in output.splitlines() if re.search(r"error|warning", l, re.I)]
    assert not errors, errors
    assert (tmp_path / "out.raw").stat().st_size > 1_000_000


# gnucap ignores three diode parameters, and the .ic card (it starts those nodes at 0 V)
KNOWN_GNUCAP = re.compile(r"bad parameter (IKF|ISR|NR) ignored|(ic): no match")


@pytest.mark.simulator
@pytest.mark.parametrize("name", ["hemospice_paper.cir", "hemospice_consistent.cir"])
def test_gnucap_reads_committed_netlist(name, tmp_path):
    gnucap = gnucap_or_skip()
    deck = ROOT / "netlists" / name
    # gnucap resolves .include against its working directory: run it from netlists/
    proc = subprocess.run([gnucap, "-b", deck.name], cwd=deck.parent, capture_output=True, text=True,
                          timeout=300)
    lines = (proc.stdout + proc.stderr).splitlines()
    complaints = [l for l in lines if "?" in l or "rror" in l]
    unknown = [l for l in complaints if not KNOWN_GNUCAP.search(l)]
    assert not unknown, unknown
    assert {m.group(1) or m.group(2) for m in map(KNOWN_GNUCAP.search, complaints)} == {"IKF", "ISR", "NR", "ic"}


def test_free_text_reaches_only_single_comment_lines(data_copy):
    hostile = '"x\n.control\nshell touch /tmp/pwned\n.endc\n.include /etc/passwd; \u00e9"'
    text = (data_copy / "blocks.csv").read_text().replace(
        "paper section 2.1: 72 kOhm and 1.4 uF (1 kOhm = 1 Pa s/ml; Table 1's 1 uF = 0.001 ml/Pa); no L given",
        hostile)
    (data_copy / "blocks.csv").write_text(text)
    ds = data.load(data_copy)
    deck = netlist.write(build(ds)[0])
    line = next(l for l in deck.splitlines() if "shell touch" in l)
    assert line.startswith("* source: x?.control?shell touch /tmp/pwned?.endc?.include /etc/passwd; ?")
    cards = [l for l in deck.splitlines() if l.startswith(".")]
    assert cards[:2] == [".include ../models/diodes.lib", ".options method=gear abstol=7.500615758e-11"]
    assert cards[-1] == ".end"
    assert [c.split()[0] for c in cards[2:-1]] == [".ic", ".tran"]


@pytest.mark.slow
def test_the_largest_compartment_count_generates(tmp_path):
    """--compartments 1000 (36 000 compartments) asked for 86.9 GiB with a dense initial-state
    solve; sparse, it generates (measured: 1.7 s, 178 MB resident; README)."""
    out = tmp_path / "big.cir"
    assert cli.main(["generate", "--compartments", "1000", "-o", str(out)]) == 0
    assert out.read_text().count("\nL_thoracic_aorta_") == 1000


def _deck_elements(model: Model) -> list[str]:
    """The deck's element lines (comments left out: they echo the data whether an element uses it or not)."""
    return [line for line in assemble.deck(model, Experiment(), ROOT / "netlists").splitlines()
            if line and not line.startswith("*")]


@pytest.mark.parametrize("name", ["paper", "physiological"])
def test_with_block_takes_exactly_the_block_columns_the_deck_uses(name):
    """Each column of each block row changed in the data itself (past with_block): the deck's elements
    change exactly for the columns ``Variant.block_columns_used`` names, and with_block refuses the others
    (the paper model's ventricle R and L and arteriole L changed nothing; issue 21)."""
    import dataclasses

    model = Model.default() if name == "paper" else Model.physiological()
    before = _deck_elements(model)
    fields = {"r_pa_s_per_ml": ("r_pa_s_per_m3", 1e6), "l_pa_s2_per_ml": ("l_pa_s2_per_m3", 1e3),
              "c_ml_per_pa": ("c_m3_per_pa", 1e-8)}  # (the SI field, a small value for a zero one)
    seen = set()
    for block, b in model.data.blocks.items():
        used = model.variant.block_columns_used(block)
        for column, (field, small) in fields.items():
            value = getattr(b, field) * 2 or small
            blocks = {**model.data.blocks, block: dataclasses.replace(b, **{field: value})}
            changed = dataclasses.replace(model, data=dataclasses.replace(model.data, blocks=blocks))
            assert (_deck_elements(changed) != before) == (column in used), (block, column)
            if column not in used:
                seen.add((block, column))
                with pytest.raises(InputError, match="would change nothing"):
                    model.with_block(block, **{column: 1e-3})
    if name == "paper":
        assert seen == {("left_ventricle", "r_pa_s_per_ml"), ("left_ventricle", "l_pa_s2_per_ml"),
                        ("right_ventricle", "r_pa_s_per_ml"), ("right_ventricle", "l_pa_s2_per_ml"),
                        ("arterioles", "l_pa_s2_per_ml")}
    else:
        assert seen == set()  # its ventricles are elastances, not blocks; every lumped block is R-L-C
