"""Provenance that cannot mix: a cohort's parts carry the fingerprint of what made them; a resume of a
changed study is refused and names the change, a part of another run is run again, and the progress
line counts failed and unsteady subjects as the summary does."""

import json
import shutil

import pytest

from generator import cli
from generator.errors import InputError
from generator.model import provenance, variants
from generator.model.model import Model
from generator.run import executor
from generator.studies import cohort, cohort_parts
from conftest import ROOT
from simulators import require_ngspice

TINY = """name = "tiny"
model = "paper"
subjects = {n}
seed = {seed}
chunk_subjects = 1
[[parameter]]
path = "heart_rate_hz"
distribution = "uniform"
low = 1.0
high = 1.4
source = "assumed, for a test"
"""


def tiny(folder, n=2, seed=7):
    folder.mkdir(parents=True, exist_ok=True)
    f = folder / "c.toml"
    f.write_text(TINY.format(n=n, seed=seed))
    return f


def _from_copy(monkeypatch, data):
    """Every named model read from the copy ``data`` of the shipped data folder."""
    monkeypatch.setattr(Model, "named", classmethod(lambda cls, name, **o: cls.of_variant(variants.named(name),
                                                                                          data, **o)))


def _edit_arteriole_resistance(blocks_csv):
    lines = blocks_csv.read_text().splitlines(keepends=True)
    header = lines[0].rstrip("\n").split(",")
    col = header.index("r_pa_s_per_ml")
    for k, line in enumerate(lines):
        cells = line.split(",")
        if cells[0] == "arterioles":
            cells[col] = repr(float(cells[col]) * 1.2)
            lines[k] = ",".join(cells)
    blocks_csv.write_text("".join(lines))


@pytest.mark.simulator
def test_a_resume_after_a_data_file_changed_is_refused_and_names_the_file(tmp_path, monkeypatch):
    require_ngspice()
    data = tmp_path / "data"
    shutil.copytree(ROOT / "data", data)
    _from_copy(monkeypatch, data)
    f = tiny(tmp_path)
    out = tmp_path / "out"
    cohort.run(f, out, figures=False)
    (out / "parts" / "chunk-00001.parquet").unlink()  # as if the first run had been stopped after one subject
    _edit_arteriole_resistance(data / "blocks.csv")  # a calibrate --write between the runs
    with pytest.raises(InputError) as err:
        cohort.run(f, out, figures=False)
    msg = str(err.value)
    assert f"(then vs now: data file {data / 'blocks.csv'} changed)" in msg, msg
    assert "resuming would mix them with this run's; write this cohort elsewhere (--results) or remove" in msg
    assert "vessels.csv" not in msg  # only what changed is named
    assert not (out / "parts" / "chunk-00001.parquet").exists()  # nothing run of the new data
    # the CLI: the same words, exit 2 (bad input)
    assert cli.main(["cohort", str(f), "--results", str(out), "--jobs", "1", "--no-figures"]) == 2


@pytest.mark.simulator
def test_a_part_of_a_seed_8_run_in_a_seed_7_folder_is_run_again_and_said_why(tmp_path, capsys):
    require_ngspice()
    f7, f8 = tiny(tmp_path / "s7", seed=7), tiny(tmp_path / "s8", seed=8)
    seven = cohort.run(f7, tmp_path / "r7", figures=False)
    eight = cohort.run(f8, tmp_path / "r8", figures=False)
    assert seven.rows[0]["heart_rate_hz"] != eight.rows[0]["heart_rate_hz"]
    shutil.copy(tmp_path / "r8" / "parts" / "chunk-00000.parquet", tmp_path / "r7" / "parts" / "chunk-00000.parquet")
    again = cohort.run(f7, tmp_path / "r7", figures=False)
    assert cohort.same_table(again.rows, seven.rows)  # subject 0 of seed 7, not of seed 8
    assert again.recomputed == ("chunk-00000.parquet run again (then vs now): seed 8 vs 7; made by another study "
                                "(its cohort file, data, options or code)",)
    # the part written again is seed 7's; a third run reuses both parts and says nothing
    third = cohort.run(f7, tmp_path / "r7", figures=False)
    assert third.recomputed == () and cohort.same_table(third.rows, seven.rows)
    # the CLI says which part it ran again, and why
    shutil.copy(tmp_path / "r8" / "parts" / "chunk-00000.parquet", tmp_path / "r7" / "parts" / "chunk-00000.parquet")
    assert cli.main(["cohort", str(f7), "--results", str(tmp_path / "r7"), "--jobs", "1", "--no-figures"]) == 0
    assert "hemospice: chunk-00000.parquet run again (then vs now): seed 8 vs 7" in capsys.readouterr().err
    # the whole run's provenance: the study's fingerprint and each part's draws
    prov = json.loads((tmp_path / "r7" / "provenance.json").read_text())
    assert prov["study"]["cohort"]["seed"] == 7 and [p["subjects"] for p in prov["parts"]] == [[0], [1]]
    assert prov["study"]["data"]["blocks"]["file"] == "blocks.csv"


def test_a_stamp_of_another_seed_or_of_an_earlier_hemospice_is_refused_by_name(tmp_path):
    base = Model.named("paper")
    seven = cohort_parts.study_fingerprint(base, TINY.format(n=2, seed=7), 7, 1, cohort.COHORT_METRICS)
    eight = cohort_parts.study_fingerprint(base, TINY.format(n=2, seed=8), 8, 1, cohort.COHORT_METRICS)
    assert provenance.differences(eight, seven) == ["cohort file changed", "seed 8 vs 7"]
    assert provenance.differences(seven, seven) == []
    # deterministic: the same study, the same fingerprint
    assert cohort_parts.study_fingerprint(Model.named("paper"), TINY.format(n=2, seed=7), 7, 1,
                                          cohort.COHORT_METRICS) == seven
    parts = tmp_path / "parts"
    parts.mkdir()
    cohort_parts.Parts(parts, eight)
    with pytest.raises(InputError, match=r"holds chunks of another cohort file, data, options or hemospice \(then "
                                         r"vs now: cohort file changed; seed 8 vs 7\)"):
        cohort_parts.Parts(parts, seven)
    (parts / "COHORT").write_text("0123456789abcdef\n")  # the stamp of hemospice before fingerprints
    with pytest.raises(InputError, match=r"its parts carry no fingerprint \(written by an earlier hemospice\)"):
        cohort_parts.Parts(parts, seven)
    (parts / "COHORT").write_text("[" * 100_000)  # nested past any parser: a RecursionError, exit 3, before
    with pytest.raises(InputError, match=r"its parts carry no fingerprint"):
        cohort_parts.Parts(parts, seven)


def test_a_stored_fingerprint_names_no_folder(tmp_path):
    """provenance.json and the cohort stamp held each data file's absolute path: the same inputs in two
    checkouts gave two texts. Now the same bytes; a difference still names the file."""
    texts = []
    for name in ("one", "two"):
        shutil.copytree(ROOT / "data", tmp_path / name)
        texts.append(provenance.text(Model.load(tmp_path / name).fingerprint(backend="ngspice")))
    assert texts[0] == texts[1] and str(tmp_path) not in texts[0] and '"file": "blocks.csv"' in texts[0]
    stored = json.loads(texts[0])
    (tmp_path / "two" / "blocks.csv").write_text((tmp_path / "two" / "blocks.csv").read_text() + "\n")
    now = Model.load(tmp_path / "two").fingerprint(backend="ngspice")
    assert any(d.startswith("data file ") and d.endswith("blocks.csv changed") for d in
               provenance.differences(stored, now))


def test_the_progress_line_counts_unsteady_subjects_apart_as_the_summary_does(monkeypatch, capsys):
    class Unsteady:
        summary = {"aorta_mean_mmhg": 90.0, "steady_state": False, "max_beat_change_mmhg": 3.0}

    monkeypatch.setattr(cohort, "simulate", lambda m: Unsteady())
    subjects = [{"subject": i, "heart_rate_hz": 1.2} for i in range(3)]
    rows = cohort.run_subjects("paper", subjects, 1, "x", None, executor.LocalExecutor(1), progress=True,
                               metrics=("aorta_mean_mmhg",))
    assert [r["error"] for r in rows] == [cohort.UNSTEADY] * 3
    err = capsys.readouterr().err
    assert "3/3 done, 0 failed, 3 unsteady, 0 no circulation, 0 remaining" in err, err


def test_a_subject_that_is_no_circulation_is_marked_counted_and_exits_5(monkeypatch, capsys, tmp_path):
    """Cohort subjects were judged for the steady state only: one that is no circulation went into the
    table (and a Sobol index) unmarked. Now its row says so (plausible false, error 'no circulation: ...'),
    the progress and summary lines count it, and the command exits 5 as simulate does."""
    from generator.simulation import plausibility

    low = plausibility.Check("min_pressure_mmhg", -98.0, "at least", -5.0, "mmHg", "left_atrium")
    steady = plausibility.Check("steady_state", 0.1, "at most", 1.0, "of its tolerance")

    class NoCirculation:
        summary = {"steady_state": True, "max_beat_change_mmhg": 0.01, "plausibility": plausibility.entry([low, steady])}
    for path in cohort.COHORT_METRICS:  # every metric a cohort keeps, 90
        node, *parents = NoCirculation.summary, *path.split(".")[:-1]
        for part in parents:
            node = node.setdefault(part, {})
        node[path.split(".")[-1]] = 90.0

    monkeypatch.setattr(cohort, "simulate", lambda m: NoCirculation())
    subjects = [{"subject": i, "heart_rate_hz": 1.2} for i in range(2)]
    rows = cohort.run_subjects("paper", subjects, 1, "x", None, executor.LocalExecutor(1), progress=True,
                               metrics=("aorta_mean_mmhg",))
    assert [r["plausible"] for r in rows] == [False, False]
    assert rows[0]["error"] == f"no circulation: {low.text()}" and cohort.is_no_circulation(rows[0])
    assert "2/2 done, 0 failed, 0 unsteady, 2 no circulation, 0 remaining" in capsys.readouterr().err
    assert cli.main(["cohort", str(tiny(tmp_path)), "--results", str(tmp_path / "out")]) == 5
    assert "0 failed, 0 without a periodic steady state (their last beat kept), 2 no circulation" in \
        capsys.readouterr().out


def _set_column(part, column, value):
    """``part``'s rows with ``column`` set to ``value``, its metadata (the fingerprint) kept."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pq.read_table(part)
    rows = [{**r, column: value} for r in table.to_pylist()]
    edited = pa.Table.from_pylist(rows, schema=table.schema).replace_schema_metadata(table.schema.metadata)
    pq.write_table(edited, part)


@pytest.mark.simulator
def test_a_part_whose_rows_were_edited_after_they_were_written_is_run_again_and_said_why(tmp_path, capsys):
    require_ngspice()
    f = tiny(tmp_path)
    out = tmp_path / "out"
    first = cohort.run(f, out, figures=False)
    part = out / "parts" / "chunk-00001.parquet"
    _set_column(part, "aorta_mean_mmhg", 999.0)
    again = cohort.run(f, out, figures=False)
    assert again.recomputed == ("chunk-00001.parquet run again: its rows were changed after they were written",)
    assert 999.0 not in [r["aorta_mean_mmhg"] for r in again.rows]
    assert cohort.same_table(again.rows, first.rows)
    # its timing column is no part of the hash: the same subjects' rows reuse as they are
    _set_column(part, "wall_s", 123.0)
    assert cohort.run(f, out, figures=False).recomputed == ()
    # the CLI says which part it ran again, and why; exit 0
    _set_column(part, "aorta_mean_mmhg", 999.0)
    assert cli.main(["cohort", str(f), "--results", str(out), "--jobs", "1", "--no-figures"]) == 0
    assert ("hemospice: chunk-00001.parquet run again: its rows were changed after they were written"
            in capsys.readouterr().err)


@pytest.mark.simulator
def test_a_part_without_a_hash_of_its_rows_is_run_again_and_said_why(tmp_path):
    require_ngspice()
    import pyarrow.parquet as pq

    f = tiny(tmp_path)
    out = tmp_path / "out"
    cohort.run(f, out, figures=False)
    part = out / "parts" / "chunk-00000.parquet"
    table = pq.read_table(part)
    meta = json.loads(table.schema.metadata[cohort_parts.META_KEY])
    assert meta["rows_sha256"] == cohort_parts.rows_sha256(table.to_pylist())
    del meta["rows_sha256"]  # as an earlier hemospice wrote it
    pq.write_table(table.replace_schema_metadata({cohort_parts.META_KEY: json.dumps(meta).encode()}), part)
    assert cohort.run(f, out, figures=False).recomputed == (
        "chunk-00000.parquet run again (then vs now): it carries no hash of its rows (written by an earlier hemospice)",)
