"""The drive as built (issue 12 s. 2) on the paper-2stage lift, against hand calculations.

Hand calculations (paper-notes s. 2 and 5): at link angle theta the static slider force
is ``F = -n (M_p + n m) g cot(theta)``; the ideal motor torque that holds it is
``tau_0 = F (-l_s/(2 pi N_g))`` (positive). Through a gearbox of efficiency eta_g and a
screw of eta_f / eta_b, the motor torque at constant speed w is
- raising (both motoring): ``tau_0/(eta_g eta_f) + b_m w``;
- lowering, reversible screw (both back-driven): ``eta_g eta_b tau_0 + b_m w``;
- lowering, self-locking screw (eta_b <= 0: the motor drives the screw down, the
  gearbox motoring): ``eta_b tau_0/eta_g + b_m w``.
Quasi-statically the shaft energy of a move is the potential energy change times the
same factors.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import trapezoid

from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import with_overrides

N, L, M_LINK, M_P, G = 2, 4.0, 45.0, 550.0, 9.80665
K, B_M, R_A, N_G, LEAD = 0.2, 1e-4, 0.1, 10.0, 0.01
M_TOTAL = -LEAD / (2 * np.pi * N_G)  # slider travel per motor radian

SELF_LOCKING = {"drive.screw_efficiency": 0.4, "drive.screw_back_efficiency": -0.2,
                "drive.gear_efficiency": 0.9}
REVERSIBLE = {"drive.screw_efficiency": 0.9, "drive.screw_back_efficiency": 0.6,
              "drive.gear_efficiency": 0.95}


def lift(overrides: dict, **scenario):
    keys = {f"scenario.{key}": value for key, value in scenario.items()}
    return with_overrides(load_preset("paper-2stage"), {**overrides, **keys})


def ramp(overrides: dict, target: float, settle: float = 4.0):
    """A slow ramp (0.05 m/s) from 5 m, rigid joints: a quasi-static move."""
    spec = lift(overrides, target_height=target, reference="ramp", max_speed=0.05,
                duration=abs(target - 5.0) / 0.05 + settle, formulation="exact")
    return run(prepare(spec, jit=False))


def holding_torque(height: np.ndarray) -> np.ndarray:
    theta = np.arcsin(height / (N * L))
    force = -N * (M_P + N * M_LINK) * G / np.tan(theta)
    return force * M_TOTAL


@pytest.mark.parametrize("overrides, target, factor", [
    ({}, 5.6, 1.0),
    ({}, 4.4, 1.0),
    (SELF_LOCKING, 5.6, 1 / (0.9 * 0.4)),
    (SELF_LOCKING, 4.4, -0.2 / 0.9),
    (REVERSIBLE, 5.6, 1 / (0.95 * 0.9)),
    (REVERSIBLE, 4.4, 0.95 * 0.6),
])
def test_motor_torque_at_constant_speed(overrides, target, factor):
    result = ramp(overrides, target)
    series = result.series
    time = series["time"]
    cruise = (time > 3.0) & (time < abs(target - 5.0) / 0.05 - 1.0)
    speed = series["motor_speed"][cruise]
    expected = factor * holding_torque(series["platform_height"][cruise]) + B_M * speed
    assert np.all(np.abs(speed) > 50)  # cruising, far above the friction switch (0.1 rad/s)
    np.testing.assert_allclose(series["motor_torque"][cruise], expected, rtol=5e-3)


def shaft_energy(result) -> float:
    """Mechanical energy the motor delivers to the gearbox, (K i - b w) w, per metre of
    lowering (J/m), from rest to the first stop (where the platform velocity first
    returns to zero: the move is monotonic and ends without kinetic energy; the PID's
    undershoot and return afterwards would cost the losses of a short lift)."""
    series = result.series
    velocity = series["platform_velocity"]
    start = int(np.argmax(velocity < -1e-3))
    stop = start + int(np.argmax(velocity[start:] >= 0))
    window = slice(0, stop + 1)
    power = (series["motor_torque"] - B_M * series["motor_speed"]) * series["motor_speed"]
    lowered = series["platform_height"][0] - series["platform_height"][stop]
    assert stop > start and lowered > 0.9
    return float(trapezoid(power[window], series["time"][window])) / lowered


def test_lowering_regeneration_is_reduced_by_the_back_efficiencies():
    """Lowering releases (M_p + n m) g = 6276 J per metre; quasi-statically the motor
    shaft gets it back times eta_g eta_b, and when self-locking it must put in
    |eta_b|/eta_g of it instead."""
    released = (M_P + N * M_LINK) * G
    ideal = shaft_energy(ramp({}, 4.0, settle=16))
    assert ideal == pytest.approx(-released, rel=5e-3)
    reversible = shaft_energy(ramp(REVERSIBLE, 4.0, settle=16))
    assert reversible / ideal == pytest.approx(0.95 * 0.6, rel=5e-3)
    locking = shaft_energy(ramp(SELF_LOCKING, 4.0, settle=16))
    assert locking == pytest.approx(0.2 / 0.9 * released, rel=5e-3)


def test_lowering_the_preset_through_a_self_locking_screw_draws_energy():
    ideal = run(prepare(lift({}, target_height=4.0), jit=False)).summary
    locking = run(prepare(lift(SELF_LOCKING, target_height=4.0), jit=False)).summary
    assert ideal["energy_drawn"] < -4000  # regenerates most of the 6276 J
    assert locking["energy_drawn"] > 1000  # the supply pays for the friction
    assert abs(locking["final_error"]) < 0.01


def test_start_is_an_equilibrium_with_losses_and_a_current_limit():
    spec = lift({**SELF_LOCKING, "drive.current_limit": 30.0}, target_height=5.0,
                duration=1.0)
    result = run(prepare(spec, jit=False))
    series = result.series
    assert np.ptp(series["platform_height"]) < 1e-9
    hold = holding_torque(np.array([5.0]))[0] / K  # A: friction vanishes at rest
    np.testing.assert_allclose(series["motor_current"], hold, rtol=1e-6)


def test_current_limit_holds_on_the_lift():
    without = run(prepare(lift({}), jit=False)).summary
    limited = run(prepare(lift({"drive.current_limit": 30.0}), jit=False))
    assert without["peak_motor_current"] > 60
    current = limited.series["motor_current"]
    assert np.max(np.abs(current)) <= 30.0 * (1 + 1e-6)
    assert np.max(np.abs(current)) > 29.9  # it does limit
    assert abs(limited.summary["final_error"]) < 0.01
    assert abs(limited.series["motor_voltage"]).max() <= 48.0 + 1e-9
