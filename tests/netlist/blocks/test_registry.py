"""The registry and the variants' loops: every block module registered, every loop step a block,
every variant's block rows the blocks its loop reads, and a loop closed: every node of the
netlist it makes has two ends."""

import importlib
import pkgutil
from pathlib import Path

import pytest

from generator.model import variants
from generator.model.model import Model
from generator.netlist import blocks
from generator.netlist.blocks.base import Block


def test_every_block_class_of_the_package_is_registered_under_its_name():
    found = set()
    for info in pkgutil.iter_modules([str(Path(blocks.__file__).parent)]):
        module = importlib.import_module(f"generator.netlist.blocks.{info.name}")
        for obj in vars(module).values():
            if isinstance(obj, type) and issubclass(obj, Block) and obj is not Block and obj.__module__ == module.__name__:
                found.add(obj.name)
                assert type(blocks.REGISTRY[obj.name]) is obj
    assert found == set(blocks.REGISTRY)


@pytest.mark.parametrize("variant", variants.VARIANTS.values(), ids=lambda v: v.name)
def test_every_step_names_a_block_and_the_block_rows_are_those_it_reads(variant):
    assert all(s.block in blocks.REGISTRY for s in variant.loop)
    read = {s.name for s in variant.loop if s.block in ("lumped", "pwl_ventricle")}
    assert read == set(variant.block_rows)


def test_an_unknown_block_is_named_with_a_suggestion():
    with pytest.raises(Exception, match="unknown block.*lumped"):
        blocks.block("lumpd")


def test_named_models_are_the_variants_identities():
    assert variants.NAMED == {"paper": (variants.PAPER, "paper"), "consistent": (variants.PAPER, "consistent"),
                              "physiological": (variants.PHYSIOLOGICAL, "consistent")}
    assert Model.of_identity("consistent").convention == "consistent"
    assert Model.of_identity("physiological").variant is variants.PHYSIOLOGICAL


@pytest.mark.parametrize("variant", variants.VARIANTS.values(), ids=lambda v: v.name)
def test_each_loop_closes_every_node_has_two_ends(variant):
    """Counted here from the elements (not by circuit.check): a node with one terminal is a dangling wire."""
    from collections import Counter

    from generator.netlist import assemble

    circuit, _ = assemble.build(Model.of_variant(variant), state={})
    ends = Counter(n for e in circuit.elements() for n in e.nodes)
    assert min(ends.values()) >= 2, [n for n, k in ends.items() if k < 2]
    assert ends["0"] > 10 and "aortic_root" in ends and "left_ventricle" in ends
