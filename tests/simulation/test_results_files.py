"""What a results set holds for a person and for another machine (issue 22): a deck that runs wherever
the folder is copied (diodes.lib beside it, included by its own name), and waveforms.csv in named
sites with units (every node on request), which ``plot`` reads back."""

import re
import shutil
import subprocess

import numpy as np
import pytest

import generator as hs
from generator import cli, resources
from generator.errors import HemospiceError, InputError
from generator.netlist import assemble
from generator.results import sites
from generator.results.waveforms import Waveforms
from generator.simulation import results_set
from simulators import require_ngspice

LABEL = re.compile(r"[a-z0-9_]+( (inlet|outlet|valve))? (pressure \(mmHg\)|flow \(ml/s\)|inflow \(ml/s\)|volume \(ml\))")


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    require_ngspice()
    base = tmp_path_factory.mktemp("sets")
    sol = hs.simulate(hs.Model.default(), steps_per_beat=60)
    sol.save(base / "sites")
    sol.save(base / "all", figures=False, waveforms="all")
    assert cli.main(["simulate", "--steps-per-beat", "60", "--no-figures", "--waveforms", "all", "--results",
                     str(base / "cli")]) == 0
    return base, sol


@pytest.mark.simulator
def test_a_results_deck_runs_when_its_folder_is_copied_three_folders_deeper(saved, tmp_path):
    base, _ = saved
    deep = shutil.copytree(base / "sites", tmp_path / "a" / "b" / "c" / "results")
    deck = (deep / "deck.cir").read_text()
    assert ".include diodes.lib" in deck.splitlines()
    assert (deep / "diodes.lib").read_bytes() == resources.DIODE_LIBRARY.read_bytes()
    assert "  diodes.lib\n" in (deep / "MANIFEST.txt").read_text()  # listed with its SHA-256
    run = subprocess.run(["ngspice", "-b", "-r", str(tmp_path / "out.raw"), str(deep / "deck.cir")], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-500:]
    assert "Could not find include file" not in run.stdout + run.stderr
    assert (tmp_path / "out.raw").stat().st_size > 100_000  # the transient ran


@pytest.mark.simulator
def test_sol_deck_writes_the_deck_with_its_library(saved, tmp_path):
    _, sol = saved
    text = sol.deck(tmp_path / "mine")
    assert (tmp_path / "mine" / "deck.cir").read_text() == text and ".include diodes.lib" in text
    assert (tmp_path / "mine" / "diodes.lib").is_file()
    assert sol.deck() == text  # the text alone: the same wherever it goes


@pytest.mark.simulator
def test_waveforms_csv_names_sites_and_units(saved):
    base, sol = saved
    header = (base / "sites" / "waveforms.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "time (s)"
    assert all(LABEL.fullmatch(h) for h in header[1:]), [h for h in header[1:] if not LABEL.fullmatch(h)][:3]
    for wanted in ("asc_aorta inlet pressure (mmHg)", "asc_aorta outlet pressure (mmHg)", "r_femoral inlet flow (ml/s)",
                   "r_femoral outlet flow (ml/s)", "left_ventricle volume (ml)", "aortic valve flow (ml/s)",
                   "right_atrium pressure (mmHg)", "arterioles pressure (mmHg)"):
        assert wanted in header, wanted
    assert not any(":" in h for h in header) and len(header) == len(set(header))
    w = results_set.load(base / "sites").waveforms(sol.layout)  # mapped back to the nodes a figure reads
    np.testing.assert_allclose(w.pressure(sol.layout.vessel_node["asc_aorta"]),
                               sol.beats.pressure(sol.layout.vessel_node["asc_aorta"]), rtol=1e-5)
    np.testing.assert_allclose(w.pressure("aortic_root"), sol.beats.pressure("aortic_root"), rtol=1e-5)
    np.testing.assert_allclose(w.time_s, sol.beats.time_s, rtol=1e-8)


@pytest.mark.simulator
def test_every_node_on_request_and_plot_reads_both(saved, tmp_path):
    base, sol = saved
    header = (base / "all" / "waveforms.csv").read_text().splitlines()[0].split(",")
    assert header == ["time_s"] + sorted(sol.beats.series)
    assert (base / "cli" / "waveforms.csv").read_text().splitlines()[0].split(",") == header  # simulate --waveforms all
    for name in ("sites", "all"):
        folder = shutil.copytree(base / name, tmp_path / name)
        for png in folder.glob("*.png"):
            png.unlink()
        assert cli.main(["plot", str(folder)]) == 0
        assert (folder / "pressure_path.png").stat().st_size > 0
    with pytest.raises(InputError, match="unknown choice of waveforms"):
        sol.save(tmp_path / "x", waveforms="every")


def test_named_sites_of_the_physiological_model_map_back_to_its_nodes():
    """No simulator: the columns of a built circuit, each site's four (vessels) or two (beds) quantities."""
    model = hs.Model.physiological()
    circuit, layout = assemble.build(model, state={})
    pairs = sites.columns(layout)
    labels = [label for label, _ in pairs]
    assert len(labels) == len(set(labels))
    # the chambers' pressures and volumes, 4 heart nodes, 4 valves; 4 a vessel, 2 a bed; 5 venous and lung blocks
    assert len(labels) == 12 + 4 * len(model.vessel_names) + 2 * len(model.data.beds) + 5
    assert "pulm_veins pressure (mmHg)" in labels and "veins_1 pressure (mmHg)" in labels
    nodes = set(circuit.nodes())
    elements = {e.name for e in circuit.elements()}
    for label, key in pairs:
        kind, name = key.split(":")
        assert name in (nodes if kind == "pressure" else elements if kind == "flow" else sites.CHAMBERS), label
    known = dict(pairs)
    assert known["asc_aorta inlet pressure (mmHg)"] == "pressure:aortic_root"
    assert known["r_femoral outlet flow (ml/s)"] == "flow:L_r_femoral_8"
    assert known["r_radial_bed inflow (ml/s)"] == "flow:V_r_radial_bed"
    text = "time (s),asc_aorta outlet pressure (mmHg),left_ventricle volume (ml)\n0,80,120\n0.5,120,60\n1,80,120\n"
    w = sites.internal(Waveforms.from_csv(text), layout)
    assert w.pressure("asc_aorta_out").tolist() == [80.0, 120.0, 80.0] and w["volume:left_ventricle"][1] == 60.0
    with pytest.raises(HemospiceError, match="column 'asc_aorta middle pressure \\(mmHg\\)' is no named site"):
        sites.internal(Waveforms.from_csv(text.replace("outlet", "middle")), layout)
    with pytest.raises(HemospiceError, match="first column must be time_s or 'time \\(s\\)'"):
        Waveforms.from_csv(text.replace("time (s)", "time"))
