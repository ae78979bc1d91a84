"""Sizing numbers are properties of the motion, not of the output grid (issue 12, s. 1).

Reference: the independent reduced 1-DOF closed-loop model (Lagrange's equation in theta
with the motor, screw and 20-sim PID, :class:`~bondlift.scissor.reduced.ReducedClosedLoop`)
integrated by scipy's Radau at rtol 1e-10 and sampled every 20 us of its dense output:
its peaks, RMS values and integrals are read off those samples by plain numpy.
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid

from bondlift.numerics.dense import dense_solution
from bondlift.scissor.geometry import angle_at_height
from bondlift.scissor.presets import load_preset
from bondlift.scissor.reduced import ReducedClosedLoop
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import parse_lift

SAMPLE = 20e-6  # s: the reference's sampling interval

# the lift of issue 12: its 10 ms output samples missed the start-up torque spike by 7x
ISSUE_LIFT = """\
scissor_lift:
  name: issue12-sizing
  stages: 2
  link: {length: 3.8 m, mass: 45 kg}
  platform: {mass: 550 kg}
  slider: {mass: 15 kg}
  joints: {stiffness: 1e9 N*m^-1, damping: 2e5 N*s/m}   # not used by the exact formulation
  drive:
    type: motor
    motor: {resistance: 0.15 ohm, inductance: 0.6 mH, torque_constant: 0.25 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 8
    screw_lead: 12 mm
  controller: {kp: 150 V/m, ti: 5 s, td: 0.1 s, voltage_limit: 48 V,
               anti_windup: back_calculation}
scenario:
  initial_height: 4.6 m
  target_height: 5.4 m
  reference: step
  duration: 20 s
  output_step: 0.01 s
  formulation: exact
"""


def with_scenario(spec, **changes):
    return dataclasses.replace(spec, scenario=dataclasses.replace(spec.scenario, **changes))


def reference_motion(spec):
    """The reduced model's motion sampled every 20 us: a dict of numpy arrays (SI)."""
    model = ReducedClosedLoop.of(spec)
    theta0 = angle_at_height(spec.scenario.initial_height, spec.stages, spec.link.length)
    duration = spec.scenario.duration
    solution = solve_ivp(model.rhs(spec.scenario.target_height), (0.0, duration),
                         model.holding_state(theta0), method="Radau", rtol=1e-10, atol=1e-12,
                         dense_output=True)
    assert solution.success
    time = np.linspace(0.0, duration, int(round(duration / SAMPLE)) + 1)
    theta, rate, current, integral, filtered = solution.sol(time)
    n, L = spec.stages, spec.link.length
    motor, pid = spec.drive.motor, spec.controller
    error = spec.scenario.target_height - n * L * np.sin(theta)
    unlimited = pid.kp * error + integral + pid.kp * (error - filtered) / pid.tameness
    voltage = np.clip(unlimited, -pid.voltage_limit, pid.voltage_limit)
    ratio = model.motor_ratio(theta)
    body = model.body
    generalised = (motor.torque_constant * current - motor.viscous_friction * ratio * rate) \
        * ratio
    acceleration = (generalised - 0.5 * body.mass_derivative(theta) * rate**2
                    - body.potential_derivative(theta)) / body.mass(theta)
    # the links and platform, as one free body: the ground pins carry their weight and
    # the vertical inertial forces, sum m a_y = L (M_p n + m n^2) (cos th th'' - sin th th'^2)
    masses = spec.platform.mass + 2 * n * spec.link.mass
    vertical = L * (spec.platform.mass * n + spec.link.mass * n * n) * (
        np.cos(theta) * acceleration - np.sin(theta) * rate**2)
    return {"time": time, "platform_height": n * L * np.sin(theta),
            "support_force": spec.gravity * masses + vertical,
            "platform_velocity": n * L * np.cos(theta) * rate,
            "motor_current": current, "motor_torque": motor.torque_constant * current,
            "motor_speed": model.motor_ratio(theta) * rate,
            "electrical_power": voltage * current}


def peak(time, values):
    k = int(np.argmax(np.abs(values)))
    return abs(values[k]), time[k]


def rms(time, values):
    return np.sqrt(trapezoid(values**2, time) / (time[-1] - time[0]))


@pytest.fixture(scope="module")
def issue_case():
    spec = parse_lift(ISSUE_LIFT)
    return spec, run(prepare(spec)), reference_motion(spec)


@pytest.mark.parametrize("metric, column", [
    ("peak_motor_torque", "motor_torque"), ("peak_motor_current", "motor_current"),
    ("peak_platform_speed", "platform_velocity"), ("peak_electrical_power", "electrical_power"),
    ("peak_motor_speed", "motor_speed")])
def test_peaks_are_those_of_the_motion(issue_case, metric, column):
    spec, lift_run, reference = issue_case
    expected, when = peak(reference["time"], reference[column])
    assert lift_run.summary[metric] == pytest.approx(expected, rel=2e-3)
    key = f"time_of_{metric}"
    if key in lift_run.summary:
        assert lift_run.summary[key] == pytest.approx(when, abs=0.1e-3)


def test_the_output_samples_alone_miss_the_start_up_spike(issue_case):
    # the regression of issue 12: the peak of the 10 ms samples is far below the motion's
    _, lift_run, reference = issue_case
    sampled = np.max(np.abs(lift_run.series["motor_torque"]))
    true_peak, when = peak(reference["time"], reference["motor_torque"])
    assert when < 0.01 and sampled < 0.5 * true_peak
    assert lift_run.summary["peak_motor_torque"] == pytest.approx(true_peak, rel=2e-3)


@pytest.mark.parametrize("metric, column", [
    ("rms_motor_torque", "motor_torque"), ("rms_motor_current", "motor_current")])
def test_rms_values_are_integrals_of_the_motion(issue_case, metric, column):
    _, lift_run, reference = issue_case
    expected = rms(reference["time"], reference[column])
    assert lift_run.summary[metric] == pytest.approx(expected, rel=1e-3)


@pytest.fixture(scope="module")
def paper_case():
    # the paper's up move on the preset, exact formulation
    spec = with_scenario(load_preset("paper-2stage"), formulation="exact")
    return spec, run(prepare(spec)), reference_motion(spec)


@pytest.mark.parametrize("case", ["issue_case", "paper_case"])
def test_energy_is_the_integral_of_the_motion(case, request):
    _, lift_run, reference = request.getfixturevalue(case)
    energy = trapezoid(reference["electrical_power"], reference["time"])
    assert lift_run.summary["energy_drawn"] == pytest.approx(energy, rel=1e-3)


def test_settling_time_is_that_of_the_motion(paper_case):
    spec, lift_run, reference = paper_case
    target = spec.scenario.target_height
    band = 0.02 * abs(target - spec.scenario.initial_height)
    outside = np.nonzero(np.abs(reference["platform_height"] - target) > band)[0]
    assert outside[-1] + 1 < len(reference["time"])  # it settles within the run
    settled = reference["time"][outside[-1] + 1]
    assert lift_run.summary["settling_time_2pct"] == pytest.approx(settled, abs=1e-3)
    overshoot = (reference["platform_height"].max() - target) / abs(
        target - spec.scenario.initial_height) * 100
    assert lift_run.summary["overshoot"] == pytest.approx(overshoot, abs=1e-4)


@pytest.mark.parametrize("formulation", ["exact", "parasitic"])
def test_output_step_changes_no_peak_by_more_than_half_a_percent(formulation):
    spec = with_scenario(load_preset("paper-2stage"), duration=4.0, formulation=formulation)
    coarse = run(prepare(spec)).summary
    fine = run(prepare(with_scenario(spec, output_step=1e-4))).summary
    for metric in ("peak_motor_torque", "peak_motor_current", "peak_platform_speed",
                   "peak_electrical_power", "rms_motor_torque", "energy_drawn"):
        assert coarse[metric] == pytest.approx(fine[metric], rel=5e-3), metric


def test_paper_move_speed_warning_fires_on_the_true_peak(paper_case):
    # the paper-2stage up move: its peak platform speed is read off the motion, and the
    # EN 1570-1 warning follows it
    _, lift_run, reference = paper_case
    speed, _ = peak(reference["time"], reference["platform_velocity"])
    assert lift_run.summary["peak_platform_speed"] == pytest.approx(speed, rel=2e-3)
    fires = any("EN 1570-1" in w for w in lift_run.summary["warnings"])
    assert fires == (speed > 0.15)


@pytest.mark.parametrize("case", ["issue_case", "paper_case"])
def test_ground_support_peak_is_that_of_the_motion(case, request):
    # the vertical force the fixed pin and the slider pin take from the links (on A1 and
    # on B1: +fixed_y, -slide_y) against the reduced model's weight plus inertial forces
    spec, lift_run, reference = request.getfixturevalue(case)
    result = lift_run.result
    dense = dense_solution(result.model, result.time, result.states, result.parameters,
                           {"support": "pin_force_fixed_y - pin_force_slide_y"},
                           rtol=1e-4, floors={"support": 1.0})
    expected, when = peak(reference["time"], reference["support_force"])
    assert dense.peak("support").value == pytest.approx(expected, rel=2e-3)
    assert dense.peak("support").time == pytest.approx(when, abs=0.1e-3)
    sampled = np.max(np.abs(lift_run.series["pin_force_fixed_y"]
                            - lift_run.series["pin_force_slide_y"]))
    assert sampled <= expected * (1 + 1e-6)


def test_pin_envelopes_in_the_summary_are_peaks_of_the_motion(paper_case):
    spec, lift_run, reference = paper_case
    pins = lift_run.summary["structure"]["pin_forces"]
    series = lift_run.series
    for joint, envelope in pins.items():
        axes = [c for c in series if c.startswith(f"pin_force_{joint}_")]
        sampled = np.sqrt(sum(series[c] ** 2 for c in axes)).max()
        assert envelope["max_force"] >= sampled * (1 - 1e-6), joint
        height = np.interp(envelope["time"], reference["time"], reference["platform_height"])
        assert envelope["platform_height"] == pytest.approx(height, abs=1e-6)
    bending = lift_run.summary["structure"]["max_bending_moment"]
    assert bending["magnitude"] > 0 and bending["link"] in {f"{s}{i}" for s in "AB"
                                                           for i in (1, 2)}
