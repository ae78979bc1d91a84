"""Lift plots, the mechanism animation and the HTML report, on a synthetic closed-form run."""

from __future__ import annotations

import re

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from bondlift.io.files import FILE_MODE
from bondlift.reporting.animation import animate_lift, frame_indices
from bondlift.reporting.drive_plots import plot_motor
from bondlift.reporting.lift_plots import (
    plot_comparison,
    plot_height,
    plot_pin_forces,
    plot_slider,
)
from bondlift.reporting.plots import save_figure
from bondlift.reporting.report import METRICS, flatten, write_report


def write_lift_plots(series, folder, prefix=""):
    """The four classic figures of a run, PNG and SVG each (what the report embeds)."""
    makers = {"height": plot_height, "slider": plot_slider, "motor": plot_motor,
              "pin_forces": plot_pin_forces}
    paths = []
    for name, make in makers.items():
        figure = make(series)
        if figure is not None:
            paths += save_figure(figure, folder / f"{prefix}{name}")
    return paths

PIL = pytest.importorskip("PIL.Image")

STAGES, LENGTH = 2, 4.0


def synthetic_series(start: float = 5.0, end: float = 6.0, samples: int = 150,
                     duration: float = 8.0) -> dict[str, np.ndarray]:
    """A run from the closed-form geometry: theta moves smoothly (smoothstep) between
    the angles of ``start`` and ``end`` m; derivatives by numpy.gradient."""
    time = np.linspace(0.0, duration, samples)
    u = np.clip((time - 1.0) / (duration - 3.0), 0.0, 1.0)
    blend = u * u * (3.0 - 2.0 * u)
    span = STAGES * LENGTH
    theta = np.arcsin(start / span) + blend * (np.arcsin(end / span) - np.arcsin(start / span))
    height = span * np.sin(theta)
    slider = LENGTH * np.cos(theta)
    velocity = np.gradient(height, time)
    slider_velocity = np.gradient(slider, time)
    current = 5.0 + 20.0 * np.gradient(blend, time)
    return {
        "time": time,
        "platform_height": height,
        "platform_velocity": velocity,
        "platform_acceleration": np.gradient(velocity, time),
        "link_angle": theta,
        "slider_position": slider,
        "slider_velocity": slider_velocity,
        "slider_acceleration": np.gradient(slider_velocity, time),
        "motor_speed": -400.0 * slider_velocity,
        "motor_current": current,
        "motor_voltage": 24.0 * np.sign(end - start) * np.gradient(blend, time) + 2.0,
        "motor_torque": 0.05 * current,
        "reference_height": np.where(time > 0.0, end, start),
        "pin_force_fixed_x": -3000.0 / np.tan(theta),
        "pin_force_fixed_y": np.full_like(time, 2500.0),
    }


@pytest.fixture
def series() -> dict[str, np.ndarray]:
    return synthetic_series()


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _units(figure: Figure) -> list[str]:
    return [axis.get_ylabel() for axis in figure.axes if axis.get_ylabel()]


def _has_unit(label: str, unit: str) -> bool:
    return label.rstrip().endswith(f"({unit})")


def test_height_plot_has_height_and_reference(series):
    figure = plot_height(series)
    assert isinstance(figure, Figure)
    (axis,) = figure.axes
    assert _has_unit(axis.get_ylabel(), "m")
    assert axis.get_xlabel() == "time (s)"
    assert len(axis.get_lines()) == 2  # height and reference
    np.testing.assert_allclose(axis.get_lines()[1].get_ydata(), series["reference_height"])
    assert all(line.get_visible() for line in axis.get_xgridlines() + axis.get_ygridlines())


def test_slider_plot_has_three_panels_with_units(series):
    figure = plot_slider(series)
    assert len(figure.axes) == 3
    labels = _units(figure)
    for label, unit in zip(labels, ("m", "m/s", "m/s²"), strict=True):
        assert _has_unit(label, unit), label
    assert figure.axes[-1].get_xlabel() == "time (s)"
    np.testing.assert_allclose(figure.axes[0].get_lines()[0].get_ydata(),
                               series["slider_position"])


def test_motor_plot_has_torque_current_voltage_speed(series):
    figure = plot_motor(series)
    assert isinstance(figure, Figure)
    assert len(figure.axes) == 4
    for label, unit in zip(_units(figure), ("N·m", "A", "V", "rad/s"), strict=True):
        assert _has_unit(label, unit), label


def test_motor_plot_is_none_for_a_force_drive(series):
    for name in ("motor_speed", "motor_current", "motor_voltage", "motor_torque"):
        series[name] = np.full_like(series["time"], np.nan)
    assert plot_motor(series) is None


def test_pin_force_plot_covers_every_joint(series):
    figure = plot_pin_forces(series)
    assert len(figure.axes) == 3
    for label in _units(figure):
        assert _has_unit(label, "N"), label
    (legend,) = figure.legends
    assert [text.get_text() for text in legend.get_texts()] == ["fixed"]
    magnitude = figure.axes[2].get_lines()[0].get_ydata()
    expected = np.hypot(series["pin_force_fixed_x"], series["pin_force_fixed_y"])
    np.testing.assert_allclose(magnitude, expected)


def test_pin_force_plot_handles_one_axis_joints_and_absence(series):
    series["pin_force_roller_y"] = np.full_like(series["time"], 1000.0)
    figure = plot_pin_forces(series)
    labels = [text.get_text() for text in figure.legends[0].get_texts()]
    assert labels == ["fixed", "roller"]
    bare = {k: v for k, v in series.items() if not k.startswith("pin_force_")}
    assert plot_pin_forces(bare) is None


def test_comparison_overlays_runs(series):
    runs = {"up 5->6 m": series, "down 5->4 m": synthetic_series(5.0, 4.0)}
    figure = plot_comparison(runs)
    assert len(figure.axes) == 4
    for label, unit in zip(_units(figure), ("m", "m", "m/s", "m/s²"), strict=True):
        assert _has_unit(label, unit), label
    legend = figure.axes[0].get_legend()
    texts = [text.get_text() for text in legend.get_texts()]
    assert texts[:2] == list(runs)
    for axis in figure.axes[1:]:
        assert len(axis.get_lines()) == 2
    with pytest.raises(ValueError):
        plot_comparison({})


def test_write_lift_plots_writes_png_and_svg(series, tmp_path):
    paths = write_lift_plots(series, tmp_path / "plots", prefix="up_")
    names = sorted(path.name for path in paths)
    expected = sorted(f"up_{stem}.{ext}" for stem in ("height", "slider", "motor", "pin_forces")
                      for ext in ("png", "svg"))
    assert names == expected
    for path in paths:
        assert path.is_file() and path.stat().st_size > 1000
        assert path.parent == tmp_path / "plots"
    assert (tmp_path / "plots" / "up_height.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (tmp_path / "plots" / "up_height.svg").read_bytes()[:2000]
    assert not [p for p in (tmp_path / "plots").iterdir() if p.name.startswith(".")]
    assert plt.get_fignums() == []  # no pyplot figure was ever opened


def test_write_lift_plots_skips_motor_for_a_force_drive(series, tmp_path):
    for name in ("motor_speed", "motor_current", "motor_voltage", "motor_torque"):
        series[name] = np.full_like(series["time"], np.nan)
    names = {path.stem for path in write_lift_plots(series, tmp_path)}
    assert names == {"height", "slider", "pin_forces"}


def test_frame_indices_are_distinct_and_span_the_run():
    for count, frames in ((150, 120), (121, 120), (30, 120), (1, 5), (1000, 7)):
        indices = frame_indices(count, frames)
        assert len(indices) == min(count, frames)
        assert len(set(indices.tolist())) == len(indices)
        assert indices[0] == 0 and indices[-1] == count - 1
    with pytest.raises(ValueError):
        frame_indices(10, 0)


def _frames(path):
    with PIL.open(path) as image:
        assert image.format == "GIF"
        first = image.convert("RGB")
        return image.n_frames, first


@pytest.mark.parametrize(("samples", "max_frames"), [(150, 120), (30, 120)])
def test_animation_has_one_frame_per_sample(tmp_path, samples, max_frames):
    series = synthetic_series(samples=samples)
    path = tmp_path / "anim" / "lift.gif"
    result = animate_lift(series, STAGES, LENGTH, path, fps=15, max_frames=max_frames)
    assert result == path
    count, first = _frames(path)
    assert count == min(max_frames, samples)
    colours = first.getcolors(maxcolors=1 << 16)
    assert colours is None or len(colours) > 8  # drawn, not blank
    low, high = zip(*first.getextrema(), strict=True)
    assert min(low) < 100 and max(high) > 200
    assert [p.name for p in path.parent.iterdir()] == ["lift.gif"]  # no temporary left
    assert path.stat().st_mode & 0o777 == FILE_MODE  # as open() gives, not mkstemp's 0600


def test_every_frame_carries_its_numbers_above_the_mechanism(tmp_path):
    path = animate_lift(synthetic_series(samples=3), STAGES, LENGTH, tmp_path / "lift.gif")
    with PIL.open(path) as image:
        bands = []
        for index in range(image.n_frames):
            image.seek(index)
            frame = np.asarray(image.convert("L"), dtype=float)
            height, width = frame.shape
            top = round(0.065 * height)
            band = frame[top:top + round(0.03 * height), width // 4: 3 * width // 4]
            assert band.min() < 80, index  # dark text on the white band
            bands.append(band)
    # the numbers change from frame to frame (time, height, slider, angle)
    assert not np.array_equal(bands[0], bands[-1])


def test_animation_failure_leaves_no_file(tmp_path):
    series = synthetic_series(samples=20)
    series["link_angle"] = series["link_angle"][:-1]
    with pytest.raises(ValueError):
        animate_lift(series, STAGES, LENGTH, tmp_path / "bad.gif")
    assert list(tmp_path.iterdir()) == []


def _summary(warning: str) -> dict:
    return {
        "scenario": "up 5->6 m",
        "status": "complete",
        "peak_motor_torque": 1.25,
        "rms_motor_torque": 0.5,
        "peak_motor_current": 25.0,
        "peak_electrical_power": 600.0,
        "peak_platform_speed": 0.15,
        "overshoot": 2.5,
        "settling_time_2pct": 4.2,
        "final_error": 1e-4,
        "energy_drawn": None,
        "warnings": [warning],
        "solver": {"method": "BDF", "steps": 321},
    }


def test_report_is_self_contained_and_escaped(series, tmp_path):
    plots = write_lift_plots(series, tmp_path / "plots")
    pngs = [path for path in plots if path.suffix == ".png"]
    gif = animate_lift(series, STAGES, LENGTH, tmp_path / "plots" / "lift.gif", max_frames=10)
    comparison = tmp_path / "comparison"
    save_figure(plot_comparison({"up": series, "down": synthetic_series(5.0, 4.0)}), comparison)
    warning = 'slider force <limit> & "speed" > 0.15 m/s'
    parameters = {"design": {"stages": 2, "length": 4.0, "motor": {"kind": "dc<&>"}},
                  "name": "test lift"}
    path = tmp_path / "out" / "report.html"
    result = write_report(path, "Lift <report> & test", {
        "up 5->6 m": {"summary": _summary(warning), "figures": pngs, "animation": gif},
        "down": {"summary": {**_summary("none"), "status": "failed", "warnings": []},
                 "figures": [], "animation": None},
    }, parameters, images=[comparison.with_suffix(".png")])
    assert result == path
    text = path.read_text(encoding="utf-8")
    given = {name for name, value in _summary(warning).items() if value is not None}
    for name in METRICS.keys() & given:  # METRICS has grown beyond this summary's
        assert name in text
    assert "energy_drawn" not in text  # a metric that does not apply (None) is left out
    for unit in ("N·m", ">A<", ">W<", "m/s", ">%<", ">s<", ">m<"):
        assert unit in text, unit
    assert "slider force &lt;limit&gt; &amp; &quot;speed&quot; &gt; 0.15 m/s" in text
    assert warning not in text
    assert "Lift &lt;report&gt; &amp; test" in text and "<report>" not in text
    assert "design.motor.kind" in text and "dc&lt;&amp;&gt;" in text
    assert "design.length" in text
    assert text.count("data:image/png;base64,") == len(pngs) + 1
    assert text.count("data:image/gif;base64,") == 1
    assert "<script" not in text.lower()
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:|//|file:)""", text, re.I)
    assert "<link" not in text.lower() and "@import" not in text
    assert not re.search(r"https?://", text)
    assert "class=\"warnings\"" in text
    assert "solver.steps" in text and "321" in text
    assert '<span class="ok">complete</span>' in text
    assert '<span class="bad">failed</span>' in text
    assert [p.name for p in path.parent.iterdir()] == ["report.html"]


def test_flatten_nested_parameters():
    rows = flatten({"a": {"b": 1, "c": {"d": "x"}}, "e": [1, 2], "f": [{"g": 3.5}], "h": {}})
    assert rows == [("a.b", 1), ("a.c.d", "x"), ("e", [1, 2]), ("f.0.g", 3.5), ("h", "{}")]


@pytest.mark.parametrize("stages", [1, 2, 3])
def test_mechanism_geometry_follows_the_paper(stages):
    from bondlift.reporting.animation import mechanism_segments

    theta = np.radians(40.0)
    points = mechanism_segments(theta, stages, LENGTH)
    for links in (points["A"], points["B"]):
        lengths = np.linalg.norm(links[:, 1] - links[:, 0], axis=1)
        np.testing.assert_allclose(lengths, LENGTH)
        np.testing.assert_allclose(links.mean(axis=1), points["cross"])
    assert points["H"] == pytest.approx(stages * LENGTH * np.sin(theta))
    np.testing.assert_allclose(points["A"][0, 0], [0.0, 0.0])  # fixed pin
    np.testing.assert_allclose(points["B"][0, 0], [points["s"], 0.0])  # slider
    np.testing.assert_allclose(points["B"][-1, 1], [0.0, points["H"]])  # platform pin
    np.testing.assert_allclose(points["A"][-1, 1], [points["s"], points["H"]])  # roller
    assert points["knees"].shape == (2 * (stages - 1), 2)
