"""The initial state: from the stored periodic state, or from the mean flow where none is stored."""

import shutil

from generator.model.model import Model


def test_without_stored_states_the_model_starts_from_the_mean_flow(data_copy):
    from generator.netlist import assemble

    shutil.rmtree(data_copy / "periodic_state")
    _, layout = assemble.build(Model.load(data_copy))
    assert layout.start == "mean-flow"
    _, layout = assemble.build(Model.load(data_copy, convention="paper"), start={})
    assert layout.start == "mean-flow"
    _, layout = assemble.build(Model.default())
    assert layout.start == "known"
