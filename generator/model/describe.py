"""How a ``Model`` shows itself: one line (``repr``), a short label (a plot's legend) and a
notebook's HTML view (``_repr_html_``: variant, convention, size, heart rate and every change)."""

from __future__ import annotations

from html import escape

from generator.model import units

MAX_LABEL = 60  # characters of a legend label: the variant, then the changes, cut with "…"


def model_repr(model) -> str:
    """One line a notebook can show (the dataclass's own was 39 795 characters): the variant, the
    convention, the tree's size, the heart rate and the changes."""
    changes = "; ".join(model.changes) if model.changes else "none"
    return (f"Model({model.variant.name}, {model.options.convention} convention, {len(model.data.vessels)} vessels, "
            f"heart rate {model.heart_rate_hz:g} Hz, changes: {changes})")


def label(model) -> str:
    """The model in a few words, for a legend: its variant, its convention when not the variant's
    default, its changes (``paper: heart rate 1.5 Hz (was 1.219)``), at most MAX_LABEL characters."""
    text = model.variant.name
    if model.options.convention != model.variant.default_convention:
        text += f" ({model.options.convention} convention)"
    if model.changes:
        text += ": " + "; ".join(model.changes)
    return text if len(text) <= MAX_LABEL else text[:MAX_LABEL - 1].rstrip() + "…"


def model_html(model) -> str:
    """A small HTML table of the model for a notebook; every text escaped."""
    o = model.options
    rows = [("model", model.variant.name), ("convention", o.convention), ("vessels", str(len(model.data.vessels))),
            ("compartments per vessel", str(o.compartments)), ("valve set", o.valve_set),
            ("heart rate", f"{model.heart_rate_hz:g} Hz ({model.heart_rate_hz * 60:.0f} beats/min)")]
    body = "".join(f"<tr><th style='text-align:left'>{escape(k)}</th><td style='text-align:left'>{escape(v)}</td></tr>"
                   for k, v in rows)
    changes = ("<ol>" + "".join(f"<li>{escape(c)}</li>" for c in model.changes) + "</ol>" if model.changes
               else "none (the model as loaded)")
    body += f"<tr><th style='text-align:left'>changes</th><td style='text-align:left'>{changes}</td></tr>"
    return f"<div><strong>hemospice Model</strong><table>{body}</table></div>"


def convention_note(model) -> str:
    """'' unless the model's convention is not the one its data folder names (its convention.csv, given over
    by the caller): then what that does to the deck's inductances."""
    folder = model.data.convention
    chosen = model.options.convention
    if folder is None or chosen == folder or folder not in model.variant.conventions:  # none asked against it
        return ""
    factor = units.convention(chosen).henry_per_si / units.convention(folder).henry_per_si
    return (f"the {chosen} convention, as asked, but {model.data.files['convention']} says the folder's numbers are "
            f"meant in the {folder} convention: each inductance of the deck is {units.power_of_ten(factor)} times the "
            "one they mean (without a convention given, the folder's is taken)")
