"""The initial state: from the stored periodic state, or from the mean flow where none is stored."""

import shutil

import pytest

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


def test_dc_solve_worked_by_hand():
    """1 A into a, a -R 2 Ohm- b, b -short s1- c, c -R 3 Ohm- d held at 1 V, and e on c by a second
    short s2 with 0.5 A out through a 4 Ohm resistor to ground: V(c) = 1 + 3 x (1 - I4), I4 = V(c) / 4."""
    from generator.netlist.initial_state import dc_solve

    volts, currents = dc_solve(["a", "b", "c", "d", "e"],
                               [("a", "b", 2.0), ("c", "d", 3.0), ("e", "0", 4.0)],
                               [("s1", "b", "c"), ("s2", "c", "e")], fixed={"d": 1.0}, injections={"a": 1.0})
    vc = 16 / 7  # V = 1 + 3 (1 - V/4)
    assert volts["c"] == pytest.approx(vc) and volts["b"] == pytest.approx(vc) and volts["e"] == pytest.approx(vc)
    assert volts["a"] == pytest.approx(vc + 2.0) and volts["d"] == 1.0
    assert currents["s1"] == pytest.approx(1.0)  # all of a's current, b -> c
    assert currents["s2"] == pytest.approx(vc / 4)  # what leaves through the 4 Ohm resistor, c -> e


def test_dc_solve_matches_a_dense_solve_on_a_random_tree():
    """Nodal analysis on the groups the shorts join gives the modified nodal analysis' answer (dense numpy)."""
    import numpy as np

    from generator.netlist.initial_state import dc_solve

    rng = np.random.default_rng(3)
    n = 60
    nodes = [f"n{i}" for i in range(n)]
    resistors, shorts = [], []
    for i in range(1, n):  # a random tree: every node hangs from an earlier one, a third of them by a short
        up = int(rng.integers(0, i))
        if rng.random() < 0.3:
            shorts.append((f"s{i}", nodes[up], nodes[i]))
        else:
            resistors.append((nodes[up], nodes[i], float(rng.uniform(0.5, 5))))
    resistors += [(nodes[i], "0", 10.0) for i in range(0, n, 7)] + [(nodes[5], nodes[40], 2.0)]  # loops
    fixed, injections = {"n0": 2.0}, {"n10": 0.3, "n33": -0.1}
    volts, currents = dc_solve(nodes, resistors, shorts, fixed, injections)
    # reference: modified nodal analysis, dense
    size = n + len(shorts) + 1
    a, rhs = np.zeros((size, size)), np.zeros(size)
    ix = {m: i for i, m in enumerate(nodes)}
    for x, y, r in resistors:
        for p, q in ((x, y), (y, x)):
            if p in ix:
                a[ix[p], ix[p]] += 1 / r
                if q in ix:
                    a[ix[p], ix[q]] -= 1 / r
    for k, (_, x, y) in enumerate(shorts + [("fix", "n0", "0")]):
        for node, sign in ((x, 1.0), (y, -1.0)):
            if node in ix:
                a[ix[node], n + k] = a[n + k, ix[node]] = sign
    rhs[n + len(shorts)] = 2.0
    for node, amps in injections.items():
        rhs[ix[node]] += amps
    ref = np.linalg.solve(a, rhs)
    assert [volts[m] for m in nodes] == pytest.approx(list(ref[:n]), rel=1e-9, abs=1e-12)
    assert [currents[s] for s, _, _ in shorts] == pytest.approx(list(ref[n:n + len(shorts)]), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("resistors,shorts,fixed,message", [
    ([("a", "b", 1.0)], [], {"d": 0.0}, "some node has no resistive path to the atria"),  # a, b float
    ([("a", "d", 1.0)], [("s1", "a", "b"), ("s2", "b", "a")], {"d": 0.0}, "a loop of 0 V branches"),
    ([("a", "b", 1.0)], [("s1", "a", "d")], {"d": 1.0, "a": 2.0}, "two fixed pressures joined by 0 V branches"),
])
def test_dc_solve_refuses_a_singular_network(resistors, shorts, fixed, message):
    from generator.errors import CircuitError
    from generator.netlist.initial_state import dc_solve

    with pytest.raises(CircuitError, match=message):
        dc_solve(["a", "b", "d"], resistors, shorts, fixed, {})
