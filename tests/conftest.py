"""Shared fixtures: the default data set, and a copy of data/ that a test may corrupt."""

from __future__ import annotations

import csv
import io
import shutil
from pathlib import Path

import pytest

from generator.model import data

ROOT = Path(__file__).resolve().parent.parent


_GUARDED = ("ngspice_path", "libngspice_path", "gnucap_path")
_ORIGINAL: dict = {}


def pytest_runtest_setup(item):
    """Tests without the ``simulator`` marker may not start a simulator (simulators.py). Set
    here, before any fixture of the test is made (module and session fixtures included)."""
    import simulators
    from generator.run import engines

    marked = item.get_closest_marker("simulator") is not None
    simulators.MARKED["now"] = marked
    if not _ORIGINAL:
        _ORIGINAL.update({name: getattr(engines, name) for name in _GUARDED})
    for name in _GUARDED:
        setattr(engines, name, _ORIGINAL[name] if marked else _refuse)


def _refuse(*args, **kwargs):
    pytest.fail("this test runs a simulator but lacks @pytest.mark.simulator")


@pytest.fixture(scope="session", autouse=True)
def _summaries_checked_as_written():
    """Every summary written in this process is validated against summary.schema.json (summary_schema.py)."""
    import summary_schema
    from generator.results import metrics

    writer = metrics.summary_json
    metrics.summary_json = summary_schema.checking(writer)
    yield
    metrics.summary_json = writer


@pytest.fixture(autouse=True)
def _summaries_conform():
    """After each test: the summaries it wrote conform to the schema (and the repository's results/, when a
    subprocess wrote a set there that its manifest vouches for)."""
    import time

    import summary_schema

    start, state = time.time() - 1, summary_schema.STATE
    yield
    found, state["problems"] = list(state["problems"]), []
    found += summary_schema.check_files(summary_schema.vouched_summaries(ROOT / "results", start))
    if found:
        pytest.fail("summary.json does not conform to generator/schemas/summary.schema.json: " + " | ".join(found[:3]))


@pytest.fixture(scope="session")
def dataset() -> data.DataSet:
    return data.load()


@pytest.fixture
def data_copy(tmp_path: Path) -> Path:
    """A private copy of data/ for tests that break a file."""
    dst = tmp_path / "data"
    shutil.copytree(data.DATA_DIR, dst)
    return dst


def edit(path: Path, old: str, new: str, count: int = 1) -> None:
    text = path.read_text()
    assert old in text, f"{old!r} not in {path}"
    path.write_text(text.replace(old, new, count))


@pytest.fixture(scope="session")
def validation_runs(dataset):
    """The validation matrix (both conventions x default and paper valves, LV sweeps), run once."""
    from simulators import require_ngspice

    from generator.reports import validate

    require_ngspice()
    return validate.run(dataset)


def load_problems(data_dir: Path) -> str:
    """The InputError text of loading ``data_dir`` (a test that expects problems)."""
    from generator.errors import InputError

    with pytest.raises(InputError) as info:
        data.load(data_dir)
    return str(info.value)


def rewrite_column(path: Path, column: str, values) -> None:
    """Every row's ``column`` of a CSV file set to ``values`` in turn (a test that plants values)."""
    rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    for i, row in enumerate(rows):
        row[column] = values[i % len(values)]
    out = io.StringIO()
    w = csv.DictWriter(out, fieldnames=list(rows[0]), lineterminator="\n")
    w.writeheader()
    w.writerows(rows)
    path.write_text(out.getvalue(), encoding="utf-8")
