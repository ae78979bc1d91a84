"""Signal blocks (PID, limiter, set-points, sensor) and the component registry.

References are independent of bondlift: hand-written linear closed-loop state
equations solved with :func:`scipy.linalg.expm`, closed-form filter responses,
and a direct numpy implementation of the trapezoidal speed profile. Solver
tolerances rtol=1e-10, atol=1e-12 unless stated; each assertion states its
tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid
from scipy.linalg import expm

from bondlift import BondGraph, compile_system, derive_equations, parse_netlist, simulate
from bondlift.errors import ModelError
from bondlift.library.control import (
    limiter,
    pid,
    sensor,
    setpoint_ramp,
    setpoint_scurve,
    setpoint_step,
)
from bondlift.library.registry import COMPONENTS

RTOL, ATOL = 1e-10, 1e-12


def run(bg: BondGraph, t_end: float, dt_out: float | None = None, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    return simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)


def linear_response(a: np.ndarray, x0: np.ndarray, t: np.ndarray) -> np.ndarray:
    """x(t) of x' = a x by the matrix exponential, shape (len(t), n)."""
    return np.array([expm(a * tk) @ x0 for tk in t])


# ------------------------------------------------------------------------ PID
def pi_loop(kp: float, ti: float, tau: float, reference: float, **pid_keys) -> BondGraph:
    """A first-order mechanical plant tau v' = -v + u (mass tau, damper 1) under PI control."""
    bg = BondGraph("pi_loop")
    bg.instantiate("ref", setpoint_step(0.0, reference, t0=0.0))
    bg.instantiate("pid", pid(kp, ti, 0.0, **pid_keys), inputs={"error": "ref.value - plant.f"})
    bg.parameter("tau", tau)
    bg.add("drive", "MSe", effort="pid.output")
    bg.add("plant", "1")
    bg.add("mass", "I", inertia="tau")
    bg.add("damper", "R", resistance=1.0)
    bg.connect("drive", "plant")
    bg.connect("plant", "mass")
    bg.connect("plant", "damper")
    return bg


@pytest.mark.parametrize("integral0", [0.0, 0.3])
def test_pi_on_first_order_plant_matches_closed_loop_solution(integral0):
    kp, ti, tau, r = 4.0, 0.5, 0.8, 1.0
    result = run(pi_loop(kp, ti, tau, r, integral0=integral0), 6.0, 0.01)
    # states v, I and the constant r:  tau v' = -v + kp (r - v) + I,  I' = kp/ti (r - v)
    a = np.array([[-(1 + kp) / tau, 1 / tau, kp / tau],
                  [-kp / ti, 0.0, kp / ti],
                  [0.0, 0.0, 0.0]])
    reference = linear_response(a, np.array([0.0, integral0, r]), result.time)
    np.testing.assert_allclose(result["plant.f"], reference[:, 0], rtol=0, atol=1e-8 * r)
    np.testing.assert_allclose(result["pid.integral"], reference[:, 1], rtol=0, atol=1e-8)
    u = kp * (r - reference[:, 0]) + reference[:, 1]
    np.testing.assert_allclose(result["pid.output"], u, rtol=0, atol=1e-7)
    assert result["plant.f"][-1] == pytest.approx(r, abs=1e-6)  # no steady-state error


def open_loop_pid(error: str, **keys) -> BondGraph:
    bg = BondGraph("open_loop")
    bg.parameter("amplitude", 0.7)
    bg.parameter("w", 3.0)
    bg.instantiate("pid", pid(**keys), inputs={"error": error})
    bg.integrator("clock", 1.0)  # a state, so that blocks without one can be simulated
    return bg


def test_derivative_filter_matches_its_transfer_function():
    kp, td, beta, amplitude, w = 2.0, 0.5, 0.1, 0.7, 3.0
    a = beta * td
    result = run(open_loop_pid("amplitude*sin(w*t)", kp=kp, ti=None, td=td, tameness=beta),
                 10.0, 0.005)
    t = result.time
    # z' = (e - z)/a, z(0) = 0 for e = A sin(w t): closed form of the low-pass
    z = amplitude * (np.sin(w * t) - a * w * np.cos(w * t) + a * w * np.exp(-t / a)) \
        / (1 + (a * w) ** 2)
    derivative = kp * td * (amplitude * np.sin(w * t) - z) / a
    # z to 1e-9; the derivative is kp td/a = 20 times z's error: 1e-7 (5e-8 of its amplitude)
    np.testing.assert_allclose(result["pid.filtered_error"], z, rtol=0, atol=1e-9)
    np.testing.assert_allclose(result["pid.derivative"], derivative, rtol=0, atol=1e-7)
    # after the transient (t > 20 a): gain and phase of kp td s/(1 + a s) at s = j w
    late = t > 20 * a
    h = kp * td * 1j * w / (1 + 1j * a * w)
    steady = amplitude * np.abs(h) * np.sin(w * t + np.angle(h))
    np.testing.assert_allclose(result["pid.derivative"][late], steady[late], rtol=0, atol=1e-7)
    # no integral action: output = P + D (+ bias integral0 = 0)
    np.testing.assert_allclose(result["pid.output"],
                               kp * amplitude * np.sin(w * t) + derivative, rtol=0, atol=1e-7)
    assert "pid.integral" not in result.state_names


def test_derivative_kick_of_an_error_step():
    kp, td, beta = 3.0, 0.2, 0.1
    result = run(open_loop_pid("2*step(1)", kp=kp, ti="inf", td=td, tameness=beta,
                               integral0=0.4), 3.0, 0.01)
    t = result.time
    kick = np.where(t >= 1, kp * 2.0 / beta * np.exp(-(t - 1) / (beta * td)), 0.0)
    np.testing.assert_allclose(result["pid.derivative"], kick, rtol=0, atol=1e-7)
    np.testing.assert_allclose(result["pid.integral"], 0.4, rtol=0, atol=0)  # a constant bias


def test_limiter_clamps():
    bg = BondGraph("clamp")
    bg.instantiate("sat", limiter(-1.0, "2"), inputs={"u": "3*sin(2*t)"})
    bg.integrator("clock", 1.0)
    result = run(bg, 5.0, 0.01)
    u = 3 * np.sin(2 * result.time)
    np.testing.assert_allclose(result["sat.output"], np.clip(u, -1.0, 2.0), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(result["sat.saturated"],
                                  np.where(u > 2, 1.0, np.where(u < -1, -1.0, 0.0)))
    with pytest.raises(ModelError) as error:
        limiter(1.0, 1.0)
    assert error.value.where == "Limiter: upper"


def saturating_loop(anti_windup: str | None, **keys) -> BondGraph:
    """x' = (-x + u)/tau with a PI whose output saturates at 1.5 after a unit step."""
    bg = BondGraph("windup")
    bg.parameter("tau", 1.0)
    bg.instantiate("pid", pid(5.0, 0.5, 0.0, anti_windup=anti_windup, limit=1.5, **keys),
                   inputs={"error": "1 - x"})
    bg.integrator("x", "(-x + pid.output)/tau")
    return bg


def test_clamping_reduces_overshoot_after_saturation():
    plain = run(saturating_loop(None), 12.0, 0.01)
    clamped = run(saturating_loop("clamping"), 12.0, 0.01)
    overshoot_plain = plain["x"].max() - 1.0
    overshoot_clamped = clamped["x"].max() - 1.0
    assert overshoot_plain > 0.1  # wind-up: a large overshoot
    assert overshoot_clamped < 0.1 * overshoot_plain
    for result in (plain, clamped):
        assert abs(result["pid.output"]).max() <= 1.5 + 1e-12
        assert result["x"][-1] == pytest.approx(1.0, abs=1e-5)
    # while saturated (and the error drives further), the integrator is held exactly
    held = clamped["pid.unlimited"] > 1.5 + 1e-9
    assert held[0] and held.sum() > 10
    first_release = np.argmin(held)
    assert np.all(clamped["pid.integral"][:first_release] == 0.0)
    assert np.all(clamped["pid.frozen"][:first_release] == 1.0)


def test_back_calculation_keeps_integral_bounded():
    # open loop, constant error e = 2 with kp = 1, ti = 0.5, L = 1, Tt = 0.2: saturated high
    kp, ti, limit, tt, e, i0 = 1.0, 0.5, 1.0, 0.2, 2.0, 0.5
    keys = dict(kp=kp, ti=ti, limit=limit, integral0=i0)
    back = run(open_loop_pid(str(e), anti_windup="back_calculation", tracking_time=tt, **keys),
               3.0, 0.01)
    plain = run(open_loop_pid(str(e), **keys), 3.0, 0.01)
    clamp = run(open_loop_pid(str(e), anti_windup="clamping", **keys), 3.0, 0.01)
    t = back.time
    # I' = kp/ti e + (L - kp e - I)/Tt: relaxes to I_ss = L - kp e (1 - Tt/ti) with Tt
    settled = limit - kp * e * (1 - tt / ti)
    np.testing.assert_allclose(back["pid.integral"], settled + (i0 - settled) * np.exp(-t / tt),
                               rtol=0, atol=1e-8)
    bound = max(abs(i0), limit + abs(kp) * (1 + tt / ti) * abs(e))  # documented bound
    assert np.max(np.abs(back["pid.integral"])) <= bound
    np.testing.assert_allclose(plain["pid.integral"], i0 + kp / ti * e * t, rtol=1e-9)  # winds up
    np.testing.assert_allclose(clamp["pid.integral"], i0, rtol=0, atol=0)  # held
    np.testing.assert_allclose(back["pid.output"], limit, rtol=0, atol=0)


def test_back_calculation_bound_holds_in_closed_loop():
    tt = 0.3
    result = run(saturating_loop("back_calculation", tracking_time=tt), 12.0, 0.01)
    error = np.abs(1 - result["x"])
    bound = 1.5 + 5.0 * (1 + tt / 0.5) * error.max()
    assert np.max(np.abs(result["pid.integral"])) <= bound
    plain = run(saturating_loop(None), 12.0, 0.01)
    assert result["x"].max() < plain["x"].max()
    assert result["x"][-1] == pytest.approx(1.0, abs=1e-5)


def test_pid_options_and_validation():
    block = pid(2.0, "3 s", "100 ms", anti_windup="back_calculation", limit="24")
    assert block.parameters["tracking_time"] == pytest.approx(np.sqrt(3.0 * 0.1))
    assert block.parameters["td"] == pytest.approx(0.1)
    assert set(block.inputs) == {"error"}
    assert set(pid(1.0, float("inf")).integrators) == set()
    assert set(pid(1.0, 2.0, 0.5).integrators) == {"integral", "filtered_error"}
    bad = [
        (dict(kp=0.0), "PID: kp"),
        (dict(kp=1.0, ti=0.0), "PID: ti"),
        (dict(kp=1.0, ti=1.0, td=-0.1), "PID: td"),
        (dict(kp=1.0, ti=1.0, td=0.1, tameness=0.0), "PID: tameness"),
        (dict(kp=1.0, ti=1.0, limit=-2.0), "PID: limit"),
        (dict(kp=1.0, ti=1.0, anti_windup="reset", limit=1.0), "PID: anti_windup"),
        (dict(kp=1.0, ti=1.0, anti_windup="clamping"), "PID: anti_windup"),
        (dict(kp=1.0, ti=None, anti_windup="clamping", limit=1.0), "PID: anti_windup"),
        (dict(kp=1.0, ti=1.0, tracking_time=1.0), "PID: tracking_time"),
        (dict(kp=1.0, ti=1.0, anti_windup="back_calculation", limit=1.0, tracking_time=0,
              name="C1"), "C1: tracking_time"),
    ]
    for keys, where in bad:
        with pytest.raises(ModelError) as error:
            pid(**keys)
        assert error.value.where == where, keys


# ----------------------------------------------------------------- set-points
def profile_reference(t, initial, final, v_max, a_max, t0):
    """Trapezoidal-speed rest-to-rest profile, phase by phase (value, speed, acceleration)."""
    distance, direction = abs(final - initial), np.sign(final - initial)
    v_peak = min(v_max, np.sqrt(distance * a_max))
    t_acc = v_peak / a_max
    t_cruise = distance / v_peak - t_acc if v_peak > 0 else 0.0
    tau = np.asarray(t, float) - t0
    t1, t2, t3 = t_acc, t_acc + t_cruise, 2 * t_acc + t_cruise
    s = np.select([tau <= 0, tau <= t1, tau <= t2, tau <= t3],
                  [0.0, a_max * tau**2 / 2, a_max * t1**2 / 2 + v_peak * (tau - t1),
                   distance - a_max * (t3 - tau) ** 2 / 2], distance)
    v = np.select([tau <= 0, tau <= t1, tau <= t2, tau <= t3],
                  [0.0, a_max * tau, v_peak, a_max * (t3 - tau)], 0.0)
    acc = np.select([tau < 0, tau < t1, tau < t2, tau < t3], [0.0, a_max, 0.0, -a_max], 0.0)
    return initial + direction * s, direction * v, direction * acc, t3


@pytest.mark.parametrize("initial, final, v_max, a_max, t0", [
    (5.0, 6.0, 0.2, 0.5, 1.0),    # trapezoid: D = 1 > V^2/A = 0.08
    (5.0, 4.0, 0.2, 0.5, 0.0),    # trapezoid, downwards
    (5.0, 4.95, 0.2, 0.5, 0.5),   # triangle: D = 0.05 < 0.08, never reaches V
    (2.0, 2.0, 0.2, 0.5, 0.5),    # no move
])
def test_scurve_profile(initial, final, v_max, a_max, t0):
    bg = BondGraph("profile")
    bg.instantiate("ref", setpoint_scurve(initial, final, v_max, a_max, t0))
    bg.integrator("clock", 1.0)  # the profile is a pure function of t: sample it densely
    t_end = t0 + 10.0
    result = run(bg, t_end, 0.001)
    t = result.time
    value, speed = result["ref.value"], result["ref.speed"]
    acceleration = result["ref.acceleration"]
    ref_value, ref_speed, ref_acc, duration = profile_reference(t, initial, final, v_max, a_max, t0)
    assert result["ref.duration"][0] == pytest.approx(duration, rel=1e-12, abs=1e-15)
    assert t0 + duration < t_end
    # exact at both ends
    assert np.all(value[t < t0] == initial)
    assert np.all(value[t >= t0 + duration] == final)
    assert np.all(speed[t >= t0 + duration] == 0.0)
    # limits (rounding only)
    assert np.max(np.abs(speed)) <= v_max * (1 + 1e-12)
    assert np.max(np.abs(acceleration)) <= a_max * (1 + 1e-12)
    # agrees with the phase-by-phase reference (1e-12 of the move; acceleration away
    # from its switching instants, where the sampled step may fall either side)
    scale = max(abs(final - initial), 1.0)
    np.testing.assert_allclose(value, ref_value, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(speed, ref_speed, rtol=0, atol=1e-12 * scale)
    switches = t0 + np.array([0.0, result["ref.acceleration_time"][0],
                              result["ref.acceleration_time"][0] + result["ref.cruise_time"][0],
                              duration])
    away = np.min(np.abs(t[:, None] - switches[None, :]), axis=1) > 1e-9
    np.testing.assert_array_equal(acceleration[away], ref_acc[away])
    # continuity: steps between samples bounded by the rate limits times dt
    dt = np.diff(t)
    assert np.all(np.abs(np.diff(value)) <= v_max * dt * (1 + 1e-9) + 1e-15)
    assert np.all(np.abs(np.diff(speed)) <= a_max * dt * (1 + 1e-9) + 1e-15)
    # consistency: value - initial = integral of speed (trapezoid rule, exact on the
    # linear pieces; at most 4 kinks of error <= a_max dt^2/4 each), and speed
    # differences = acceleration * dt on the sample intervals without a switch
    moved = cumulative_trapezoid(speed, t, initial=0.0)
    np.testing.assert_allclose(moved, value - initial, rtol=0, atol=a_max * 0.001**2 + 1e-12)
    left, right = t[:-1], t[1:]
    plain = ~np.any((left[:, None] < switches[None, :]) & (switches[None, :] < right[:, None]),
                    axis=1)
    np.testing.assert_allclose((np.diff(speed) / dt)[plain], acceleration[:-1][plain],
                               rtol=0, atol=1e-9)


def test_scurve_peak_speed_of_a_short_move():
    block = setpoint_scurve("5 m", "4.95 m", "0.2 m/s", "0.5 m/s^2")
    bg = BondGraph("short")
    bg.instantiate("ref", block)
    bg.integrator("clock", 1.0)
    result = run(bg, 2.0, 0.01)
    assert result["ref.peak_speed"][0] == pytest.approx(np.sqrt(0.05 * 0.5), rel=1e-12)
    assert result["ref.cruise_time"][0] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ModelError) as error:
        setpoint_scurve(0, 1, 0.0, 1.0)
    assert error.value.where == "SetpointSCurve: max_speed"
    with pytest.raises(ModelError) as error:
        setpoint_scurve(0, 1, 1.0, -1.0)
    assert error.value.where == "SetpointSCurve: max_acceleration"


def test_step_and_ramp_setpoints():
    bg = BondGraph("setpoints")
    bg.instantiate("jump", setpoint_step("5 m", "6 m", "0.5 s"))
    bg.instantiate("slope", setpoint_ramp(5.0, 4.0, "0.25", t0=1.0))
    bg.integrator("clock", 1.0)
    result = run(bg, 8.0, 0.01)
    t = result.time
    np.testing.assert_array_equal(result["jump.value"], np.where(t >= 0.5, 6.0, 5.0))
    ramp = np.clip(5.0 - 0.25 * np.maximum(t - 1.0, 0.0), 4.0, 5.0)
    np.testing.assert_allclose(result["slope.value"], ramp, rtol=0, atol=1e-14)
    inside = (t > 1.0 + 1e-9) & (t < 5.0 - 1e-9)
    outside = (t < 1.0 - 1e-9) | (t > 5.0 + 1e-9)
    assert np.all(result["slope.speed"][inside] == -0.25)
    assert np.all(result["slope.speed"][outside] == 0.0)
    with pytest.raises(ModelError) as error:
        setpoint_ramp(0, 1, 0)
    assert error.value.where == "SetpointRamp: rate"


def test_sensor_exposes_an_expression():
    bg = BondGraph("sensed")
    bg.integrator("x", 2.0)
    bg.instantiate("probe", sensor("3*x + 1"))
    bg.instantiate("rebound", sensor("x"), inputs={"measured": "x^2"})
    result = run(bg, 1.0, 0.1)
    x = 2.0 * result.time
    np.testing.assert_allclose(result["probe.value"], 3 * x + 1, rtol=1e-12)
    np.testing.assert_allclose(result["rebound.value"], x**2, rtol=1e-12, atol=1e-15)


# ------------------------------------------------------------------- registry
def test_registry_names():
    assert {"RigidLink", "RevoluteJoint", "Ground", "DCMotor", "VoltageSource", "Gearbox",
            "LeadScrew", "RackAndPinion", "PID", "Limiter", "SetpointStep", "SetpointRamp",
            "SetpointSCurve"} <= set(COMPONENTS)
    for name, factory in COMPONENTS.items():
        assert callable(factory), name


SPEED_LOOP = """
bondgraph: speed_loop
elements:
  reference: {type: SetpointStep, initial: "0 rad/s", final: "100 rad/s", t0: "0 s"}
  speed:     {type: Sensor, expression: motor.speed}
  control:   {type: PID, kp: "0.2", ti: "0.5 s", td: 0,
              inputs: {error: "reference.value - speed.value"}}
  supply:    {type: VoltageSource, inputs: {u: control.output}}
  motor:     {type: DCMotor, resistance: "2 ohm", inductance: "50 mH",
              torque_constant: "0.1 N*m/A", rotor_inertia: "0.01 kg*m^2",
              viscous_friction: "2e-3 N*m*s/rad"}
bonds:
  - [supply.electrical, motor.electrical]
outputs: [motor.speed, motor.current, control.output]
simulate: {t_end: "4 s", dt_out: "10 ms", rtol: 1e-10, atol: 1e-12}
"""


def test_netlist_with_registry_components_simulates():
    netlist = parse_netlist(SPEED_LOOP, COMPONENTS)
    options = netlist.simulation
    model = compile_system(derive_equations(netlist.graph))
    result = simulate(model, options.t_end, options.dt_out, rtol=options.rtol,
                      atol=options.atol)
    # reference: states i, w, I and the constant w_ref; u = kp (w_ref - w) + I
    R, L, K, J, B, kp, ti, w_ref = 2.0, 0.05, 0.1, 0.01, 2e-3, 0.2, 0.5, 100.0
    a = np.array([[-R / L, -(K + kp) / L, 1 / L, kp / L],
                  [K / J, -B / J, 0.0, 0.0],
                  [0.0, -kp / ti, 0.0, kp / ti],
                  [0.0, 0.0, 0.0, 0.0]])
    reference = linear_response(a, np.array([0.0, 0.0, 0.0, w_ref]), result.time)
    np.testing.assert_allclose(result["motor.speed"], reference[:, 1], rtol=0,
                               atol=1e-7 * w_ref)
    np.testing.assert_allclose(result["motor.current"], reference[:, 0], rtol=0, atol=1e-7)
    for name in netlist.outputs:
        assert np.all(np.isfinite(result[name]))


# regression: a quiet start (zero rates) must not let the solver step over a later input
def test_setpoint_move_after_a_quiet_start_is_not_stepped_over():
    bg = BondGraph("quiet_start")
    bg.instantiate("ref", setpoint_scurve(5.0, 4.95, 0.2, 0.5, t0=0.5))
    bg.integrator("moved", "ref.speed")  # at rest until t0: the rate is exactly 0
    result = run(bg, 3.0, 0.001)
    assert result["moved"][-1] == pytest.approx(-0.05, abs=1e-8)
