"""Motor ratings: warnings from a summary and the torque-speed envelope (hand values)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.ratings import rating_warnings, torque_speed_envelope
from bondlift.scissor.spec import with_overrides

# paper-2stage motor: R = 0.1 ohm, K = 0.2 N m/A, voltage limit 48 V
RATED = {"drive.motor.rated_torque": 2.0, "drive.motor.rated_speed": 200.0,
         "drive.motor.max_speed": 230.0, "drive.current_limit": 40.0}


def spec_with(**keys):
    return with_overrides(load_preset("paper-2stage"), keys or RATED)


def test_envelope_is_the_pm_dc_motor_at_its_voltage_and_current_limits():
    envelope = torque_speed_envelope(spec_with(), points=231)
    k, r, v, i_max = 0.2, 0.1, 48.0, 40.0
    speed, torque = envelope.peak_speed, envelope.peak_torque
    assert speed[0] == 0.0 and speed[-1] == pytest.approx(230.0)  # max_speed < V/K = 240
    expected = np.minimum(k * (v - k * speed) / r, k * i_max)
    np.testing.assert_allclose(torque, expected, rtol=1e-12)
    # the current limit holds up to the corner speed (V - R I_max)/K = 220 rad/s
    assert torque[speed <= 219.0] == pytest.approx(8.0)
    assert torque[-1] == pytest.approx(k * (v - k * 230.0) / r)  # 4 N m
    np.testing.assert_array_equal(envelope.continuous_speed, [0.0, 200.0])
    np.testing.assert_array_equal(envelope.continuous_torque, [2.0, 2.0])


def test_envelope_without_limits_or_ratings():
    envelope = torque_speed_envelope(load_preset("paper-2stage"))
    assert envelope.peak_speed[-1] == pytest.approx(240.0)  # no-load speed V/K
    assert envelope.peak_torque[0] == pytest.approx(0.2 * 48 / 0.1)  # stall torque
    assert envelope.continuous_speed is None and envelope.current_limit is None


def test_rating_warnings_name_each_exceeded_rating():
    spec = spec_with()
    fine = {"rms_motor_torque": 1.9, "peak_motor_speed": 229.0, "peak_motor_current": 40.3}
    assert rating_warnings(fine, spec) == []
    bad = {"rms_motor_torque": 2.5, "peak_motor_speed": 240.0, "peak_motor_current": 41.0}
    warnings = rating_warnings(bad, spec)
    assert len(warnings) == 3
    assert "2.5 N m" in warnings[0] and "rated" in warnings[0] and "125%" in warnings[0]
    assert "240 rad/s" in warnings[1] and f"{240 * 60 / (2 * math.pi):.0f} rpm" in warnings[1]
    assert "41 A" in warnings[2] and "current limit" in warnings[2]


def test_rating_warnings_skip_what_is_not_known():
    assert rating_warnings({"rms_motor_torque": 99.0}, load_preset("paper-2stage")) == []
    assert rating_warnings({}, spec_with()) == []
    no_max = spec_with(**{"drive.motor.rated_speed": 200.0})
    assert "rated speed" in rating_warnings({"peak_motor_speed": 210.0}, no_max)[0]


def test_envelope_needs_a_motor():
    spec = with_overrides(load_preset("paper-2stage"),
                          {"drive.type": "force", "drive.force": "-1e4"})
    assert rating_warnings({"rms_motor_torque": 5.0}, spec) == []
    with pytest.raises(ModelError, match="no motor drive"):
        torque_speed_envelope(spec)
