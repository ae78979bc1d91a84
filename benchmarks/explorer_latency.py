"""Workload: the explorer's answer to a changed design, request to response (issue 18).

The exact paper-2stage lift (30 s move, full pipeline: series, continuous-solution
summary, pin-force envelopes) behind ``bondlift explore``'s real server (uvicorn on
127.0.0.1 in this process, the simulation worker process with native code). Each
request varies the link length (a new value every time, so the explorer's run cache
never answers) and is timed from sending ``POST /api/simulate`` to the parsed JSON.
Rows: the page's request while a slider is dragged (at most 300 rows of the series,
each column's highest and lowest of every stretch of rows kept, the columns but the pin
forces, the summary without its pin-force envelopes), when it is released (at most 800
rows so chosen, every column, complete summary), a
script's request for the full series (every row of ``timeseries.csv``), the same runs
in-process without the server (``run()`` on a prepared model, what the worker does:
the floor), and, where Chromium and Playwright are found, the page end to end (a drag
step -> request -> plots and numbers redrawn, measured by the page itself until every
plot in view is drawn, with its request (``fetch_p50_s``) and drawing (``draw_p50_s``)
parts). ``wall_s`` is the median (p50); ``p95_s`` the 95th percentile; ``load_1min`` the
machine's load average when the row was measured (other work on the same cores slows
every row). ``error`` is
``max |H_api - H_inprocess|`` (m) for one design: the API's numbers against a run in
this process.
"""

from __future__ import annotations

import shutil
import statistics
import threading
import time

import numpy as np

from benchmarks.timing import Measurement
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import with_overrides

WORKLOAD = "explorer_latency"
DRAG_POINTS = 300  # what the page asks for while a slider is dragged (explorer.js)
PAGE_POINTS = 800  # ... and once it is released (MAX_POINTS)


def _load() -> float:
    """The 1-minute load average (0 where /proc/loadavg is missing)."""
    try:
        with open("/proc/loadavg") as handle:
            return float(handle.read().split()[0])
    except (OSError, ValueError, IndexError):
        return 0.0


def _percentiles(times: list[float]) -> tuple[float, float]:
    ordered = sorted(times)
    p95 = ordered[min(len(ordered) - 1, int(round(0.95 * (len(ordered) - 1))))]
    return statistics.median(ordered), p95


def _lengths(count: int, offset: float) -> list[float]:
    return [float(v) for v in np.linspace(3.6, 4.6, count) + offset]


class _Server:
    """The explorer's server on a free port of 127.0.0.1, in a thread of this process."""

    def __init__(self, spec) -> None:
        import uvicorn

        from bondlift.explorer.app import create_app
        from bondlift.explorer.server import free_port, server_config
        from bondlift.explorer.session import ExplorerSession
        from bondlift.explorer.worker import SimulationWorker

        self.session = ExplorerSession(spec, "preset 'paper-2stage'",
                                       SimulationWorker(spec, time_limit=60.0))
        self.port = free_port(18250)
        self.server = uvicorn.Server(server_config(create_app(self.session), self.port))
        self.thread = threading.Thread(target=self.server.run, daemon=True)
        self.thread.start()
        while not self.server.started:
            time.sleep(0.02)
        self.url = f"http://127.0.0.1:{self.port}"

    def close(self) -> None:
        self.server.should_exit = True
        self.thread.join(10)
        self.session.close()


def _api_rows(server: _Server, client, count: int, columns: list[str]) -> list[Measurement]:
    rows = []
    dragged = [c for c in columns if not c.startswith("pin_force_")]  # as explorer.js
    for label, points, structure, offset, extremes, chosen in (
            ("slider dragged: 300 rows, no pin forces or their envelopes", DRAG_POINTS,
             False, 0.0, True, dragged),
            ("slider released: 800 rows, complete summary", PAGE_POINTS, True, 0.0002,
             True, None),
            ("script: full series, complete summary", None, True, 0.0004, False, None)):
        times, server_times, sizes = [], [], []
        load = _load()
        for length in _lengths(count, offset):
            body = {"overrides": {"link.length": f"{length!r} m"}, "max_points": points,
                    "structure": structure, "extremes": extremes, "columns": chosen}
            started = time.perf_counter()
            answer = client.post(f"{server.url}/api/simulate", json=body)
            data = answer.json()
            times.append(time.perf_counter() - started)
            assert answer.status_code == 200, data
            server_times.append(data["seconds"])
            sizes.append(len(answer.content))
        p50, p95 = _percentiles(times)
        rows.append(Measurement(WORKLOAD, f"explore POST /api/simulate ({label})", p50, 0.0,
                                0.0, {"p95_s": p95, "requests": count,
                                      "server_p50_s": statistics.median(server_times),
                                      "response_kb": statistics.median(sizes) / 1024,
                                      "load_1min": load}))
    return rows


def _in_process_rows(spec, count: int) -> list[Measurement]:
    from bondlift.explorer.worker import every_column

    prepared = prepare(spec)
    run(prepared)  # the first run compiles the output functions
    rows = []
    for label, columns, offset in (("complete", None, 0.001),
                                   ("no pin-force envelopes", every_column(spec), 0.0012)):
        times = []
        load = _load()
        for length in _lengths(count, offset):
            design = prepared.for_design(with_overrides(spec, {"link.length": length}))
            started = time.perf_counter()
            run(design, columns=columns)
            times.append(time.perf_counter() - started)
        p50, p95 = _percentiles(times)
        rows.append(Measurement(WORKLOAD, f"run() in-process, {label} (the worker's floor)",
                                p50, 0.0, 0.0, {"p95_s": p95, "requests": count,
                                                "load_1min": load}))
    return rows


def _page_row(server: _Server, count: int) -> Measurement | None:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        return None
    if chromium is None:
        return None
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1400, "height": 1200})
        page.goto(server.url + "/")
        page.wait_for_function("window.explorer && window.explorer.stats.drawn >= 1",
                               timeout=120_000)
        times, fetches, draws = [], [], []
        load = _load()
        for position in np.linspace(250, 420, count).astype(int):  # L from 3.5 m to 4.5 m
            drawn = page.evaluate("window.explorer.stats.drawn")
            # one step of a drag: the slider's input event (its release sends 'change')
            page.evaluate("position => { const s = document.querySelector("
                          "'.control[data-key=\"link.length\"] input[type=range]'); "
                          "s.value = position; s.dispatchEvent(new Event('input')); }",
                          int(position))
            page.wait_for_function(f"window.explorer.stats.drawn > {drawn} && "
                                   "!window.explorer.inFlight", timeout=60_000)
            stats = page.evaluate("window.explorer.stats")
            times.append(stats["lastMs"] / 1000)
            fetches.append(stats["fetchMs"] / 1000)
            draws.append(stats["drawMs"] / 1000)
        browser.close()
    p50, p95 = _percentiles(times)
    return Measurement(WORKLOAD, "page end to end, slider dragged: request -> plots and "
                       "numbers redrawn (headless Chromium)",
                       p50, 0.0, 0.0, {"p95_s": p95, "requests": count,
                                       "fetch_p50_s": statistics.median(fetches),
                                       "draw_p50_s": statistics.median(draws),
                                       "load_1min": load})


def measure(repeats: int = 7) -> list[Measurement]:
    """Latency rows of the explorer; the page's request first (the ratio base).

    Parameters
    ----------
    repeats
        Scales the number of requests per row (``5 * repeats``, at least 20).
    """
    import httpx

    count = max(20, 5 * repeats)
    spec = load_preset("paper-2stage")
    started = time.perf_counter()
    server = _Server(spec)
    try:
        with httpx.Client(timeout=120) as client:
            warm = client.post(f"{server.url}/api/simulate", json={"overrides": {}})
            startup = time.perf_counter() - started
            rows = _api_rows(server, client, count, list(warm.json()["series"]))
            check = client.post(f"{server.url}/api/simulate",
                                json={"overrides": {"link.length": "4.3 m"}}).json()
        reference = run(prepare(with_overrides(spec, {"link.length": 4.3})))
        error = float(np.abs(np.asarray(check["series"]["platform_height"])
                             - reference.series["platform_height"]).max())
        for row in rows:
            row.error = error
        rows[0].compile_s = startup
        rows += _in_process_rows(spec, count)
        page = _page_row(server, count)
        if page is not None:
            rows.insert(1, page)
    finally:
        server.close()
    return rows


if __name__ == "__main__":
    for measurement in measure():
        print(measurement.record())
