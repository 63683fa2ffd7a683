"""Writing a ``Solution`` as a results set (``Solution.save``, ``Solution.deck``).

The set is self-contained: ``deck.cir`` includes the diode library by its own name (``.include
diodes.lib``) and the library is written beside it (``DIODE_LIBRARY``, a copy of the shipped
``models/diodes.lib``, listed in MANIFEST.txt with its SHA-256), so the
folder runs with ``ngspice -b deck.cir`` wherever it is copied. ``waveforms.csv`` holds the named
sites (``generator.results.sites``) or, asked for, every node.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from generator import resources
from generator.errors import InputError, Problem
from generator.io.files import atomic_write_text, move_in, staged_files, staging
from generator.model import provenance
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.netlist.text import write as netlist_text
from generator.results import metrics, sites
from generator.simulation.set_format import PROVENANCE, check_readable_sizes, manifest_head

MANIFEST = "MANIFEST.txt"
DIODE_LIBRARY = "diodes.lib"  # beside deck.cir in a results set, included by this name


def deck_text(sol, beats: int) -> str:
    """The netlist of ``sol``'s model started from its periodic state; it includes ``diodes.lib``
    by its own name: the library goes beside it (``library_text``)."""
    experiment = Experiment(beats, sol.summary["steps_per_beat"])
    periodic, _ = assemble.build(sol.model, experiment, state=sol.steady.final_state, diode_library=DIODE_LIBRARY)
    return netlist_text(periodic)


def library_text() -> str:
    """The diode library a deck of a results set includes (the shipped ``models/diodes.lib``)."""
    return resources.DIODE_LIBRARY.read_text()


def check_choice(waveforms: str) -> None:
    if waveforms not in sites.CHOICES:
        raise InputError([Problem("save", "unknown choice of waveforms", value=str(waveforms),
                                  allowed=", ".join(sites.CHOICES) + " (sites: the named sites; all: every node)")])


def files(sol, waveforms: str, deck_beats: int) -> dict[str, str]:
    """The text files of the set, by name."""
    out = {"summary.json": metrics.summary_json(sol.summary),
           "waveforms.csv": sites.to_csv(sol.beats, sol.layout, waveforms),
           "deck.cir": deck_text(sol, deck_beats), DIODE_LIBRARY: library_text(),
           PROVENANCE: provenance.text(sol.fingerprint)}
    if sol.steady.log:
        out["ngspice.log"] = sol.steady.log
    return out


def manifest(sol, stage: Path) -> str:
    from generator._version import __version__

    lines = [manifest_head(sol.summary, __version__, sol.model.variant.name, sol.model.changes,
                           sol.fingerprint["digest"]) + "files (SHA-256):"]
    lines += [f"{hashlib.sha256(f.read_bytes()).hexdigest()}  {f.name}" for f in staged_files(stage)
              if f.name != MANIFEST]
    return "\n".join(lines) + "\n"


def save(sol, folder: Path, figures: bool, waveforms: str, deck_beats: int, stale: frozenset[str]) -> Path:
    """Publish the set into ``folder`` under a lock, as one unit (``Solution.save``)."""
    check_choice(waveforms)
    sol.check_unchanged()
    with staging(folder, "results folder") as stage:
        texts = files(sol, waveforms, deck_beats)
        check_readable_sizes(texts)
        for name, text in texts.items():
            atomic_write_text(stage / name, text)
        if figures:
            from generator.results import plots

            plots.write_figures(sol.beats, sol.layout, sol.summary, sol.model.data, stage)
        atomic_write_text(stage / MANIFEST, manifest(sol, stage))
        move_in(stage, folder, stale=stale, last=MANIFEST)
    return folder
