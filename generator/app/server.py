"""Serve the interactive page: one Panel server, one page (``Explorer``) a browser session.

It listens on ``127.0.0.1`` unless told otherwise, and takes no path from the browser."""

from __future__ import annotations

import socket

import panel as pn

from generator.app import DEFAULT_HOST, DEFAULT_PORT, settings
from generator.app.page import explorer


def free_port(host: str = DEFAULT_HOST) -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def serve(host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, model_name: str = "physiological",
          open_browser: bool = True, ready=None) -> None:
    """Serve the page of ``model_name`` on ``host:port`` (``port`` 0: a free one) until stopped.
    ``ready(address)`` is called with the page's address once the server listens."""
    settings.base_model(model_name)  # an unknown name: refused before the server starts
    port = port or free_port(host)
    pn.extension()

    def page():
        return explorer(model_name)

    origins = sorted({f"{host}:{port}", f"localhost:{port}", f"127.0.0.1:{port}"})
    server = pn.serve({"/": page}, address=host, port=port, show=False, start=False, title="hemospice",
                      websocket_origin=origins)
    address = f"http://{host}:{port}/"
    if ready is not None:
        ready(address)
    if open_browser:
        import webbrowser

        webbrowser.open(address)
    server.start()
    server.io_loop.start()
