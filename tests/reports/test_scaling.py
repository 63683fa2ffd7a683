"""The vessel-count scaling of docs/benchmark.md: its trees, its section, and that generation's memory
grows linearly with the vessel count (a ratio of peak resident sets, no time)."""

import sys

import pytest

from generator.model import data
from generator.model.tables.tree import MAX_DEPTH
from generator.reports import scaling


@pytest.mark.parametrize("shape", scaling.SHAPES)
def test_synthetic_trees_have_the_asked_size_within_the_depth_limit(shape, tmp_path):
    tree = scaling.synthetic_tree(tmp_path / shape, 36 + 2 * MAX_DEPTH, shape)
    ds = data.load(vessels=tree / "vessels.csv", topology=tree / "topology.csv")
    assert len(ds.vessels) == 36 + 2 * MAX_DEPTH
    parent = {v.name: v.parent for v in ds.vessels}

    def depth(name):
        d = 0
        while name:
            d, name = d + 1, parent[name]
        return d

    deepest = max(depth(v) for v in parent)
    assert deepest == (MAX_DEPTH if shape == "deep" else depth(scaling.GRAFT) + 11)  # a binary tree of 2000: 11 deep


def test_the_section_is_rewritten_between_its_markers_only():
    rows = [{"shape": s, "vessels": n, "nodes": 2 * n, "generate_s": n / 1000, "generate_mib": 60 + n / 100,
             "dc_s": n / 1e5, "dc_traced_mib": n / 1e3} for s in scaling.SHAPES for n in (1000, 10000)]
    section = scaling.section(rows, 3)
    assert section.startswith(scaling.BEGIN) and section.endswith(scaling.END)
    assert "wide: generate 1.00, DC solve 1.00, DC memory 1.00" in section
    doc = "# Benchmark\n\nbefore\n"
    once = scaling.rewrite(doc, section)
    assert once == doc + "\n" + section + "\n"
    twice = scaling.rewrite(once + "after\n", scaling.section(rows[:2], 1))
    assert twice.startswith(doc) and twice.endswith(scaling.END + "\nafter\n") and twice.count(scaling.BEGIN) == 1


@pytest.mark.slow
def test_generate_memory_grows_linearly_with_the_vessel_count(tmp_path):
    """20 000 vessels took 3.3 GB: the DC solve's factors filled with the square of the vessel count
    (648 MB at 10 000 vessels, 73 MB at 1 000: a ratio of 8.9). Now its peak resident set at 10 000
    vessels stays below three times that at 1 000 (measured 1.7)."""
    from generator.reports.benchmark import run_measured

    peaks = {}
    for total in (1000, 10000):
        tree = scaling.synthetic_tree(tmp_path / str(total), total, "wide")
        _, peaks[total], code = run_measured([sys.executable, "-m", "generator", "generate", "--vessels",
                                              str(tree / "vessels.csv"), "--topology", str(tree / "topology.csv"),
                                              "--beats", "1", "-o", str(tmp_path / f"{total}.cir")])
        assert code == 0
    assert peaks[10000] < 3 * peaks[1000], peaks
