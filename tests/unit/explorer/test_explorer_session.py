"""The explorer's controls, overrides, thinning and lift files, without a worker process."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondlift.errors import BondliftError, ModelError
from bondlift.explorer.controls import controls
from bondlift.explorer.server import HOST, server_config
from bondlift.explorer.session import (
    ExplorerSession,
    checked_overrides,
    lift_text,
    mechanism,
    thinned,
)
from bondlift.scissor.presets import load_preset
from bondlift.scissor.spec import parse_lift, with_overrides


class _IdleWorker:
    """Stands in for the simulation process where no run is asked for."""

    alive = True

    def close(self) -> None:
        pass


@pytest.fixture(scope="module")
def paper():
    return load_preset("paper-2stage")


def test_controls_cover_the_designers_keys_with_units(paper):
    found = {c["key"]: c for c in controls(paper)}
    for key in ("stages", "link.length", "link.mass", "platform.mass", "platform.load_position",
                "slider.mass", "drive.motor.torque_constant", "drive.gear_ratio",
                "drive.screw_lead", "drive.gear_efficiency", "drive.current_limit",
                "controller.kp", "controller.ti", "controller.td", "controller.voltage_limit",
                "scenario.reference", "scenario.target_height", "scenario.formulation"):
        assert key in found, key
    # shown in the unit of the schema's example: 10 mm, not 0.01 m
    assert found["drive.screw_lead"]["unit"] == "mm"
    assert found["drive.screw_lead"]["value"] == pytest.approx(10.0)
    assert found["link.length"]["unit"] == "m" and found["link.length"]["value"] == 4.0
    assert found["drive.motor.inductance"]["value"] == pytest.approx(0.5)  # mH
    # an optional key not given has no value, a slider range all the same
    assert found["drive.current_limit"]["value"] is None
    assert found["drive.current_limit"]["min"] < found["drive.current_limit"]["max"]
    # heights range over what n L = 8 m reaches
    assert found["scenario.target_height"]["max"] < 8.0
    assert found["scenario.formulation"]["choices"] == ["parasitic", "exact"]
    # every key is one with_overrides takes, with the value shown (units appended)
    for key, control in found.items():
        if control["kind"] == "quantity" and control["value"] is not None:
            text = f"{control['value']!r} {control['unit']}".strip()
            assert with_overrides(paper, {key: text}) == paper, key


def test_actuator_lift_has_its_attachment_controls_and_no_slider_keys_twice():
    spec = load_preset("electric-actuator")
    keys = [c["key"] for c in controls(spec)]
    assert len(keys) == len(set(keys))
    assert {"drive.from.x", "drive.from.z", "drive.to.at", "drive.to.offset"} <= set(keys)


def test_hydraulic_lift_gets_cylinder_controls_and_no_motor():
    keys = {c["key"] for c in controls(load_preset("hydraulic-table"))}
    assert "drive.cylinder.bore" in keys and "drive.pump.flow" in keys
    assert not any(k.startswith(("drive.motor", "controller.")) for k in keys)


def test_overrides_are_checked_before_the_lift_sees_them():
    assert checked_overrides(None) == {}
    assert checked_overrides({"link.length": "4.3 m", "stages": 3}) == {
        "link.length": "4.3 m", "stages": 3}
    for bad in ([1, 2], "link.length=4", {"link.length": [4]}, {"link.length": {"a": 1}},
                {"link.length": math.inf}, {"k" * 300: 1}, {f"k{i}": 1 for i in range(201)}):
        with pytest.raises(ModelError):
            checked_overrides(bad)


def test_a_bad_value_is_located_as_the_command_line_locates_it(paper):
    session = ExplorerSession(paper, "preset 'paper-2stage'", _IdleWorker())
    with pytest.raises(BondliftError) as caught:
        session.design({"link.length": "-4 m"})
    assert str(caught.value) == ("preset 'paper-2stage': scissor_lift.link.length: must be "
                                 "positive, got -4 m (SI)")
    with pytest.raises(BondliftError, match="did you mean 'link.length'"):
        session.design({"link.lenth": "4 m"})


def test_lift_file_reads_back_to_the_design(paper):
    session = ExplorerSession(paper, "preset 'paper-2stage'", _IdleWorker())
    text = session.lift_file({"link.length": "4.3 m", "controller.kp": "500 V/m"})
    spec = parse_lift(text)
    assert spec.link.length == 4.3 and spec.controller.kp == 500.0
    assert spec == with_overrides(paper, {"link.length": 4.3, "controller.kp": 500})
    assert parse_lift(lift_text(paper)) == paper
    assert session.lift_file() == lift_text(paper)  # nothing simulated yet: the base


def test_thinning_keeps_rows_unchanged_first_and_last_included():
    series = {"time": np.linspace(0, 30, 3001), "motor_torque": np.full(3001, np.nan)}
    series["motor_torque"][::2] = 1.5
    lists, stride, _ = thinned(series, 600)
    assert stride == 6 and len(lists["time"]) <= 600
    assert lists["time"][0] == 0.0 and lists["time"][-1] == 30.0
    rows = [round(t * 100) for t in lists["time"]]
    assert rows == list(range(0, 3001, 6))  # 3000 is a multiple of 6: no extra last row
    assert lists["motor_torque"][0] == 1.5 and lists["motor_torque"][-1] == 1.5
    full, stride, _ = thinned(series, None)
    assert stride == 1 and full["time"] == series["time"].tolist()
    assert full["motor_torque"][1] is None  # NaN (an empty CSV cell) as null


def test_extreme_rows_keep_a_spike_that_every_kth_row_misses():
    count = 3001
    series = {"time": np.linspace(0, 30, count), "current": np.zeros(count),
              "torque": np.full(count, np.nan)}
    series["current"][1237] = 9.0    # one-row spikes, off every stride's grid
    series["current"][2222] = -4.0
    series["torque"][100:200] = np.linspace(1.0, 2.0, 100)   # NaN elsewhere (no motor)
    every, stride, by_extremes = thinned(series, 300)
    assert 9.0 not in every["current"] and stride == 11 and not by_extremes
    lists, width, by_extremes = thinned(series, 300, extremes=True)
    assert len(lists["time"]) <= 300 and width > 1 and by_extremes
    assert 9.0 in lists["current"] and -4.0 in lists["current"]
    assert 2.0 in lists["torque"] and 1.0 in lists["torque"]
    assert lists["time"][0] == 0.0 and lists["time"][-1] == 30.0
    rows = [round(t * 100) for t in lists["time"]]
    assert rows == sorted(set(rows))  # rows of the grid, in order, each once
    for name in ("current", "torque"):  # values unchanged (NaN as null)
        expected = [None if np.isnan(series[name][k]) else series[name][k] for k in rows]
        assert lists[name] == expected
    # the first row of every stretch of 'width' rows is kept
    assert set(range(0, count, width)) <= set(rows)
    # two columns' extremes cannot fit in 4 rows: every k-th row instead
    few, stride, by_extremes = thinned(series, 4, extremes=True)
    assert not by_extremes and len(few["time"]) <= 4 and stride == 1000
    short = {"time": np.linspace(0, 1, 50)}
    assert thinned(short, 300, extremes=True)[0]["time"] == short["time"].tolist()


def test_mechanism_actuator_ends_follow_the_link_angle():
    spec = load_preset("electric-actuator")
    theta = 0.5
    drawing = mechanism(spec, {"link_angle": [theta]})
    (x0, z0), (x1, z1) = drawing["actuator"]
    start, end = spec.drive.placement.start, spec.drive.placement.end
    # independent: the ground point is fixed; the link point A1 at 'at' of its length
    assert (x0[0], z0[0]) == (start.x, start.z)
    length = spec.link.length
    assert x1[0] == pytest.approx(end.at * length * math.cos(theta), abs=1e-6)
    assert z1[0] == pytest.approx(end.at * length * math.sin(theta), abs=1e-6)


def test_the_server_listens_on_the_loopback_address_only():
    assert HOST == "127.0.0.1"
    assert server_config(object(), 8050).host == "127.0.0.1"


def test_the_pages_script_parses():
    import shutil
    import subprocess
    from importlib import resources

    node = shutil.which("node")
    if node is None:
        pytest.skip("no node on PATH to check the script's syntax")
    script = resources.files("bondlift.explorer") / "static" / "explorer.js"
    checked = subprocess.run([node, "--check", str(script)], capture_output=True, text=True)
    assert checked.returncode == 0, checked.stderr
