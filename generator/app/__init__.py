"""The interactive page (``hemospice serve``; in a notebook ``hemospice.explore``): Panel, on Bokeh.

A layer above ``generator.studies`` and below ``generator.cli``. ``settings`` (the controls and the
model they make), ``runner`` (the simulations off the page's thread, cancelled when stale, streamed
beat by beat) and ``numbers`` (the key numbers against their bands) need no Panel; ``page`` (the
layout) and ``server`` (``serve``) do: ``pip install 'hemospice[serve]'``. Docs: docs/serve.md.
"""

from __future__ import annotations

DEFAULT_HOST = "127.0.0.1"  # this computer only
DEFAULT_PORT = 5006


def require_panel(who: str = "hs.explore") -> None:
    """Refuse (``extras.MissingExtra``, a HemospiceError) before any work when Panel is not installed,
    naming ``pip install 'hemospice[serve]'`` as every missing extra is named (``generator.extras``)."""
    from generator import extras

    extras.require(["panel"], who)


def explorer(model_name: str = "physiological"):
    """The interactive page of ``model_name`` as a Panel layout (a notebook shows it; ``serve`` serves it)."""
    require_panel()
    from generator.app.page import explorer as make

    return make(model_name)


def serve(**options):
    """Serve the page (``generator.app.server.serve``); blocks until stopped."""
    require_panel()
    from generator.app.server import serve as run

    return run(**options)
