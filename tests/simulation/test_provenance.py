"""Every results set, comparison and sweep carries the fingerprint of what made it
(generator.model.provenance): deterministic, and naming what differs between two."""

import hashlib
import json
import shutil

import pytest

import generator as hs
from generator.model import provenance
from generator.model.model import Model
from conftest import ROOT
from simulators import require_ngspice


def test_a_fingerprint_names_the_data_file_the_change_and_the_option_that_differ(tmp_path):
    data = tmp_path / "data"
    shutil.copytree(ROOT / "data", data)
    before = Model.load(data).fingerprint(backend="ngspice")
    assert before == Model.load(data).fingerprint(backend="ngspice")  # deterministic: no time in it
    assert before["data"]["blocks"]["sha256"] == hashlib.sha256((data / "blocks.csv").read_bytes()).hexdigest()
    # a copy elsewhere with the same content is the same data
    shutil.copytree(data, tmp_path / "copy")
    assert Model.load(tmp_path / "copy").fingerprint(backend="ngspice")["digest"] == before["digest"]
    text = (data / "blocks.csv").read_text()
    (data / "blocks.csv").write_text(text.replace("\n", "\n", 1) + "\n")  # a byte more: another file
    edited = Model.load(data).fingerprint(backend="ngspice")
    assert provenance.differences(before, edited) == [f"data file {data / 'blocks.csv'} changed"]
    m = Model.load(tmp_path / "copy")
    assert provenance.differences(m.fingerprint(), m.with_heart_rate(1.3).fingerprint()) == [
        "model changes [] vs ['heart rate 1.3 Hz (was 1.219)']"]
    assert provenance.differences(m.fingerprint(backend="ngspice"),
                                  m.with_options(convention="consistent").fingerprint(backend="pyspice")) == [
        'convention "paper" vs "consistent"', 'backend "ngspice" vs "pyspice"']
    # a model whose data were changed in the program (not through a with_* change): its content differs
    import dataclasses

    denser = dataclasses.replace(m, data=dataclasses.replace(m.data, density_kg_m3=m.data.density_kg_m3 * 1.01))
    assert provenance.differences(m.fingerprint(), denser.fingerprint()) == [
        "the model's content (its data as checked) differs"]
    # the physiological overlay's own files are read, and so fingerprinted
    phys = Model.physiological().fingerprint()
    assert phys["data"]["beds"]["file"] == "physiological/beds.csv" and "elastance" in phys["data"]


@pytest.mark.simulator
def test_a_results_set_comparison_and_sweep_carry_their_fingerprints(tmp_path):
    require_ngspice()
    base = hs.Model.default()
    sol = hs.simulate(base)
    sol.save(tmp_path / "a", figures=False)
    hs.simulate(base).save(tmp_path / "b", figures=False)
    prov = (tmp_path / "a" / "provenance.json").read_text()
    assert prov == (tmp_path / "b" / "provenance.json").read_text()  # same inputs, same bytes
    fp = json.loads(prov)
    assert fp == provenance.written(sol.fingerprint) and fp["run"]["steps_per_beat"] == sol.summary["steps_per_beat"]
    assert fp["run"]["backend"] == "ngspice" and fp["run"]["start"] == "stored periodic state"
    assert fp["data"]["vessels"]["sha256"] == hashlib.sha256((ROOT / "data" / "vessels.csv").read_bytes()).hexdigest()
    manifest = (tmp_path / "a" / "MANIFEST.txt").read_text()
    assert f"fingerprint: {fp['digest']} (provenance.json)" in manifest
    assert manifest.count("  provenance.json\n") == 1  # listed with its SHA-256: a tampered one is caught
    c = hs.compare(base, base.with_stiffening(1.5))
    c.save(tmp_path / "c", figures=False)
    both = json.loads((tmp_path / "c" / "provenance.json").read_text())
    assert both["base"] == provenance.written(sol.fingerprint) and both["scenario"]["model"]["changes"] == ["stiffening x 1.5 of every vessel"]
    s = hs.sweep(base, "heart_rate_hz", [1.1, 9.0])
    s.save(tmp_path / "s")
    swept = json.loads((tmp_path / "s" / "provenance.json").read_text())
    assert swept["common"]["data"] == fp["data"] and swept["parameters"] == ["heart_rate_hz"]
    assert swept["each"][0]["model"]["changes"] == ["heart rate 1.1 Hz (was 1.219)"] and swept["each"][1] is None


def test_a_fingerprint_holds_the_diode_library_and_names_it_when_it_changed():
    fp = Model.default().fingerprint()
    library = fp["data"]["diode_library"]
    assert library["file"] == "diodes.lib" and library["path"] == str(ROOT / "models" / "diodes.lib")
    assert library["sha256"] == hashlib.sha256((ROOT / "models" / "diodes.lib").read_bytes()).hexdigest()
    other = json.loads(json.dumps(fp))
    other["data"]["diode_library"]["sha256"] = "0" * 64
    assert provenance.differences(fp, other) == [f"data file {provenance._shown(library['path'])} changed"]
    assert provenance.digest(other) != fp["digest"]
