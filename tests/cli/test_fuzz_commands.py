"""The command line under random input: never a traceback, never an internal error; only our exit codes (0
done, 1 a check failed, 2 our clear error). Budgets fixed (FUZZ_EXAMPLES) so make test stays fast."""

import pytest
import io
import os
import sys

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzzing import FUZZ_EXAMPLES, WORDS
from generator import cli
from generator.model import data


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
@pytest.mark.slow
def test_command_line_never_crashes(tmp_path_factory, command, rest):
    tmp = tmp_path_factory.mktemp("fuzz")
    argv = [command] + [a for a in rest if "\x00" not in a]
    if command in ("elements", "generate") and "-o" not in argv and "--output" not in argv:
        argv += ["-o", str(tmp / "out")]  # never the repository's own files
    code, err = run(argv, tmp)
    assert code in (0, 1, 2), (argv, code, err[-500:])
    assert "Traceback" not in err and "internal error" not in err, (argv, err[-800:])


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
@pytest.mark.slow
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
