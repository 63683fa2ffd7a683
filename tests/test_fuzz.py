"""The command line and the scenario reader under random input: never a traceback, never an
internal error; only our exit codes (0 done, 1 a check failed, 2 our clear error).

Budgets are fixed (FUZZ_EXAMPLES) so `make test` stays fast; the closing note of issue 13 says how
many cases a larger run tried."""

import io
import os
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import ROOT
from generator import cli
from generator.errors import InputError
from generator.model import data, scenario

FUZZ_EXAMPLES = int(os.environ.get("HEMOSPICE_FUZZ_EXAMPLES", "60"))
WORDS = ["paper", "consistent", "physiological", "default", "ideal", "asc_aorta", "r_femoral", "x", "", "-1", "0",
         "1e308", "nan", "inf", "3", "1000", "1000000", "r_femoral=2", "=", "a=b", "../../etc/passwd", "/dev/zero",
         "é", "\x00", "--", "1,2,3", "stenosis.0.area_reduction_percent"]
OPTIONS = ["--model", "--convention", "--compartments", "--compartments-for", "--valve-set", "--data", "--vessels",
           "--topology", "--beats", "--steps-per-beat", "--output", "-o", "--results", "--json", "--no-figures",
           "--help", "--version", "--bogus"]
COMMANDS = ["elements", "generate", "summarise", "plot", "nonsense"]


def run(argv, tmp):
    cwd = os.getcwd()
    err = io.StringIO()
    old, sys.stderr = sys.stderr, err
    old_out, sys.stdout = sys.stdout, io.StringIO()
    os.chdir(tmp)
    try:
        try:
            code = cli.main(argv)
        except SystemExit as exc:  # argparse: usage errors (2), --help and --version (0)
            code = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(cwd)
        sys.stderr, sys.stdout = old, old_out
    return code, err.getvalue()


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(command=st.sampled_from(COMMANDS),
       rest=st.lists(st.one_of(st.sampled_from(OPTIONS), st.sampled_from(WORDS), st.text(max_size=8)), max_size=6))
def test_command_line_never_crashes(tmp_path_factory, command, rest):
    tmp = tmp_path_factory.mktemp("fuzz")
    argv = [command] + [a for a in rest if "\x00" not in a]
    if command in ("elements", "generate") and "-o" not in argv and "--output" not in argv:
        argv += ["-o", str(tmp / "out")]  # never the repository's own files
    code, err = run(argv, tmp)
    assert code in (0, 1, 2), (argv, code, err[-500:])
    assert "Traceback" not in err and "internal error" not in err, (argv, err[-800:])


KEYS = sorted(scenario.TOP_KEYS) + ["vessel", "factor", "hz", "valve", "metric", "change", "bogus"]
scalars = st.one_of(st.integers(-5, 5000), st.floats(allow_nan=False, allow_infinity=False, width=32),
                    st.booleans(), st.sampled_from(WORDS[:12] + ["aortic", "mitral", "increase", "decrease"]))


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return '"' + str(v).replace("\\", "\\\\").replace('"', '\\"') + '"'


tables = st.dictionaries(st.sampled_from(KEYS + sorted(k for keys in scenario.TABLE_KEYS.values() for k in keys)),
                         st.one_of(scalars, st.lists(scalars, max_size=3)), max_size=4)


def test_scenario_files_of_any_shape_give_our_error_or_a_scenario(tmp_path_factory):
    """Scenario files of random shape: our InputError, or a scenario that applies without any other
    error. Fails when every generated file was refused (the generator would test the reader only)."""
    loaded = []

    @settings(max_examples=FUZZ_EXAMPLES * 3, deadline=None)
    @given(named=st.booleans(),
           top=st.dictionaries(st.sampled_from(KEYS), st.one_of(scalars, st.lists(scalars, max_size=3)), max_size=4),
           sections=st.lists(st.tuples(st.sampled_from(sorted(scenario.TOP_KEYS)), st.booleans(), tables), max_size=4))
    def one(named, top, sections):
        lines = (['name = "fuzz"'] if named and "name" not in top else []) + [f"{k} = {toml_value(v)}" for k, v in top.items()]
        for name, array, body in sections:
            lines.append(f"[[{name}]]" if array else f"[{name}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in body.items()]
        f = tmp_path_factory.mktemp("sc") / "s.toml"
        f.write_text("\n".join(lines) + "\n")
        try:
            sc = scenario.load(f, DATASET)
        except InputError:
            return
        loaded.append(f)
        # a scenario that loads applies to the model without any other error
        try:
            scenario.apply(scenario.base_model(MODEL, sc), sc)
        except InputError:
            pass

    one()
    assert loaded, "every generated scenario file was refused: nothing past the reader was tested"


DATASET = data.load()
from generator.model.model import Model  # noqa: E402

MODEL = Model(DATASET)


DATA_FILES = sorted(p.relative_to(data.DATA_DIR).as_posix() for p in data.DATA_DIR.rglob("*.csv"))
MUTATIONS = ["cell", "cell", "cell", "drop_row", "duplicate_row", "truncate", "drop_header_cell", "junk_line",
             "empty", "binary", "swap_columns"]


def mutate(text: str, how: str, pick: int, word: str) -> str:
    """One mutation of a CSV text: ``pick`` chooses the row / cell / byte, ``word`` is what goes in."""
    lines = text.splitlines()
    body = [i for i, line in enumerate(lines) if line and not line.startswith("#")]
    if how == "empty":
        return ""
    if how == "truncate":
        return text[: pick % max(len(text), 1)]
    if how == "binary":
        return text[: pick % max(len(text), 1)] + "\x00\xff\x1b" + text[pick % max(len(text), 1):]
    if how == "junk_line":
        lines.insert(pick % (len(lines) + 1), word)
    elif body and how == "drop_row":
        del lines[body[1 + pick % (len(body) - 1)] if len(body) > 1 else body[0]]
    elif body and how == "duplicate_row":
        i = body[pick % len(body)]
        lines.insert(i, lines[i])
    elif body and how == "drop_header_cell":
        cells = lines[body[0]].split(",")
        del cells[pick % len(cells)]
        lines[body[0]] = ",".join(cells)
    elif body and how == "swap_columns":
        for i in body:
            cells = lines[i].split(",")
            if len(cells) > 1:
                j = pick % (len(cells) - 1)
                cells[j], cells[j + 1] = cells[j + 1], cells[j]
                lines[i] = ",".join(cells)
    elif body:  # one cell replaced
        i = body[pick % len(body)]
        cells = lines[i].split(",")
        cells[(pick // 7) % len(cells)] = word
        lines[i] = ",".join(cells)
    return "\n".join(lines) + "\n"


@settings(max_examples=FUZZ_EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(file=st.sampled_from(DATA_FILES), how=st.sampled_from(MUTATIONS), pick=st.integers(0, 10 ** 6),
       word=st.one_of(st.sampled_from(WORDS + ["1e-30", "1e150", "-0", "0.0", "", '"a,b"', "r_femoral_1"]),
                      st.text(max_size=6)),
       command=st.sampled_from([["generate"], ["generate", "--model", "physiological"], ["elements"],
                                ["generate", "--convention", "consistent"]]))
def test_mutated_data_folders_give_our_error_or_a_netlist(tmp_path_factory, file, how, pick, word, command):
    """Every data file (the physiological overlay too) mutated once, through the command line:
    exit 0 with a complete output, or exit 2 with our message; never a traceback, nothing half-written."""
    import shutil

    tmp = tmp_path_factory.mktemp("data")
    folder = tmp / "data"
    shutil.copytree(data.DATA_DIR, folder)
    target = folder / file
    target.write_bytes(mutate(target.read_text(), how, pick, word.replace("\n", " ")).encode("utf-8", "surrogatepass"))
    out = tmp / "out.txt"
    code, err = run(command + ["--data", str(folder), "-o", str(out)], tmp)
    assert code in (0, 2), (file, how, pick, word, command, code, err[-800:])
    assert "Traceback" not in err and "internal error" not in err, (file, how, err[-800:])
    assert (code == 0) == out.exists(), (file, how, code, err[-300:])
    if code == 2:
        assert "hemospice: error" in err


COHORT_KEYS = sorted(__import__("generator.studies.cohort", fromlist=["x"]).TOP_KEYS)
PARAMETER_KEYS = sorted(__import__("generator.studies.cohort", fromlist=["x"]).PARAMETER_KEYS)
cohort_values = st.one_of(scalars, st.sampled_from(["stiffening_factor", "heart_rate_hz", "normal", "lognormal",
                                                    "uniform", "paper", "physiological", "nan", "inf"]),
                          st.floats(allow_nan=True, allow_infinity=True), st.integers(-2 ** 70, 2 ** 70))


# valid files the generator may start from (then changed by the drawn keys): without them almost every
# random file is refused at its first key, and the loaders past it go untested
BASE_COHORT = {"name": "fuzz", "model": "paper", "subjects": 2, "seed": 1}
BASE_COHORT_PARAMETER = {"path": "heart_rate_hz", "distribution": "normal", "mean": 1.2, "sd": 0.1}
BASE_STUDY = {"name": "fuzz", "model": "paper", "method": "morris", "samples": 4, "seed": 1,
              "outputs": ["aorta_mean_mmhg"]}
BASE_STUDY_PARAMETERS = [{"path": "heart_rate_hz", "low": 1.0, "high": 1.4, "source": "fuzz"},
                         {"path": "stressed_volume_ml", "low": 500, "high": 900, "source": "fuzz"}]


def test_cohort_and_study_files_of_any_shape_give_our_error_or_a_study(tmp_path_factory):
    """Cohort and sensitivity files of random shape and type: our InputError, or a file that loads
    and samples (cohort) without any other exception. Fails when no generated file loaded as a
    cohort or as a study."""
    from generator.studies import cohort, sensitivity

    loaded = {"cohort": 0, "study": 0}

    def value(v):
        if isinstance(v, float) and v != v:
            return "nan"
        if isinstance(v, float) and v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return toml_value(v)

    @settings(max_examples=FUZZ_EXAMPLES * 2, deadline=None)
    @given(base=st.sampled_from(["none", "cohort", "study"]),
           top=st.dictionaries(st.sampled_from(COHORT_KEYS + ["bogus"]),
                               st.one_of(cohort_values, st.lists(cohort_values, max_size=3)), max_size=6),
           params=st.lists(st.dictionaries(st.sampled_from(PARAMETER_KEYS + ["bogus"]), cohort_values, max_size=8),
                           max_size=3),
           age=st.one_of(st.none(), st.dictionaries(st.sampled_from(["min_years", "max_years", "x"]), cohort_values,
                                                    max_size=3)))
    def one(base, top, params, age):
        if base != "none":
            top = {**(BASE_COHORT if base == "cohort" else BASE_STUDY), **top}
            given = [BASE_COHORT_PARAMETER] if base == "cohort" else BASE_STUDY_PARAMETERS
            # the drawn tables change the base's first, then add to them
            params = ([{**given[0], **params[0]}] + given[1:] + params[1:]) if params else list(given)
        lines = [f"{k} = {value(v)}" if not isinstance(v, list) else f"{k} = [{', '.join(value(x) for x in v)}]"
                 for k, v in top.items() if k not in ("age", "parameter")]
        if age is not None:
            lines.append("[age]")
            lines += [f"{k} = {value(v)}" for k, v in age.items()]
        for p in params:
            lines.append("[[parameter]]")
            lines += [f"{k} = {value(v)}" for k, v in p.items()]
        f = tmp_path_factory.mktemp("co") / "c.toml"
        f.write_text("\n".join(lines) + "\n")
        try:
            c = cohort.load(f)
        except InputError:
            pass
        else:
            loaded["cohort"] += 1
            if c.subjects <= 2000:
                cohort.sample(c)
        try:
            sensitivity.load(f)
        except InputError:
            pass
        else:
            loaded["study"] += 1

    one()
    assert loaded["cohort"] and loaded["study"], f"files that loaded: {loaded} (every one refused tests the reader only)"
