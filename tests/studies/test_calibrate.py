"""What a calibration writes into the data files: the fitted values with one provenance sentence a cell,
however often it runs (each ``calibrate --write`` once appended its sentence again)."""

import dataclasses
import shutil

from conftest import ROOT
from generator.model import data
from generator.studies import calibrate, physio_fit


def test_with_provenance_replaces_every_earlier_calibration_sentence():
    source = ("a measured value; R calibrated to the paper's targets (old) by `hemospice calibrate`; "
              "R1 and R2 calibrated to the physiological targets (x) by y (matched to the reference share)")
    assert calibrate.with_provenance(source, "NEW") == "a measured value; NEW"
    assert calibrate.with_provenance("a measured value", "NEW") == "a measured value; NEW"


def _sources(path) -> list[str]:
    import csv

    return [r["source"] for r in csv.DictReader(path.open())]


def test_writing_the_paper_fit_twice_leaves_one_sentence_a_cell(data_copy):
    ds = data.load(data_copy)
    theta = calibrate.current(ds)
    calibrate.write(ds, theta, data_copy)
    once = {p.name: p.read_text() for p in data_copy.glob("*.csv")}
    calibrate.write(data.load(data_copy), theta, data_copy)
    assert {p.name: p.read_text() for p in data_copy.glob("*.csv")} == once  # a second write changes nothing
    for name in ("blocks.csv", "ventricle_sources.csv", "model.csv"):
        assert all(s.count(calibrate.PROVENANCE) <= 1 for s in _sources(data_copy / name)), name
    assert sum(calibrate.PROVENANCE in s for s in _sources(data_copy / "blocks.csv")) == 6  # the six fitted blocks


def test_writing_the_physiological_fit_twice_leaves_one_sentence_a_cell(tmp_path):
    folder = tmp_path / "data"
    shutil.copytree(ROOT / "data", folder)
    overlay = folder / "physiological"
    ds = data.load(folder, overlay=overlay)
    bed = ds.beds[0]
    changed = dataclasses.replace(ds, beds=(dataclasses.replace(bed, r1_pa_s_per_m3=bed.r1_pa_s_per_m3 * 1.01),)
                                  + ds.beds[1:])
    for _ in range(2):
        physio_fit.write(changed, overlay)
    for name in ("beds.csv", "model.csv", "elastance.csv", "blocks.csv", "wave_speeds.csv"):
        sources = _sources(overlay / name)
        assert all(s.count(physio_fit.PROVENANCE) <= 1 for s in sources), name
        assert all(s.count("(matched to the reference share)") <= 1 for s in sources), name
    first = _sources(overlay / "beds.csv")[0]
    assert first.endswith(f"; R1 and R2 {physio_fit.PROVENANCE} (matched to the reference share)")
    assert "R1 and R2 R1 and R2" not in first
