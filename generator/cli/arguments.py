"""The command line's shared options and the one way arguments become a model (``model_from_args``)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io import numbers
from generator.model import units, variants
from generator.model.model import MODELS, Model


RESULTS_DIR = Path("results")  # in the current folder


_BASE = resources.CHECKOUT or Path(".")  # a checkout's own folders; else the current folder


NETLIST_DIR = _BASE / "netlists"


DOCS_DIR = _BASE / "docs"


def whole(text: str) -> int:
    """A whole number written in ASCII digits (``io.numbers``: not 1_0, ١٠ or １０, and no blanks around it);
    its range is the library's to check, and its message shows the number as written (``WrittenInt``: -0)."""
    try:
        return numbers.WrittenInt(text)
    except numbers.NotANumber:
        raise argparse.ArgumentTypeError(f"expected a whole number in ASCII digits, got {text!r}") from None


def compartments_for_pair(text: str) -> tuple[str, int]:
    vessel, sep, n = text.partition("=")
    if not sep:
        raise argparse.ArgumentTypeError(f"expected VESSEL=N, got {text!r}")
    try:
        return vessel.strip(), numbers.WrittenInt(n)
    except numbers.NotANumber:
        raise argparse.ArgumentTypeError(f"N must be a whole number in ASCII digits in {text!r}") from None


DATA_HELP = ("folder of the data files (default: the shipped data, hemospice's own data/, not a data/ of the current "
             "folder; a tree of your own: vessels.csv and topology.csv, docs/trees.md), or a shipped tree's name "
             "(adan56)")


def data_folder(text: str) -> Path:
    """``--data``: a folder as given, or a shipped tree by its name (``adan56``: ``resources.TREES_DIR``, inside
    the package when installed) where no such folder is in the current one."""
    path = Path(text)
    try:
        if not path.exists() and text and "/" not in text and os.sep not in text and (resources.TREES_DIR / text).is_dir():
            return resources.TREES_DIR / text
    except OSError:  # a name too long, ...: the path as given, refused where it is read (cli/system_errors.py)
        pass
    return path


def add_model_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("model")
    g.add_argument("--data", type=data_folder, default=resources.DATA_DIR, help=DATA_HELP)
    g.add_argument("--vessels", type=Path, help="vessel table (default: DATA/vessels.csv)")
    g.add_argument("--topology", type=Path, help="vessel tree (default: DATA/topology.csv)")
    g.add_argument("--model", default="paper", choices=MODELS,
                   help="paper (the default: the paper's circuit) or physiological (per-bed Windkessels, "
                        "elastance ventricles; docs/physiology.md)")
    g.add_argument("--convention", default=None, choices=units.CONVENTIONS,
                   help="unit convention (default: the data folder's convention.csv where it has one, else paper "
                        "for the paper model, consistent for the physiological one; see docs/units.md, docs/trees.md)")
    g.add_argument("--compartments", type=whole, default=1, metavar="N",
                   help="compartments per vessel (default: %(default)s)")
    g.add_argument("--compartments-for", type=compartments_for_pair, action="append", default=[],
                   metavar="VESSEL=N", help="compartments for one vessel (repeatable)")
    g.add_argument("--valve-set", default="default", help="valve set of data/valve_sets.csv (default: %(default)s)")


def model_from_args(args: argparse.Namespace, **options) -> Model:
    """The one way the command line turns its arguments into a model: ``--model`` (the variant), ``--data``
    and the options of ``add_model_arguments`` where the command has them, ``options`` over them."""
    named = [v for v, _ in getattr(args, "compartments_for", [])]
    twice = sorted({v for v in named if named.count(v) > 1})
    if twice:
        raise InputError([Problem("option --compartments-for", "a vessel given twice", value=", ".join(twice))])
    variant = variants.named(getattr(args, "model", variants.DEFAULT.name))
    given = {"vessels": getattr(args, "vessels", None), "topology": getattr(args, "topology", None),
             "convention": getattr(args, "convention", None),  # None: the folder's convention.csv, else the variant's
             "valve_set": getattr(args, "valve_set", None), "compartments": getattr(args, "compartments", None),
             "compartments_for": tuple(getattr(args, "compartments_for", ()))}
    given.update(options)
    model = Model.of_variant(variant, args.data, **{k: v for k, v in given.items() if v is not None})
    if model.convention_note:  # --convention other than the folder's own: allowed, and said
        print(f"hemospice: note: {model.convention_note}", file=sys.stderr)
    return model


def check_fixed_model(args: argparse.Namespace) -> None:
    """``--model`` given where a file fixes the model (cohort, sensitivity, plot): refused, saying whose it is."""
    whose = getattr(args, "fixed_model", None)
    if whose is not None and args.model is not None:
        raise InputError([Problem("option --model", f"hemospice {args.command} takes no --model: the model is {whose} "
                                  "own (set it there)", value=str(args.model))])


def add_experiment_arguments(p: argparse.ArgumentParser, beats: int = 10) -> None:
    g = p.add_argument_group("experiment")
    g.add_argument("--beats", type=whole, default=beats, help="beats in the PWL sources and .tran (default: %(default)s)")
    add_steps_argument(g)


def add_steps_argument(p) -> None:
    """``--steps-per-beat``; its help says each named model's default (``Variant.steps_per_beat``)."""
    defaults = ", ".join(f"{n} {v.default_steps_per_beat(c)}" for n, (v, c) in variants.NAMED.items())
    p.add_argument("--steps-per-beat", type=whole, default=None,
                   help=f"output step and largest time step = period / N (default: {defaults})")


def positive_int(text: str) -> int:
    n = whole(text)
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be 1 or more, got {text!r}")
    return n


def positive_float(text: str) -> float:
    try:
        x = numbers.decimal_number(text)  # blanks around it are not part of a number
    except numbers.NotANumber as exc:
        if exc.reason == "not a finite number":
            raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}") from None
        raise argparse.ArgumentTypeError(f"expected {numbers.DECIMAL_RULE}, got {text!r}") from None
    if x <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive finite number, got {text!r}")
    return x


def timeout_seconds(text: str) -> float:
    """``--timeout``: seconds in the engines' TIMEOUT_RANGE (any positive time up to a day)."""
    from generator.run.engines import TIMEOUT_RANGE

    allowed = f"allowed: {TIMEOUT_RANGE.text()} (TIMEOUT_RANGE in generator/run/engines.py)"
    try:
        x = positive_float(text)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{exc}; {allowed}") from None
    if not TIMEOUT_RANGE.contains(x):
        raise argparse.ArgumentTypeError(f"out of range, got {text!r}; {allowed}")
    return x


def number_list(text: str) -> list[float]:
    out = []
    for x in (x.strip() for x in text.split(",")):
        if not x:
            continue
        try:
            out.append(numbers.decimal_number(x))
        except numbers.NotANumber as exc:
            raise argparse.ArgumentTypeError(f"expected comma-separated numbers ({numbers.DECIMAL_RULE} each): "
                                             f"{x!r} is {exc.reason}") from None
    return out


class NumberLists(argparse.Action):
    """``--values 0,50,70`` and ``--values 0 50 70`` (nargs="+", each word a ``number_list``): one flat list."""

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        setattr(namespace, self.dest, [x for words in values for x in words])


def add_engine_arguments(p: argparse.ArgumentParser, jobs_help: str = "worker processes (local engine, or the "
                         "local Dask cluster; default: the cores)") -> None:
    from generator.run.executor import MAX_JOBS

    p.add_argument("--jobs", type=positive_int, default=min(os.cpu_count() or 1, MAX_JOBS), help=jobs_help)
    p.add_argument("--engine", default=None, choices=("local", "dask"),
                   help="local process pool (default) or Dask distributed (a local cluster unless --scheduler)")
    p.add_argument("--scheduler", default=None, help="address of a running Dask scheduler (tcp://HOST:8786)")


def add_overwrite_argument(p: argparse.ArgumentParser) -> None:
    """``--overwrite``: the one way to write over what a command otherwise refuses (io/outputs.py)."""
    p.add_argument("--overwrite", action="store_true",
                   help="write over an input of the run, one of hemospice's own files, a file that is not this "
                        "command's kind of output or a folder that is not a results folder (refused otherwise)")
