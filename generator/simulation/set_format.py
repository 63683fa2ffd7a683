"""What a results set's files may be: the lines of MANIFEST.txt before its file list (``manifest_head``,
written by ``Solution.save`` and rebuilt by ``results_set.verify`` from summary.json and provenance.json),
and the sizes the reader reads at most, which the writer therefore never exceeds (``MAX_READ_BYTES``,
``check_readable_sizes``)."""

from __future__ import annotations

from generator.errors import HemospiceError

PROVENANCE = "provenance.json"
# what a reader of a results set reads at most (results_set.verify), and so what save writes at most: summary.json is
# 16-34 kB and waveforms.csv up to 21 MB at the default steps a beat; both are read whole (the waveforms take about
# 12 times their size in memory), provenance.json too (a few kB); every other file is only hashed, a piece at a time
MAX_READ_BYTES = {"summary.json": 5_000_000, "waveforms.csv": 200_000_000, PROVENANCE: 5_000_000}
MAX_OTHER_READ_BYTES = 1_000_000_000


def manifest_head(summary: dict, version: str, variant: str, changes, digest: str | None) -> str:
    """The lines of MANIFEST.txt before its file list, from what summary.json and provenance.json hold
    (``digest`` None: a set from before provenance.json); ``results_set.verify`` rebuilds them to check both."""
    s = summary
    lines = [f"hemospice {version} results set",
             *([f"fingerprint: {digest} ({PROVENANCE})"] if digest is not None else []),
             f"model: {variant}, convention {s['convention']}, valve set {s['valve_set']}, "
             f"backend {s['backend']}, steps per beat {s['steps_per_beat']}",
             *(f"model change: {c}" for c in changes),
             f"steady state: {s['steady_state']} after {s['beats_simulated']} beats"]
    return "".join(line + "\n" for line in lines)


def check_readable_sizes(files: dict[str, str]) -> None:
    """Refuse, before anything is written, a results file larger than ``summarise`` and ``plot`` read
    (``MAX_READ_BYTES``): a set they would refuse is never published."""
    for name, text in files.items():
        size, cap = len(text.encode("utf-8")), MAX_READ_BYTES.get(name, MAX_OTHER_READ_BYTES)
        if size > cap:
            raise HemospiceError(f"{name} would be {size} bytes, more than the {cap} bytes 'hemospice summarise' "
                                 f"and 'plot' read (MAX_READ_BYTES in generator/simulation/set_format.py); nothing "
                                 "was written: simulate again with fewer steps per beat (--steps-per-beat; the "
                                 "waveforms keep every simulator time point of the last beats)")
