"""Controller design on the paper's lift (scissor/controllers.py, scissor/feedforward.py).

References written here, not bondlift's outputs:
- the feedforward's holding voltage against the virtual-work closed form
  ``u = R_a/K * g (M_p n + m n^2) cot(theta) l_s / (2 pi N_g)``;
- the state feedback's placed poles against the nonlinear lift's own linearisation;
- the PID closed loop composed in numpy against the lift's linearisation;
- the scheduled PID's dominant poles within 5% of the design height's over the stroke.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bondlift.numerics.linear import linearize
from bondlift.scissor import controllers as design
from bondlift.scissor.linear import linearize_lift
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare
from bondlift.scissor.spec import with_overrides

HEIGHTS = np.linspace(1.6, 6.8, 14)  # m: the schedule's span, between and on its points


@pytest.fixture(scope="module")
def paper():
    return load_preset("paper-2stage")


@pytest.fixture(scope="module")
def open_lift(paper):
    return design.open_loop(paper, jit=False)


@pytest.fixture(scope="module")
def variants(paper):
    return design.controller_variants(paper, jit=False)


def _poles(spec, height, compiled=None):
    """Poles of ``spec`` linearised at rest; ``compiled``: a lift of its structure to reuse."""
    prepared = prepare(spec, jit=False) if compiled is None else compiled.for_design(spec)
    return design.closed_loop_poles(
        linearize_lift(prepared, height=height, outputs=("platform_height",)).A)


def _deviation(poles, targets):
    """Largest distance of a target to its nearest pole, relative to the target."""
    return max(min(abs(p - t) for p in poles) / abs(t) for t in targets)


def test_feedforward_holding_voltage_is_the_virtual_work_closed_form(paper):
    spec = with_overrides(paper, {"controller.type": "feedforward_pid"})
    prepared = prepare(spec, jit=False)
    value = linearize(prepared.model, prepared.initial_state, time=-1.0,
                      outputs=("feedforward_voltage", "feedforward_torque"))
    n, length, height = 2, 4.0, 5.0
    theta = math.asin(height / (n * length))
    weight = 9.80665 * (550.0 * n + 45.0 * n**2)  # N: platform and links (virtual work)
    torque = weight / math.tan(theta) * 0.01 / (2 * math.pi * 10)  # N m at the motor
    outputs = value.operating_point.outputs
    assert outputs["feedforward_torque"] == pytest.approx(torque, rel=1e-12)
    assert outputs["feedforward_voltage"] == pytest.approx(0.1 * torque / 0.2, rel=1e-12)


def test_pid_closed_loop_in_numpy_is_the_lifts_own(paper, open_lift):
    plant = design.plant_at(open_lift, 5.0)
    composed = design.closed_loop_poles(design.pid_closed_loop(plant,
                                                               design.pid_gains_of(paper)))
    own = _poles(paper, 5.0)
    assert np.allclose(composed, own, rtol=1e-6)


def test_state_feedback_places_its_poles_on_the_nonlinear_lift(paper, open_lift):
    plant = design.plant_at(open_lift, 5.0)
    wanted = [-0.5 + 0.3j, -0.5 - 0.3j, -100.0 + 700.0j, -100.0 - 700.0j]
    gains = design.design_state_feedback(plant, wanted)
    poles = _poles(with_overrides(paper, gains.overrides()), 5.0, open_lift)
    assert len(poles) == 4
    # linearising the compiled lift: exact Jacobians, so round-off in the eigenvalues only
    assert _deviation(poles, wanted) < 1e-6


def test_lqr_design_is_stable_and_consistent(paper, open_lift):
    plant = design.plant_at(open_lift, 5.0)
    gains = design.design_state_feedback(plant, weights=[1e2, 1.0, 1e-4, 1.0])
    poles = _poles(with_overrides(paper, gains.overrides()), 5.0, open_lift)
    assert np.all(poles.real < 0)
    assert _deviation(poles, gains.poles) < 1e-6


def test_scheduled_pid_keeps_the_dominant_poles_within_5_percent(paper, open_lift, variants):
    targets = design.dominant_poles(design.closed_loop_poles(design.pid_closed_loop(
        design.plant_at(open_lift, 5.0), design.pid_gains_of(paper))))
    scheduled = prepare(variants["scheduled_pid"], jit=False)
    fixed = prepare(paper, jit=False)
    worst = {"scheduled": 0.0, "fixed": 0.0}
    for height in HEIGHTS:
        for name, prepared in (("scheduled", scheduled), ("fixed", fixed)):
            poles = design.closed_loop_poles(linearize_lift(
                prepared, height=float(height), outputs=("platform_height",)).A)
            worst[name] = max(worst[name], _deviation(poles, targets))
    assert worst["scheduled"] < 0.05
    assert worst["fixed"] > 0.2  # the paper's fixed gains: its poles move by tens of percent


def test_feedforward_torque_is_the_inverse_dynamics_of_the_bond_graph(paper):
    """Against scissor.inverse: the exact lift driven along the profile by an ideal
    constraint on the slider (a separate model and simulation)."""
    from bondlift.scissor.inverse import inverse_dynamics
    from bondlift.scissor.simulation import run

    spec = with_overrides(paper, {"controller.type": "feedforward_pid",
                                  "scenario.reference": "scurve", "scenario.max_speed": 0.2,
                                  "scenario.max_acceleration": 0.2, "scenario.duration": 7.0})
    lift_run = run(prepare(spec, jit=False), columns=())  # the summary's columns only
    feedforward = np.asarray(lift_run.result.select(["feedforward_torque"])["feedforward_torque"])
    inverse = inverse_dynamics(spec, 0.2, 0.2)
    assert np.allclose(lift_run.result.time, inverse.time)
    # the profile's acceleration steps at 0, 1, 5 and 6 s; inverse.py differentiates the
    # slider velocity numerically (numpy.gradient), which straddles those steps
    corners = np.array([0.0, 1.0, 5.0, 6.0])
    smooth = np.min(np.abs(inverse.time[:, None] - corners[None, :]), axis=1) > 0.015
    peak = np.max(np.abs(inverse.motor_torque))
    assert np.max(np.abs(feedforward - inverse.motor_torque)[smooth]) < 1e-5 * peak



def test_tune_poles_places_every_pole_of_a_state_feedback(paper):
    from bondlift.scissor.studies.tuning import dominant_pair, tune_poles

    tuning = tune_poles(paper, 10.0, 0.9, controller="state_feedback", jit=False)
    omega = 4.0 / (0.9 * 10.0)  # rad/s: a second-order pair settling within 2% in 10 s
    assert np.allclose(dominant_pair(10.0, 0.9),
                       [complex(-0.9 * omega, omega * math.sqrt(1 - 0.81)),
                        complex(-0.9 * omega, -omega * math.sqrt(1 - 0.81))], rtol=1e-12)
    assert tuning.tuned.controller.type == "state_feedback"
    assert len(tuning.lift_poles) == 4
    assert tuning.placement_error < 1e-6


def test_loop_margins_of_a_p_controller_on_an_integrator_with_a_lag():
    """G = 1/(s (s + 1)), C = kp: |L(j w_c)| = 1 at w_c^2 = (sqrt(1 + 4 kp^2) - 1)/2 and
    PM = 90 deg - atan(w_c); the phase never reaches -180 deg (no gain margin)."""
    plant = design.Plant(0.0, np.array([[0.0, 1.0], [0.0, -1.0]]), np.array([0.0, 1.0]),
                         np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]), ("x", "v"))
    kp = 2.0
    margins = design.loop_margins(plant, design.PidGains(kp, math.inf, 0.0))
    crossover = math.sqrt((math.sqrt(1 + 4 * kp**2) - 1) / 2)
    # linear interpolation on a 4000-point logarithmic grid: about 1e-5
    assert margins.crossover == pytest.approx(crossover, rel=1e-4)
    assert margins.phase_margin == pytest.approx(90 - math.degrees(math.atan(crossover)),
                                                 rel=1e-4)
    assert margins.gain_margin is None


def test_the_gain_margin_puts_a_closed_loop_pole_on_the_imaginary_axis(paper, open_lift):
    """Independent of the frequency sweep: the state-space closed loop with kp times the
    gain margin has a pole at +-j (phase crossover)."""
    plant = design.plant_at(open_lift, 5.0)
    gains = design.pid_gains_of(paper)
    margins = design.loop_margins(plant, gains)
    assert margins.phase_margin > 45 and margins.gain_margin > 2  # the paper's gains
    scaled = design.PidGains(gains.kp * margins.gain_margin, gains.ti, gains.td,
                             gains.tameness)
    poles = design.closed_loop_poles(design.pid_closed_loop(plant, scaled))
    edge = poles[np.argmax(poles.real)]
    # grid interpolation: about 1e-4 in frequency, so in the pole's place
    assert abs(edge.real) < 1e-3 * abs(edge)
    assert abs(edge.imag) == pytest.approx(margins.phase_crossover, rel=1e-3)
