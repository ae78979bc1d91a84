import numpy as np
import pytest

from bondlift.scissor.geometry import (
    angle_at_height,
    height_per_slider_travel,
    platform_height,
    slider_position,
    static_slider_force,
)
from bondlift.scissor.reduced import ReducedLift


def test_height_and_angle_are_inverse():
    theta = angle_at_height(5.0, 2, 4.0)
    assert platform_height(theta, 2, 4.0) == pytest.approx(5.0)
    assert slider_position(theta, 4.0) == pytest.approx(4.0 * np.cos(theta))


def test_dh_ds_matches_finite_difference():
    theta, step = 0.7, 1e-7
    dH = platform_height(theta + step, 3, 2.4) - platform_height(theta - step, 3, 2.4)
    ds = slider_position(theta + step, 2.4) - slider_position(theta - step, 2.4)
    assert height_per_slider_travel(theta, 3) == pytest.approx(dH / ds, rel=1e-7)


def test_static_force_is_virtual_work_of_the_reduced_potential():
    # the actuator's work goes into potential energy: F ds = dV  =>  F = V'(theta) / (ds/dtheta)
    lift = ReducedLift(2, 4.0, 45.0, 550.0, 15.0, 9.81)
    theta = 0.9
    expected = lift.potential_derivative(theta) / (-4.0 * np.sin(theta))
    force = static_slider_force(theta, 2, 550.0 * 9.81, 4 * 45.0 * 9.81)
    assert force == pytest.approx(expected, rel=1e-12)
    assert force < 0  # the actuator pulls
