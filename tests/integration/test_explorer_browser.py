"""The explorer page in a real browser: headless Chromium driven by Playwright.

Skipped, with the reason, where Chromium or Playwright's driver is missing (``.ci/run``
installs Chromium first, so CI runs them).
"""

from __future__ import annotations

import math
import shutil
import threading
import time

import pytest

from bondlift.explorer.app import create_app
from bondlift.explorer.server import HOST, free_port, server_config
from bondlift.explorer.session import ExplorerSession
from bondlift.explorer.worker import SimulationWorker
from bondlift.scissor.presets import load_preset
from bondlift.scissor.spec import with_overrides

CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="no Chromium on PATH (Debian "
                                "package 'chromium'; .ci/run installs it)")


@pytest.fixture(scope="module")
def url():
    import uvicorn

    # a 3 s move keeps the first (interpreted, BONDLIFT_JIT=0) run short
    base = with_overrides(load_preset("paper-2stage"), {"scenario.duration": "3 s"})
    session = ExplorerSession(base, "preset 'paper-2stage'",
                              SimulationWorker(base, time_limit=120.0))
    server = uvicorn.Server(server_config(create_app(session), free_port(18050)))
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 30
    while not server.started and time.monotonic() < deadline:
        time.sleep(0.05)
    assert server.started
    bound = {sock.getsockname()[0] for s in server.servers for sock in s.sockets}
    assert bound == {HOST}  # listening on the loopback address only
    port = next(iter(server.servers)).sockets[0].getsockname()[1]
    yield f"http://{HOST}:{port}/"
    server.should_exit = True
    thread.join(10)
    session.close()


@pytest.fixture(scope="module")
def page(url):
    try:
        playwright = sync_api.sync_playwright().start()
    except Exception as exc:  # Playwright's driver is missing or cannot run here
        pytest.skip(f"Playwright's driver does not start: {exc}")
    try:
        try:
            browser = playwright.chromium.launch(executable_path=CHROMIUM,
                                                 args=["--no-sandbox"])
        except Exception as exc:  # the browser cannot start here
            pytest.skip(f"Chromium does not start under Playwright: {exc}")
        view = browser.new_page(viewport={"width": 1400, "height": 1200})
        errors: list[str] = []
        view.on("pageerror", lambda error: errors.append(str(error)))
        view.goto(url)
        view.wait_for_function("window.explorer && (window.explorer.stats.drawn >= 1 || "
                               "window.explorer.stats.errors >= 1)", timeout=120_000)
        assert view.evaluate("window.explorer.stats.drawn") == 1, \
            view.locator("#error").inner_text()
        view.errors = errors  # type: ignore[attr-defined]
        yield view
        browser.close()
    finally:
        playwright.stop()


def _metric(page, name):
    return page.locator(f'.metric[data-metric="{name}"] .value').inner_text()


def test_page_loads_with_plots_numbers_and_mechanism(page):
    assert page.errors == []
    assert page.locator("#plot-height .main-svg").count() >= 1
    assert page.locator("#plot-pins .main-svg").count() >= 1
    assert "N·m" in _metric(page, "peak_motor_torque")
    assert page.locator("#mechanism line").count() > 4
    assert page.locator("#warnings li").count() >= 1  # the step reference saturates


def test_a_slider_change_updates_plots_and_numbers(page):
    before = _metric(page, "peak_motor_torque")
    drawn = page.evaluate("window.explorer.stats.drawn")
    height_before = page.evaluate("document.getElementById('plot-slider').data[0].y.slice(-1)[0]")
    slider = page.locator('.control[data-key="link.length"] input[type=range]')
    slider.fill("700")  # 2 m + 0.7 (8 m - 2 m) = 6.2 m
    page.wait_for_function(f"window.explorer.stats.drawn > {drawn} && "
                           "!window.explorer.inFlight", timeout=60_000)
    text = page.locator('.control[data-key="link.length"] input[type=text]').input_value()
    assert text == "6.2 m"
    assert _metric(page, "peak_motor_torque") != before
    # the plots drawn are of the new design: the last slider position and height obey
    # the closed-form kinematics s = L cos(theta), H = n L sin(theta) with L = 6.2 m
    # (to 1e-6: the exact pins hold the constraint to the solver's tolerance)
    final = page.evaluate("document.getElementById('plot-slider').data[0].y.slice(-1)[0]")
    height = page.evaluate("document.getElementById('plot-height').data[0].y.slice(-1)[0]")
    theta = math.asin(height / (2 * 6.2))
    assert final == pytest.approx(6.2 * math.cos(theta), rel=1e-6)
    assert final != height_before


def _drag_step(page, position):
    drawn = page.evaluate("window.explorer.stats.drawn")
    page.evaluate("position => { const s = document.querySelector("
                  "'.control[data-key=\"link.length\"] input[type=range]'); "
                  "s.value = position; s.dispatchEvent(new Event('input')); }", position)
    page.wait_for_function(f"window.explorer.stats.drawn > {drawn} && "
                           "!window.explorer.inFlight", timeout=60_000)


def test_a_drag_step_redraws_the_lines_in_view_within_their_axes(page):
    lines = page.evaluate("window.explorer.stats.linesOnly")
    for position in (300, 320, 500):  # 3.8 m, 3.92 m, 5 m: a line leaves its range
        _drag_step(page, position)
        length = 2 + position / 1000 * 6
        text = page.locator('.control[data-key="link.length"] input[type=text]')
        assert text.input_value() == f"{length:.4g} m"
        plot = page.evaluate("(() => { const d = document.getElementById('plot-slider'); "
                             "return {y: d.data[0].y, h: document.getElementById("
                             "'plot-height').data[0].y, range: d._fullLayout.yaxis.range}; "
                             "})()")
        # the lines drawn are the new design's: s = L cos(theta), H = n L sin(theta)
        theta = math.asin(plot["h"][-1] / (2 * length))
        assert plot["y"][-1] == pytest.approx(length * math.cos(theta), rel=1e-6)
        low, high = plot["range"]  # ... and inside the axis drawn
        assert low < min(plot["y"]) and max(plot["y"]) < high
    # each visible plot's lines were redrawn without rebuilding its figure
    assert page.evaluate("window.explorer.stats.linesOnly") >= lines + 3 * 4
    assert "updates on release" in page.locator(
        '.metric[data-metric="max_pin_force"] .when').inner_text()
    drawn = page.evaluate("window.explorer.stats.drawn")
    page.evaluate("document.querySelector('.control[data-key=\"link.length\"] "
                  "input[type=range]').dispatchEvent(new Event('change'))")
    page.wait_for_function(f"window.explorer.stats.drawn > {drawn} && "
                           "!window.explorer.inFlight", timeout=60_000)
    # released: the complete run, every plot drawn afresh and autoscaled by Plotly
    assert page.evaluate("document.getElementById('plot-slider')._fullLayout.yaxis"
                         ".autorange") is True
    assert "updates on release" not in page.locator(
        '.metric[data-metric="max_pin_force"] .when').inner_text()
    assert page.errors == []


def test_a_quick_drag_ends_on_the_last_design_drawn(page):
    requests = page.evaluate("window.explorer.stats.requests")
    drawn = page.evaluate("window.explorer.stats.drawn")
    # ten steps of a drag at once: the runs do not queue, the last design is drawn
    page.evaluate("() => { const s = document.querySelector("
                  "'.control[data-key=\"link.length\"] input[type=range]'); "
                  "for (let p = 400; p <= 490; p += 10) { s.value = p; "
                  "s.dispatchEvent(new Event('input')); } }")
    # every answer drawn (the last one included), none waiting or running
    page.wait_for_function(f"!window.explorer.inFlight && !window.explorer.pending && "
                           f"window.explorer.stats.drawn - {drawn} === "
                           f"window.explorer.stats.requests - {requests}", timeout=60_000)
    assert page.locator('.control[data-key="link.length"] input[type=text]'
                        ).input_value() == "4.94 m"
    assert page.evaluate("window.explorer.stats.requests") - requests <= 3
    length = 2 + 0.49 * 6
    plot = page.evaluate("[document.getElementById('plot-slider').data[0].y.slice(-1)[0], "
                         "document.getElementById('plot-height').data[0].y.slice(-1)[0]]")
    theta = math.asin(plot[1] / (2 * length))
    assert plot[0] == pytest.approx(length * math.cos(theta), rel=1e-6)
    assert page.errors == []


def test_a_bad_value_shows_its_message_and_the_next_good_one_runs(page):
    text = page.locator('.control[data-key="link.mass"] input[type=text]')
    errors = page.evaluate("window.explorer.stats.errors")
    text.fill("-5 kg")
    text.press("Enter")
    page.wait_for_function(f"window.explorer.stats.errors > {errors}", timeout=60_000)
    message = page.locator("#error").inner_text()
    assert message == ("bondlift: error: preset 'paper-2stage': scissor_lift.link.mass: "
                       "must be positive, got -5 kg (SI)")
    assert page.locator('.control.invalid[data-key="link.mass"]').count() == 1
    drawn = page.evaluate("window.explorer.stats.drawn")
    text.fill("50")  # a plain number takes the control's unit
    text.press("Enter")
    page.wait_for_function(f"window.explorer.stats.drawn > {drawn}", timeout=60_000)
    assert page.locator("#error").is_hidden()
    assert text.input_value() == "50 kg"
