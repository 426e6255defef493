"""Serving the page: a Bokeh server on one address and port, its own scripts served by itself
(no CDN: the page works with no network beyond the loopback), until Ctrl-C.
"""

from __future__ import annotations

import errno
import sys
import webbrowser

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.server.server import Server

from ..errors import SeatrigError
from .app import ExploreSettings, Page


def application(settings: ExploreSettings) -> Application:
    """The Bokeh application: one `Page` per session."""
    return Application(FunctionHandler(lambda doc: Page(doc, settings)))


def start(settings: ExploreSettings, host: str, port: int) -> Server:
    """A started server for the page on `host`:`port` (0: a free port); a one-line
    SeatrigError when the port is taken or the address cannot be bound."""
    try:
        server = Server({"/": application(settings)}, address=host, port=port,
                        allow_websocket_origin=sorted({host, "127.0.0.1", "localhost"}),
                        num_procs=1)
    except OSError as exc:
        if exc.errno == errno.EADDRINUSE:
            raise SeatrigError(f"port {port} on {host} is in use: choose another with --port, or --port 0 "
                               "for a free one") from None
        raise SeatrigError(f"cannot serve on {host}:{port}: {exc.strerror or exc}") from None
    server.start()
    return server


def address(host: str, port: int) -> str:
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def serve(settings: ExploreSettings, host: str, port: int, browser: bool, ready=None) -> None:
    """Serve until Ctrl-C: bind the port, call `ready()` (work best done once the port is
    known to be free), print the address (the first line on stdout), open it unless not `browser`."""
    server = start(settings, host, port)
    try:
        if ready is not None:
            ready()
        url = address(host, server.port)
        print(url, flush=True)
        if browser:
            server.io_loop.add_callback(lambda: webbrowser.open(url))
        server.io_loop.start()
    except KeyboardInterrupt:
        print("seatrig: explore stopped", file=sys.stderr)
    finally:
        server.stop()
