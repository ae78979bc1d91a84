"""Inverse dynamics along a prescribed S-curve against the reduced 1-DOF model."""

from dataclasses import replace

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.library.control import setpoint_scurve
from bondlift.scissor.inverse import inverse_dynamics
from bondlift.scissor.presets import load_preset
from bondlift.scissor.reduced import ReducedLift


def test_slider_force_along_an_scurve_matches_lagrange():
    spec = load_preset("paper-2stage")
    spec = replace(spec, scenario=replace(spec.scenario, duration=20.0, output_step=0.01))
    run = inverse_dynamics(spec, 0.1, 0.05)
    assert run.platform_height[-1] == pytest.approx(6.0, abs=1e-6)
    # the profile's speed and acceleration, from the set-point block alone
    profile = BondGraph("profile")
    profile.instantiate("p", setpoint_scurve(5.0, 6.0, 0.1, 0.05, 0.0))
    profile.integrator("dummy", 0.0)
    shape = simulate(compile_system(derive_equations(profile)), 20.0, 0.01)
    height, speed, acceleration = shape["p.value"], shape["p.speed"], shape["p.acceleration"]
    n, L = spec.stages, spec.link.length
    theta = np.arcsin(height / (n * L))
    rate = speed / (n * L * np.cos(theta))
    angular = (acceleration + n * L * np.sin(theta) * rate**2) / (n * L * np.cos(theta))
    body = ReducedLift(n, L, spec.link.mass, spec.platform.mass, spec.slider.mass,
                       spec.gravity)
    generalised = np.array([body.mass(a) * b + 0.5 * body.mass_derivative(a) * c**2
                            + body.potential_derivative(a)
                            for a, b, c in zip(theta, angular, rate, strict=True)])
    expected = generalised / (-L * np.sin(theta))  # F ds/dtheta = Q
    # the acceleration jumps at the profile's switching times (t = 0, 2, 10, 12 s): the
    # force jumps there too and either side's value is right, so those samples are left out
    smooth = np.abs(np.diff(acceleration, prepend=acceleration[0]))[:] < 1e-9
    smooth &= np.abs(np.diff(acceleration, append=acceleration[-1])) < 1e-9
    smooth[0] = False  # from rest to full acceleration at t = 0
    assert smooth.sum() > 0.99 * len(smooth)
    error = np.abs(run.slider_force - expected)[smooth]
    assert error.max() < 1e-7 * np.abs(expected).max()
    assert run.peak_motor_torque > 0
