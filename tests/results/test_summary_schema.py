"""summary.schema.json (JSON Schema, draft 2020-12) ships in the package, describes every summary.json field of
both models, names the same fields as docs/summary-schema.md, and refuses a broken summary (issue 22)."""

import copy
import json
import tomllib
import re

import pytest
from jsonschema import Draft202012Validator

import generator as hs
import summary_schema
from conftest import ROOT
from generator import resources
from generator.results import metrics
from generator.simulation import summary


@pytest.fixture(scope="module")
def documents():
    """summary.json of each model as written, from a synthetic beat of its circuit (no simulator)."""
    return {name: json.loads(metrics.summary_json(summary._synthetic_summary(model)))
            for name, model in (("paper", hs.Model.default()), ("physiological", hs.Model.physiological()))}


def test_the_schema_is_draft_2020_12_and_package_data():
    schema = json.loads(resources.SUMMARY_SCHEMA.read_text())
    assert schema["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(schema)
    assert resources.SUMMARY_SCHEMA.parent.parent == resources.PACKAGE_DIR  # generator/schemas/, in the wheel too
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert "schemas/*.json" in package_data["generator"]


def test_every_field_of_both_models_is_described_with_its_type(documents):
    schema = summary_schema.SCHEMA
    for name, doc in documents.items():
        assert summary_schema.problems(doc) == [], name
        assert set(doc) <= set(schema["properties"]), set(doc) - set(schema["properties"])
    # the physiological model writes every one but not_in_this_tree (a tree without some of Table 1's sites)
    assert set(documents["physiological"]) == set(schema["properties"]) - {"not_in_this_tree"}
    # what both write is required, but the carotid-femoral PWV, which a tree without its two vessels lacks (--data)
    assert set(schema["required"]) == set(documents["paper"]) - {"pwv_cf_m_s", "pwv_cf_path_m", "pwv_cf_delay_s",
                                                                  "pwv_cf_sites"}
    for key, spec in schema["properties"].items():
        assert spec.get("description"), key
    units = {"_mmhg": "mmHg", "_ml_s": "ml/s", "_ml": "ml", "_hz": "Hz", "_m_s": "m/s"}
    for key, spec in schema["properties"].items():
        for suffix, unit in units.items():
            if key.endswith(suffix):
                assert unit in spec["description"], (key, spec["description"])
                break


def test_a_broken_summary_fails_validation(documents):
    doc = documents["physiological"]
    for broken, where in ((lambda d: d.pop("aorta_systolic_mmhg"), "'aorta_systolic_mmhg' is a required property"),
                          (lambda d: d.__setitem__("steady_state", "yes"), "steady_state: 'yes' is not of type 'boolean'"),
                          (lambda d: d.__setitem__("aorta_systolic_mmhg", "120"), "aorta_systolic_mmhg: '120' is not valid"),
                          (lambda d: d["valves"]["aortic"].pop("net_volume_ml"), "valves.aortic: 'net_volume_ml' is a required"),
                          (lambda d: d.__setitem__("pwv_cf_ms", 7.0), "Additional properties are not allowed ('pwv_cf_ms'"),
                          (lambda d: d["vessels"]["asc_aorta"].__setitem__("node", 3), "vessels.asc_aorta.node: 3 is not of type")):
        d = copy.deepcopy(doc)
        broken(d)
        found = summary_schema.problems(d)
        assert any(where in p for p in found), (where, found)


def test_a_test_that_writes_a_broken_summary_is_caught():
    """conftest.py's writer check: metrics.summary_json validates what it writes, for every test."""
    assert metrics.summary_json.__name__ == "summary_json" and metrics.summary_json.__module__ == "summary_schema"
    summary_schema.STATE["problems"].clear()
    metrics.summary_json({"model": "paper", "aorta_systolic_mmhg": 120.0})
    caught, summary_schema.STATE["problems"][:] = list(summary_schema.STATE["problems"]), []
    assert len(caught) == 1 and "'aorta_diastolic_mmhg' is a required property" in caught[0]


def test_the_schema_and_docs_summary_schema_md_name_the_same_fields():
    text = (ROOT / "docs" / "summary-schema.md").read_text().split("## `waveforms.csv`")[0]  # the summary.json table
    named = set()
    for line in text.splitlines():
        if line.startswith("| `"):
            named |= {re.split(r"[.<]", key)[0] for key in re.findall(r"`([^`]+)`", line.split(" | ")[0])}
    assert named == set(summary_schema.SCHEMA["properties"]), (named ^ set(summary_schema.SCHEMA["properties"]))
    assert "generator/schemas/summary.schema.json" in text


def test_a_set_written_by_a_subprocess_is_checked_when_its_manifest_vouches_for_it(tmp_path, documents):
    """What conftest.py checks in results/ after each test: the sets their manifests vouch for."""
    import hashlib
    import time

    good, broken, edited = (tmp_path / n for n in ("good", "broken", "edited"))
    for folder, doc in ((good, documents["paper"]), (broken, {"model": "paper"}), (edited, {"model": "paper"})):
        folder.mkdir()
        text = json.dumps(doc)
        (folder / "summary.json").write_text(text)
        digest = hashlib.sha256(text.encode()).hexdigest() if folder != edited else "0" * 64  # a test's edit
        (folder / "MANIFEST.txt").write_text(f"hemospice results set\nfiles (SHA-256):\n{digest}  summary.json\n")
    found = summary_schema.vouched_summaries(tmp_path, time.time() - 60)
    assert sorted(p.parent.name for p in found) == ["broken", "good"]
    problems = summary_schema.check_files(found)
    assert len(problems) == 1 and problems[0].startswith(f"{broken / 'summary.json'}: (top): 'amplification_mmhg' is a required")


def test_the_check_after_a_test_never_opens_a_fifo(tmp_path):
    """A test that put a FIFO where summary.json goes (tests/cli/test_tampered_results.py) hung the check."""
    import os
    import time

    folder = tmp_path / "set"
    folder.mkdir()
    os.mkfifo(folder / "summary.json")
    (folder / "MANIFEST.txt").write_text("files (SHA-256):\n")
    os.mkfifo(tmp_path / "MANIFEST.txt")
    (tmp_path / "summary.json").write_text("{}")
    assert summary_schema.vouched_summaries(tmp_path, time.time() - 60) == []
