"""The committed netlists and the periodic steady states they start from (``make netlists``).

For each named model (``paper``, ``consistent``: the paper model in the consistent
convention, ``physiological``) this finds the periodic steady state from the mean-flow
start, so the result depends on the data alone (never on an earlier stored state), to a
criterion ``STATE_TOLERANCE`` times the harness's (0.05 mmHg beat to beat; the numerical floor of the consistent convention's ringing is 0.035 mmHg); stores it as
``data/periodic_state/<name>.csv`` (the physiological model's under ``data/physiological/``),
and writes ``netlists/hemospice_<name>.cir``, which starts from it: a user who opens a
committed netlist in any SPICE tool sees the steady beat from the first beat
(``tests/simulation/test_simulate.py`` checks that the first beat meets the steady criterion against
the second).
"""

from __future__ import annotations

from pathlib import Path

from generator import resources
from generator.errors import SimulationError
from generator.io.files import atomic_write_text
from generator.model.data import STATE_DIR
from generator.model import variants
from generator.model.model import Model
from generator.model.options import Experiment
from generator.netlist import assemble
from generator.simulation.solution import simulate

STATE_TOLERANCE = 0.5  # x the harness's tolerances: 0.05 mmHg beat to beat (the consistent convention rings at 0.035 mmHg)
STATE_MAX_RUNS = 20
NAMED = tuple(variants.NAMED)  # identities: paper, consistent, physiological


def named_model(name: str) -> Model:
    return Model.of_identity(name)


def state_path(name: str) -> Path:
    """Where a named model's periodic state is stored: in its variant's data (its overlay, or data/)."""
    variant, _ = variants.NAMED[name]
    return (variant.overlay_dir(resources.DATA_DIR) or resources.DATA_DIR) / STATE_DIR / f"{name}.csv"


def netlist_path(name: str, folder: Path | None = None) -> Path:
    return Path(folder or (resources.CHECKOUT or Path(".")) / "netlists") / f"hemospice_{name}.cir"


def refresh(names: tuple[str, ...] = NAMED, netlist_dir: Path | None = None, progress: bool = True) -> list[Path]:
    """Store each named model's periodic state and write its committed netlist; returns the files."""
    written = []
    for name in names:
        sol = simulate(named_model(name), start={}, tolerance=STATE_TOLERANCE, max_runs=STATE_MAX_RUNS,
                       progress=progress)
        if not sol.steady.periodicity.meets(STATE_TOLERANCE):
            raise SimulationError(f"the {name} model did not reach its periodic state to {STATE_TOLERANCE} x the "
                                  f"criterion in {STATE_MAX_RUNS} runs (largest beat-to-beat change "
                                  f"{sol.summary['max_beat_change_mmhg']:.2g} mmHg)")
        path = state_path(name)
        path.parent.mkdir(exist_ok=True)
        atomic_write_text(path, sol.state_table())
        netlist = netlist_path(name, netlist_dir)
        atomic_write_text(netlist, assemble.deck(named_model(name), Experiment(), netlist.parent))
        written += [path, netlist]
    return written
