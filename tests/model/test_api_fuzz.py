"""The Python API fuzzed as the command line is: arbitrary Python values (None, bools, ints of any size,
floats with nan and inf, text, bytes, lists, dicts, Fraction, Decimal, complex, NumPy scalars and arrays,
plain objects, hostile ones whose own float() raises or returns a str, timedelta64) into every argument
of every ``Model.with_*`` method. Each call gives a new Model or our InputError (a HemospiceError), never
another exception. Deterministic (derandomised, no example database); a small budget in the normal run,
a larger one marked ``slow``."""

import decimal
import fractions

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from fuzzing import FUZZ_EXAMPLES, WORDS
import generator as hs
from generator.errors import HemospiceError
from generator.model.model import BLOCK_PROPERTIES, VESSEL_PROPERTIES

MODELS: dict[str, hs.Model] = {}


def model(name: str) -> hs.Model:
    if name not in MODELS:
        MODELS[name] = hs.Model.named(name)
    return MODELS[name]


def hostile(base: type, raised: BaseException | None = None, returned: object = None, register: bool = False):
    """An instance of a subclass of ``base`` (a float, int or Decimal subclass, or a plain object registered as a
    numbers.Real when ``register``) whose ``__float__`` and ``__int__`` raise ``raised`` or return ``returned``."""
    import numbers

    def conversion(self):
        if raised is not None:
            raise raised
        return returned

    cls = type(f"Hostile{base.__name__.title()}", (base,), {"__float__": conversion, "__int__": conversion,
                                                              "__index__": conversion})
    if register:
        numbers.Real.register(cls)
        numbers.Integral.register(cls)
    return cls() if base is object else cls(1)


HOSTILE = [hostile(float, RuntimeError("boom")), hostile(object, KeyError("k"), register=True),
           hostile(object, RecursionError(), register=True), hostile(decimal.Decimal, MemoryError()),
           hostile(int, ValueError("no")), hostile(object, returned="12", register=True),
           hostile(float, returned="1.5"), hostile(object, ZeroDivisionError(), register=True),
           np.timedelta64(1, "s"), np.timedelta64(2, "D"), np.datetime64("2020-01-01")]

numpy_values = st.one_of(
    st.floats(width=32).map(np.float32), st.floats().map(np.float64), st.integers(-2 ** 63, 2 ** 63 - 1).map(np.int64),
    st.booleans().map(np.bool_),
    hnp.arrays(st.sampled_from([np.float64, np.int16, np.bool_, np.complex128]),
               st.sampled_from([(), (1,), (2,), (0,), (1, 1)])))
anything = st.one_of(
    st.none(), st.booleans(), st.integers(), st.integers(10 ** 300, 10 ** 400), st.floats(),
    st.sampled_from([float("nan"), float("inf"), -float("inf"), 0.0, -0.0, 1e-300, 1e308, 2.0, 0.8, 20, 150]),
    st.text(max_size=12), st.sampled_from(WORDS), st.binary(max_size=4),
    st.fractions(), st.decimals(), st.complex_numbers(max_magnitude=1e6), numpy_values,
    st.lists(st.one_of(st.integers(), st.floats(), st.text(max_size=4)), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(), max_size=2),
    st.sampled_from([object(), Ellipsis, int, range(3), frozenset({1}), (2.0,), bytearray(b"2"), slice(1)]),
    st.sampled_from(HOSTILE))


def one_of_or_anything(*valid):
    """A valid value of an argument most of the time (so that a call gets past its first check), any value else."""
    return st.one_of(st.sampled_from(valid), anything)


def calls(m: hs.Model):
    """(method name, args, kwargs) of every with_* method, each argument valid or arbitrary."""
    vessels, blocks, terminals = m.vessel_names, list(m.data.blocks), m.terminal_vessels
    vessel, number = one_of_or_anything(*vessels), one_of_or_anything(0.5, 2, 50, 1.5, 1e-3)
    props = lambda keys: st.dictionaries(st.one_of(st.sampled_from(keys), st.text(max_size=6)), anything, max_size=3)
    names = st.one_of(st.none(), st.sampled_from(vessels), st.lists(st.sampled_from(vessels + terminals), max_size=3),
                      anything)
    return st.one_of(
        st.tuples(st.just("with_vessel"), st.tuples(vessel), props(list(VESSEL_PROPERTIES))),
        st.tuples(st.just("with_stenosis"), st.tuples(vessel, number, number), st.just({})),
        st.tuples(st.just("with_aneurysm"), st.tuples(vessel, number, number), st.just({})),
        st.tuples(st.just("with_stiffening"), st.tuples(number, names), st.just({})),
        st.tuples(st.just("with_peripheral_resistance"), st.tuples(number, names), st.just({})),
        st.tuples(st.just("with_heart_rate"), st.tuples(number), st.just({})),
        st.tuples(st.just("with_contractility"), st.tuples(number, one_of_or_anything("left", "right")), st.just({})),
        st.tuples(st.just("with_stressed_volume"), st.tuples(one_of_or_anything(500, 1500.0)), st.just({})),
        st.tuples(st.just("with_block"), st.tuples(one_of_or_anything(*blocks)), props(list(BLOCK_PROPERTIES))),
        st.tuples(st.just("with_valve_stenosis"), st.tuples(one_of_or_anything("aortic", "mitral"), number),
                  st.just({})),
        st.tuples(st.just("with_valve_regurgitation"), st.tuples(one_of_or_anything("mitral", "aortic"), number),
                  st.just({})),
        st.tuples(st.just("with_parameter"),
                  st.tuples(one_of_or_anything("heart_rate_hz", "stressed_volume_ml", "vessel.asc_aorta.length_cm",
                                               "stenosis.r_femoral.area_reduction_percent", "block.veins_1.c_ml_per_pa"),
                            number), st.just({})),
        st.tuples(st.just("with_options"), st.just(()),
                  st.dictionaries(st.sampled_from(["convention", "compartments", "compartments_for", "valve_set",
                                                   "bogus"]),
                                  one_of_or_anything("paper", "consistent", 2, "default", (("asc_aorta", 2),)),
                                  max_size=2)))


def check_call(m: hs.Model, call) -> bool:
    """A new Model, or our error; True for a Model."""
    method, args, kwargs = call
    try:
        out = getattr(m, method)(*args, **kwargs)
    except HemospiceError as exc:
        assert isinstance(exc, hs.InputError) and exc.problems and all(p.message for p in exc.problems)
        return False
    assert isinstance(out, hs.Model) and out is not m
    if method != "with_options":
        assert len(out.changes) == len(m.changes) + 1 and isinstance(out.changes[-1], str)
    return True


def run(name: str, examples: int) -> None:
    m = model(name)
    made = []

    @settings(max_examples=examples, deadline=None, derandomize=True, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much])
    @given(call=calls(m))
    def each(call):
        made.append(check_call(m, call))

    each()
    assert any(made), "no generated call made a model: the test would check the refusals only"


def test_every_with_method_gives_a_model_or_our_error():
    run("paper", FUZZ_EXAMPLES * 2)


@pytest.mark.slow
@pytest.mark.parametrize("name", ["paper", "physiological"])
def test_every_with_method_gives_a_model_or_our_error_at_length(name):
    run(name, FUZZ_EXAMPLES * 20)


@pytest.mark.parametrize("value", [fractions.Fraction(1, 3), decimal.Decimal("0.5"), np.array(0.5), np.float32(0.5),
                                   "0.5", None, [0.5], np.array([0.5]), True, 0.5 + 0j, float("nan"), 10 ** 400])
@pytest.mark.parametrize("method,args", [("with_heart_rate", ()), ("with_stiffening", ()),
                                         ("with_valve_stenosis", ("aortic",)), ("with_valve_regurgitation", ("mitral",)),
                                         ("with_stenosis", ("r_femoral",)), ("with_stressed_volume", ())])
def test_the_listed_values_into_each_method(method, args, value):
    """The issue's cases on every one-number method: a Model or our error (raw ValueError and
    TypeError before)."""
    check_call(model("paper"), (method, args + (value,), {}))


@pytest.mark.parametrize("value", HOSTILE)
@pytest.mark.parametrize("method,args", [("with_heart_rate", ()), ("with_stiffening", ()),
                                         ("with_stressed_volume", ()), ("with_stenosis", ("r_femoral",))])
def test_a_value_whose_own_conversion_raises_is_our_error(method, args, value):
    """A hostile __float__ (RuntimeError, KeyError, RecursionError, MemoryError, a str returned) escaped raw
    before; a timedelta64 was taken for a number."""
    with pytest.raises(hs.InputError) as e:
        getattr(model("paper"), method)(*args, value)
    assert "not a real number" in str(e.value) and "not a finite number" not in str(e.value)
