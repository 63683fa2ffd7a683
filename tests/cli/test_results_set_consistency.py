"""A results set agrees with itself (issue 21, adversarial pass C): what ``Solution.save`` writes, ``summarise``
and ``plot`` read (one cap for both, refused before anything is written), and MANIFEST.txt's head (its
fingerprint line, model and steady-state lines) is checked against provenance.json and summary.json."""

import hashlib
import json
import shutil

import pytest

import generator as hs
from generator import cli
from generator.model import provenance
from generator.simulation import set_format

pytestmark = pytest.mark.simulator


@pytest.fixture(scope="module")
def saved(tmp_path_factory):
    base = tmp_path_factory.mktemp("sets")
    sol = hs.simulate(hs.Model.default(), steps_per_beat=50)
    changed = hs.simulate(hs.Model.default().with_heart_rate(1.3), steps_per_beat=50)
    sol.save(base / "a", figures=False)
    changed.save(base / "b", figures=False)
    for name in ("a", "b"):
        (base / name / ".lock").unlink(missing_ok=True)
    return base, sol


def copy(base, name, tmp_path):
    return shutil.copytree(base / name, tmp_path / name)


def rehash(folder, name):
    """What an adversary does after replacing a file: its line in MANIFEST.txt fixed to match."""
    manifest = folder / "MANIFEST.txt"
    lines = [f"{hashlib.sha256((folder / name).read_bytes()).hexdigest()}  {name}" if line.endswith(f"  {name}")
             else line for line in manifest.read_text().splitlines()]
    manifest.write_text("\n".join(lines) + "\n")


def summarise(folder, capsys):
    code = cli.main(["summarise", "--results", str(folder)])
    return code, capsys.readouterr().err


def test_save_refuses_a_waveform_file_summarise_would_refuse(saved, tmp_path, monkeypatch, capsys):
    _, sol = saved
    from generator.results import sites

    size = len(sites.to_csv(sol.beats, sol.layout).encode())  # the named sites, as save writes them by default
    monkeypatch.setitem(set_format.MAX_READ_BYTES, "waveforms.csv", size - 1)
    with pytest.raises(hs.HemospiceError) as err:
        sol.save(tmp_path / "big", figures=False)
    assert str(err.value).startswith(f"waveforms.csv would be {size} bytes, more than the {size - 1} bytes "
                                     "'hemospice summarise' and 'plot' read")
    assert "nothing was written: simulate again with fewer steps per beat (--steps-per-beat" in str(err.value)
    assert not (tmp_path / "big").exists() or not any((tmp_path / "big").iterdir())
    monkeypatch.setitem(set_format.MAX_READ_BYTES, "waveforms.csv", size)  # the same cap: written and read
    sol.save(tmp_path / "fits", figures=False)
    assert summarise(tmp_path / "fits", capsys)[0] == 0


def test_an_unedited_set_and_one_with_model_changes_are_summarised(saved, capsys):
    base, _ = saved
    assert "model change: heart rate" in (base / "b" / "MANIFEST.txt").read_text()
    assert summarise(base / "a", capsys)[0] == 0
    assert summarise(base / "b", capsys)[0] == 0


@pytest.mark.parametrize("old, new, said", [
    ("fingerprint: ", "fingerprint: 0000000000000000 (provenance.json)\nx", "is not the fingerprint"),
    ("model: paper,", "model: physiological,", "its head line 'model: physiological, convention paper"),
    (" beats\nfiles", " beats; and 99 more\nfiles", "beats; and 99 more' does not agree with summary.json"),
    ("steps per beat 50", "steps per beat 4000", "its head line 'model: paper, convention paper, valve set"),
])
def test_an_edited_manifest_head_is_refused(saved, tmp_path, capsys, old, new, said):
    folder = copy(saved[0], "a", tmp_path)
    manifest = folder / "MANIFEST.txt"
    text = manifest.read_text()
    if old == "fingerprint: ":
        head, rest = text.split("fingerprint: ", 1)
        text = head + new.split("x")[0] + rest.split("\n", 1)[1]
    else:
        assert old in text
        text = text.replace(old, new, 1)
    manifest.write_text(text)
    code, err = summarise(folder, capsys)
    assert code == 2
    assert said in err and "run 'hemospice simulate' again" in err


def test_another_runs_provenance_is_refused(saved, tmp_path, capsys):
    folder = copy(saved[0], "a", tmp_path)
    shutil.copyfile(saved[0] / "b" / "provenance.json", folder / "provenance.json")
    rehash(folder, "provenance.json")
    code, err = summarise(folder, capsys)
    assert code == 2
    digest = provenance.digest(json.loads((folder / "provenance.json").read_text()))
    assert "provenance.json is not the fingerprint" in err and "the set mixes two runs" in err
    assert f"(its digest is {digest}, the manifest's line says '" in err


def test_a_set_whose_provenance_was_deleted_is_refused(saved, tmp_path, capsys):
    folder = copy(saved[0], "a", tmp_path)
    (folder / "provenance.json").unlink()
    manifest = folder / "MANIFEST.txt"
    manifest.write_text("".join(line for line in manifest.read_text().splitlines(True)
                                if not line.endswith("  provenance.json\n")))
    code, err = summarise(folder, capsys)
    assert code == 2
    assert "names a fingerprint ('" in err and "but does not list provenance.json" in err


def test_a_set_from_before_provenance_is_read_and_its_head_still_checked(saved, tmp_path, capsys):
    folder = copy(saved[0], "a", tmp_path)
    (folder / "provenance.json").unlink()
    manifest = folder / "MANIFEST.txt"
    old = "".join(line for line in manifest.read_text().splitlines(True)
                  if not line.endswith("  provenance.json\n") and not line.startswith("fingerprint: "))
    manifest.write_text(old)  # what 0.2.0 wrote before provenance.json
    assert summarise(folder, capsys)[0] == 0
    manifest.write_text(old.replace("model: paper,", "model: physiological,"))
    code, err = summarise(folder, capsys)
    assert code == 2 and "its head line 'model: physiological, convention paper" in err


def test_provenance_lists_the_diode_library_as_the_manifest_does(saved, tmp_path, capsys):
    """provenance.json named every data file but not diodes.lib, which MANIFEST.txt lists and the deck includes:
    it names it with its SHA-256, and a set whose library was swapped (its manifest line fixed) is refused."""
    folder = copy(saved[0], "a", tmp_path)
    library = json.loads((folder / "provenance.json").read_text())["data"]["diode_library"]
    sha = hashlib.sha256((provenance.resources.DIODE_LIBRARY).read_bytes()).hexdigest()
    assert library == {"file": "diodes.lib", "sha256": sha}  # as the data files are listed (no path)
    assert f"{sha}  diodes.lib\n" in (folder / "MANIFEST.txt").read_text()
    assert summarise(folder, capsys)[0] == 0
    (folder / "diodes.lib").write_text((folder / "diodes.lib").read_text() + "* another library\n")
    rehash(folder, "diodes.lib")
    code, err = summarise(folder, capsys)
    assert code == 2 and "diodes.lib is not the diode library the run used" in err and sha[:16] in err
    manifest = folder / "MANIFEST.txt"
    manifest.write_text("".join(line for line in manifest.read_text().splitlines(True)
                                if not line.endswith("  diodes.lib\n")))
    code, err = summarise(folder, capsys)
    assert code == 2 and "does not list diodes.lib, the diode library provenance.json names" in err
