"""The explorer's web application (Starlette): the page, its scripts and the JSON API.

Routes
------
``GET /``
    The page.
``GET /static/explorer.js``, ``/static/explorer.css``, ``/static/plotly.min.js``
    Its files, from this package and from the plotly wheel (nothing from the internet).
``GET /api/lift``
    The lift file (YAML text) of the last design simulated (at first, the base lift).
``POST /api/lift``
    ``{"overrides": {...}}`` -> the lift file of that design.
``GET /api/controls``
    The controls of the base lift (:func:`~bondlift.explorer.controls.controls`).
``POST /api/simulate``
    ``{"overrides": {"link.length": "4.3 m"}, "max_points": 800, "structure": true,
    "extremes": false, "columns": null}`` ->
    ``{"series", "summary", "warnings", ...}``
    (:meth:`~bondlift.explorer.session.ExplorerSession.simulate`).
``POST /api/sizing``
    ``{"overrides": {...}, "lengths": [3, 3.5, 4]}`` -> peak torque against link length.

Errors answer ``{"error": LINE, "where": ..., "message": ...}`` where ``LINE`` is what
the command line prints after ``bondlift: error:``: 400 for a bad design or request,
408 for a run stopped by the time limit, 422 for a failed run (with what it computed,
under ``partial``), 500 for a bug met while running a design (``internal error: ...``),
413 for a request body over :data:`MAX_BODY` bytes. No request
names a file: the application reads only its own package files and writes none.
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import JSONResponse, PlainTextResponse, Response
from starlette.routing import Route

from bondlift.errors import BondliftError, ModelError, SimulationError
from bondlift.explorer.session import ExplorerSession
from bondlift.explorer.worker import InternalError, TimeLimitError

MAX_BODY = 65536
"""Largest request body (bytes) the API reads."""
HOSTS = ("127.0.0.1", "localhost")
"""Host names the application answers to (a page of another site that resolves its own
name to 127.0.0.1 is refused: DNS rebinding)."""
STATIC = {"explorer.js": "text/javascript", "explorer.css": "text/css"}
"""The page's own files, served from ``bondlift/explorer/static``."""


@lru_cache(maxsize=8)
def package_file(name: str) -> bytes:
    """A file of ``bondlift/explorer/static`` (only the names in :data:`STATIC` and the page).

    Parameters
    ----------
    name
        The file name.
    """
    return (resources.files("bondlift.explorer") / "static" / name).read_bytes()


@lru_cache(maxsize=1)
def plotly_script() -> bytes:
    """``plotly.min.js`` as shipped inside the plotly wheel."""
    import plotly

    return (Path(plotly.__file__).parent / "package_data" / "plotly.min.js").read_bytes()


class _JSON(JSONResponse):
    def render(self, content: Any) -> bytes:
        # compact, and NaN refused (the session sends None for an empty CSV cell)
        return json.dumps(content, allow_nan=False, separators=(",", ":")).encode()


def error_response(exc: BondliftError) -> Response:
    """The JSON answer for an error (400, 408, 422 or 500; see the module docstring).

    Parameters
    ----------
    exc
        The error, located as the command line locates it.
    """
    body: dict[str, Any] = {"error": str(exc), "where": exc.where, "message": exc.message}
    if isinstance(exc, TimeLimitError):
        return _JSON(body, status_code=408)
    if isinstance(exc, InternalError):
        return _JSON(body, status_code=500)
    if isinstance(exc, SimulationError):
        partial = getattr(exc, "partial_run", None)
        if isinstance(partial, dict):
            body["partial"] = partial
        return _JSON(body, status_code=422)
    return _JSON(body, status_code=400)


async def _body(request: Request) -> dict[str, Any]:
    size = request.headers.get("content-length")
    if size is not None and size.isdigit() and int(size) > MAX_BODY:
        raise _TooLargeError
    raw = b""
    async for chunk in request.stream():
        raw += chunk
        if len(raw) > MAX_BODY:
            raise _TooLargeError
    if not raw.strip():
        return {}
    try:
        data = json.loads(raw)
    except (ValueError, UnicodeDecodeError):
        raise ModelError("the request body is not JSON; send e.g. "
                         '{"overrides": {"link.length": "4.3 m"}}', "request") from None
    if not isinstance(data, dict):
        raise ModelError('the request body is a JSON object, e.g. {"overrides": {}}',
                         "request")
    return data


class _TooLargeError(Exception):
    pass


def create_app(session: ExplorerSession) -> Starlette:
    """The explorer's application for ``session``.

    Parameters
    ----------
    session
        The base lift and its simulation process.

    Returns
    -------
    starlette.applications.Starlette
    """
    def page(request: Request) -> Response:
        return Response(package_file("index.html"), media_type="text/html")

    def static(name: str, media_type: str):
        def serve(request: Request) -> Response:
            return Response(package_file(name), media_type=media_type)
        return serve

    def plotly(request: Request) -> Response:
        return Response(plotly_script(), media_type="text/javascript",
                        headers={"Cache-Control": "max-age=86400"})

    def controls(request: Request) -> Response:
        return _JSON({"lift": session.base.name, "label": session.label,
                      "controls": session.controls()})

    async def api(request: Request, action) -> Response:
        try:
            data = await _body(request) if request.method == "POST" else {}
            from starlette.concurrency import run_in_threadpool

            return await run_in_threadpool(action, data)
        except _TooLargeError:
            return _JSON({"error": f"request: larger than {MAX_BODY} bytes",
                          "where": "request", "message": "too large"}, status_code=413)
        except BondliftError as exc:
            return error_response(exc)

    async def lift(request: Request) -> Response:
        def answer(data: dict[str, Any]) -> Response:
            overrides = data.get("overrides") if request.method == "POST" else None
            if request.method == "POST" and overrides is None:
                overrides = {}
            return PlainTextResponse(session.lift_file(overrides),
                                     media_type="application/yaml")
        return await api(request, answer)

    async def simulate(request: Request) -> Response:
        return await api(request, lambda data: _JSON(session.simulate(
            data.get("overrides"), data.get("max_points"), data.get("structure", True),
            data.get("extremes", False), data.get("columns"))))

    async def sizing(request: Request) -> Response:
        return await api(request, lambda data: _JSON(session.sizing(
            data.get("overrides"), data.get("lengths"))))

    def icon(request: Request) -> Response:
        return Response(status_code=204)

    routes = [Route("/", page), Route("/favicon.ico", icon),
              Route("/static/plotly.min.js", plotly),
              *[Route(f"/static/{name}", static(name, kind)) for name, kind in STATIC.items()],
              Route("/api/controls", controls),
              Route("/api/lift", lift, methods=["GET", "POST"]),
              Route("/api/simulate", simulate, methods=["POST"]),
              Route("/api/sizing", sizing, methods=["POST"])]
    middleware = [Middleware(TrustedHostMiddleware, allowed_hosts=list(HOSTS))]
    return Starlette(routes=routes, middleware=middleware)
