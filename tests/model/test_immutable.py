"""The model's data are immutable all the way down (issue 21): every way of changing them in place
raises, a model derived earlier keeps its deck, and the only way to a changed model is
``Model.with_*`` (a new, checked model)."""

import copy
import dataclasses
import json
import pickle

import pytest

import generator as hs
from generator.io.frozen import FrozenDict, FrozenList, frozen, thawed
from generator.model import options, variants
from generator.model.data import BLOOD_PARAMETERS
from generator.model.model import CHANGE_RANGES
from generator.model.tables.overlay import ELASTANCE_PARAMETERS
from generator.netlist import assemble
from generator.netlist.text import write

READ_ONLY = r"read-only|immutable"


def deck(model: hs.Model) -> str:
    return write(assemble.build(model)[0])


def _block(d):
    return dataclasses.replace(d.blocks["arterioles"], r_pa_s_per_m3=1.0)


def _parameter(d):
    return dataclasses.replace(d.parameters["heart_rate"], value=40.0)


# every container of a DataSet, each changed the ways a dict (or list) allows
MUTATIONS = {
    "blocks[...] =": lambda d: d.blocks.__setitem__("arterioles", _block(d)),
    "blocks.update": lambda d: d.blocks.update(arterioles=_block(d)),
    "blocks.pop": lambda d: d.blocks.pop("arterioles"),
    "del blocks[...]": lambda d: d.blocks.__delitem__("arterioles"),
    "blocks |=": lambda d: d.blocks.__ior__({"arterioles": _block(d)}),
    "blocks.__init__": lambda d: d.blocks.__init__({"arterioles": _block(d)}) or d.blocks.__setitem__("x", 1),
    "parameters[...] =": lambda d: d.parameters.__setitem__("heart_rate", _parameter(d)),
    "parameters.setdefault": lambda d: d.parameters.setdefault("heart_rate_2", _parameter(d)),
    "parameters.clear": lambda d: d.parameters.clear(),
    "beats[...] =": lambda d: d.beats.__setitem__("left", d.beats["right"]),
    "valve_sets[...][...] =": lambda d: d.valve_sets["default"].__setitem__("aortic", d.valve_sets["default"]["mitral"]),
    "periodic_states[...][...] =": lambda d: next(iter(d.periodic_states.values())).__setitem__("C_asc_aorta", 99.0),
    "files[...] =": lambda d: d.files.__setitem__("blocks", "/elsewhere.csv"),
}


@pytest.mark.parametrize("path", sorted(MUTATIONS))
def test_every_mapping_of_the_data_is_read_only_and_a_derived_model_keeps_its_deck(path):
    base = hs.Model.default()
    derived = base.with_heart_rate(1.2)  # shares the base's blocks, valve sets, periodic states...
    before_base, before_derived = deck(base), deck(derived)
    for model in (base, derived):
        with pytest.raises(TypeError, match=READ_ONLY):
            MUTATIONS[path](model.data)
    assert deck(base) == before_base and deck(derived) == before_derived
    assert derived.heart_rate_hz == pytest.approx(1.2)


def test_the_physiological_overlay_tables_are_read_only():
    model = hs.Model.physiological()
    d = model.data
    elastance = dataclasses.replace(d.elastance["left"], ees_pa_per_m3=1.0)
    wall = next(iter(d.walls.values()))
    for change in (lambda: d.elastance.__setitem__("left", elastance), lambda: d.walls.__setitem__("asc_aorta", wall),
                   lambda: d.walls.pop("asc_aorta"), lambda: d.parameters.__setitem__("bed_resistance_scale", None)):
        with pytest.raises(TypeError, match=READ_ONLY):
            change()
    assert isinstance(d.beds, tuple) and isinstance(d.flow_groups, tuple) and isinstance(d.vessels, tuple)
    assert d.elastance["left"].ees_pa_per_m3 != 1.0 and "asc_aorta" in d.walls
    # the legitimate way: a new model, checked; the first one unchanged
    stronger = model.with_contractility(1.5)
    assert stronger.data.elastance["left"].ees_pa_per_m3 == pytest.approx(1.5 * d.elastance["left"].ees_pa_per_m3)
    assert isinstance(stronger.data.elastance, FrozenDict)


def test_data_made_from_plain_containers_are_frozen_when_made():
    # the tree and the mappings of a DataSet built by hand (dataclasses.replace, the calibrations)
    d = hs.Model.default().data
    replaced = dataclasses.replace(d, vessels=list(d.vessels), blocks=dict(d.blocks),
                                   valve_sets={k: dict(v) for k, v in d.valve_sets.items()})
    assert isinstance(replaced.vessels, tuple) and replaced.vessels == d.vessels
    assert type(replaced.blocks) is FrozenDict and type(replaced.valve_sets["default"]) is FrozenDict
    with pytest.raises(AttributeError):
        replaced.vessels.append(d.vessels[0])
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.vessels[0].properties.modulus_pa = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        d.blocks = {}


def test_the_layout_is_read_only_all_the_way_down():
    model = hs.Model.default()
    _, layout = assemble.build(model)
    for change in (lambda: layout.vessel_node.__setitem__("asc_aorta", "elsewhere"),
                   lambda: layout.valve_meter.pop("aortic"), lambda: layout.terminal_vessels.append("x"),
                   lambda: layout.terminal_vessels.sort(), lambda: layout.capacitor_group.clear()):
        with pytest.raises(TypeError, match=READ_ONLY):
            change()
    assert layout.terminal_vessels == model.terminal_vessels  # a FrozenList equals the plain list
    again = dataclasses.replace(layout, vessel_node=dict(layout.vessel_node), start="known")
    assert type(again.vessel_node) is FrozenDict and again.vessel_node == layout.vessel_node


def test_variants_options_and_range_tables_are_read_only():
    for change in (lambda: variants.PAPER.parameters.__setitem__("heart_rate", None),
                   lambda: variants.PHYSIOLOGICAL.steps_per_beat.__setitem__("physiological", 20),
                   lambda: variants.VARIANTS.__setitem__("paper", variants.PHYSIOLOGICAL),
                   lambda: CHANGE_RANGES.__setitem__("hz", None), lambda: options.LIMITS.pop("beats"),
                   lambda: BLOOD_PARAMETERS.__setitem__("density", None),
                   lambda: ELASTANCE_PARAMETERS.__setitem__("Ees", None)):
        with pytest.raises(TypeError, match=READ_ONLY):
            change()
    with pytest.raises(AttributeError, match=READ_ONLY):
        variants.PAPER.name = "physiological"
    with pytest.raises(AttributeError, match=READ_ONLY):
        del variants.PAPER.description

    class Third(variants.Paper):  # a new variant: its own tables frozen when its class is defined
        name = "third"
        steps_per_beat = {"paper": 10}
        parameters = {**variants.Paper.parameters}

    assert type(Third.steps_per_beat) is FrozenDict and type(Third.parameters) is FrozenDict
    opts = options.Options(compartments_for=[["asc_aorta", 2]])
    assert opts.compartments_for == (("asc_aorta", 2),) and opts.count("asc_aorta") == 2


def test_range_checks_cannot_be_skipped_by_changing_the_data():
    model = hs.Model.default()
    rate = model.heart_rate_hz
    with pytest.raises(TypeError, match=READ_ONLY):
        model.data.parameters["heart_rate"] = 40
    with pytest.raises(hs.InputError, match="'hz' out of range"):
        model.with_heart_rate(40)
    assert model.heart_rate_hz == rate == model.data.parameters["heart_rate"].value


def test_frozen_models_pickle_copy_and_serialise():
    model = hs.Model.default().with_block("arterioles", r_pa_s_per_ml=60)
    for other in (pickle.loads(pickle.dumps(model)), copy.deepcopy(model), copy.copy(model)):
        assert other == model and deck(other) == deck(model)
        with pytest.raises(TypeError, match=READ_ONLY):
            other.data.blocks["arterioles"] = None
    value = frozen({"a": [1, {"b": [2.0]}], "c": {3, 4}, "d": (5, [6])})
    assert json.dumps(value, sort_keys=True, default=sorted) == json.dumps(
        {"a": [1, {"b": [2.0]}], "c": [3, 4], "d": [5, [6]]}, sort_keys=True)
    assert isinstance(value["a"], FrozenList) and isinstance(value["a"][1], FrozenDict)
    assert value["c"] == frozenset({3, 4}) and isinstance(value["d"][1], FrozenList)
    plain = thawed(value)
    plain["a"][1]["b"].append(3.0)  # a thawed copy is a plain one, and changing it leaves the frozen one
    assert value["a"][1]["b"] == [2.0] and type(plain["a"]) is list
    for change in (lambda: value["a"].append(1), lambda: value["a"][1].__setitem__("b", 1),
                   lambda: value["a"].__iadd__([1]), lambda: value["a"].sort()):
        with pytest.raises(TypeError, match=READ_ONLY):
            change()
    value["a"].__init__([9])  # made once: calling __init__ again changes nothing
    value["a"][1].__init__({"b": 9})
    assert value["a"] == [1, {"b": [2.0]}]
