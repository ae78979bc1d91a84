"""Serving the explorer: uvicorn on 127.0.0.1 only, and the browser opened on the page."""

from __future__ import annotations

import socket
import threading
import time
import webbrowser
from collections.abc import Callable

from bondlift.errors import ModelError
from bondlift.explorer.worker import TIME_LIMIT, SimulationWorker
from bondlift.scissor.spec import LiftSpec

HOST = "127.0.0.1"
"""The only address the explorer listens on (never every interface)."""
DEFAULT_PORT = 8050
"""The first port tried when none is given; the next free one up to
:data:`PORTS_TRIED` later is taken."""
PORTS_TRIED = 20


def free_port(first: int = DEFAULT_PORT, tries: int = PORTS_TRIED) -> int:
    """The first port from ``first`` on :data:`HOST` that nothing listens on.

    Parameters
    ----------
    first
        The port tried first.
    tries
        How many ports to try.

    Raises
    ------
    ModelError
        All are taken.
    """
    for port in range(first, first + tries):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
            try:
                probe.bind((HOST, port))
            except OSError:
                continue
            return port
    raise ModelError(f"ports {first} to {first + tries - 1} are all in use; give one with "
                     "--port", "--port")


def server_config(app, port: int):
    """The uvicorn configuration: :data:`HOST`, ``port``, warnings only.

    Parameters
    ----------
    app
        The ASGI application.
    port
        The TCP port.

    Returns
    -------
    uvicorn.Config
    """
    import uvicorn

    return uvicorn.Config(app, host=HOST, port=port, log_level="warning", access_log=False,
                          lifespan="off")


def serve(spec: LiftSpec, label: str, *, port: int | None = None, open_browser: bool = True,
          time_limit: float = TIME_LIMIT, announce: Callable[[str], None] = print) -> None:
    """Serve the explorer of ``spec`` until interrupted.

    Parameters
    ----------
    spec
        The lift to start from.
    label
        Its source, for messages (``preset 'paper-2stage'``, a file name).
    port
        The TCP port on 127.0.0.1; default the first free one from :data:`DEFAULT_PORT`.
    open_browser
        Open the page in the default browser once the server listens.
    time_limit
        Seconds a run may take before it is stopped (s).
    announce
        Called with the line saying where the page is.
    """
    import uvicorn

    from bondlift.explorer.app import create_app
    from bondlift.explorer.session import ExplorerSession

    chosen = free_port() if port is None else port
    session = ExplorerSession(spec, label, SimulationWorker(spec, time_limit=time_limit))
    server = uvicorn.Server(server_config(create_app(session), chosen))
    url = f"http://{HOST}:{chosen}/"

    def when_listening() -> None:
        while not server.started and not server.should_exit:
            time.sleep(0.05)
        if server.started:
            announce(f"bondlift explore: {label} at {url} (Ctrl+C to stop)")
            if open_browser:
                webbrowser.open(url)

    threading.Thread(target=when_listening, daemon=True).start()
    try:
        server.run()
    finally:
        session.close()
    if not server.started:
        raise ModelError(f"could not listen on {HOST}:{chosen} (in use?); give another "
                         "--port", "--port")
