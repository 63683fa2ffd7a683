"""Figures of many runs (a sweep's points): one axis per quantity, each labelled in words with its unit
(``labels``), the values on the ticks as they are (no offset), the legend outside the data."""

from __future__ import annotations

import math

from generator.results.labels import label, plain_axis, setting
from generator.results.plots import plt

PANEL_COLUMNS = 4  # panels a row at most
NOT_QUANTITIES = ("steady_state", "plausible", "error")


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def quantities(rows: list[dict], parameters) -> list[str]:
    """The columns a sweep figure draws: every numeric column but the parameters, in the rows' order
    (a column no point has a number in, such as the flow of a site without a flow meter, left out)."""
    skip = set(parameters) | set(NOT_QUANTITIES)
    return [k for k in rows[0] if k not in skip and any(_number(r.get(k)) for r in rows)]


def sweep(rows: list[dict], parameters, title: str):
    """A sweep's figure: one axis per quantity against the first parameter, sharing that axis; a
    line for each value of the other parameters (named in a legend beside the axes). Returns the Figure."""
    first, others = parameters[0], list(parameters[1:])
    keys = quantities(rows, parameters)
    cols = max(1, min(PANEL_COLUMNS, len(keys)))
    nrows = max(1, math.ceil(len(keys) / cols))
    fig, axes = plt.subplots(nrows, cols, figsize=(3.3 * cols + (2.2 if others else 0), 2.6 * nrows + 0.6),
                             sharex=True, squeeze=False, layout="constrained")
    flat = list(axes.flat)
    for ax in flat[len(keys):]:
        fig.delaxes(ax)
    groups: dict[tuple, list[dict]] = {}
    for r in rows:
        groups.setdefault(tuple(r[p] for p in others), []).append(r)
    for ax, k in zip(flat, keys):
        for i, (values, rs) in enumerate(groups.items()):
            ok = [r for r in rs if not r.get("error") and _number(r.get(k))]
            name = ", ".join(setting(p, v) for p, v in zip(others, values)) or None
            ax.plot([r[first] for r in ok], [r[k] for r in ok], "o-", ms=3, color=f"C{i % 10}", label=name)
        ax.set_ylabel(label(k), fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        plain_axis(ax)
    for ax in flat[:len(keys)]:
        if ax.get_subplotspec().is_last_row() or flat.index(ax) + cols >= len(keys):
            ax.set_xlabel(label(first), fontsize=8)
            ax.xaxis.set_tick_params(labelbottom=True)
    if others and keys:
        handles, names = flat[0].get_legend_handles_labels()
        fig.legend(handles, names, loc="outside right upper", fontsize=7)
    failed = [r for r in rows if r.get("error")]
    fig.suptitle((title or "sweep") + (f" ({len(failed)} of {len(rows)} points failed)" if failed else ""),
                 fontsize=10)
    return fig
