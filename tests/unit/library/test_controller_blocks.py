"""Controller blocks of library/control/controllers.py against closed forms.

- state feedback with integral action on a unit mass (x'' = u): the closed loop's
  characteristic polynomial is s^3 + k_v s^2 + kp s + kp/ti, its roots by numpy;
- the scheduled PID's gain is the linear interpolation of its table (numpy.interp);
- the feedforward PID's output is kp e + feedforward.
"""

from __future__ import annotations

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.library.control import (
    feedforward_pid,
    piecewise_linear,
    scheduled_pid,
    state_feedback,
)
from bondlift.numerics.linear import linearize


def test_state_feedback_on_a_unit_mass_has_the_closed_form_poles():
    kp, kv, ti = 6.0, 4.0, 3.0
    bg = BondGraph("mass")
    bg.instantiate("control", state_feedback(kp, {"velocity": kv}, ti),
                   inputs={"error": "-position", "velocity": "velocity"})
    bg.integrator("position", "velocity")
    bg.integrator("velocity", "control.output")
    model = compile_system(derive_equations(bg))
    system = linearize(model, np.zeros(len(model.state_names)))
    expected = np.roots([1.0, kv, kp, kp / ti])
    # exact Jacobians and a 3x3 eigenproblem: round-off only
    assert np.allclose(np.sort_complex(system.eigenvalues), np.sort_complex(expected),
                       rtol=1e-9, atol=1e-12)


def test_scheduled_pid_gain_is_the_table_interpolated():
    heights, gains = [1.0, 2.0, 4.0], [10.0, 20.0, 40.0]
    bg = BondGraph("table")
    bg.instantiate("control", scheduled_pid(heights, gains),
                   inputs={"error": "1", "scheduling": "t"})
    bg.integrator("clock", "1")
    result = simulate(compile_system(derive_equations(bg)), 5.0, 0.25)
    expected = np.interp(result.time, heights, gains)  # constant beyond the ends
    assert np.allclose(result["control.output"], expected, rtol=1e-12, atol=1e-12)


def test_feedforward_pid_adds_the_feedforward_before_the_limit():
    bg = BondGraph("ff")
    bg.instantiate("control", feedforward_pid(2.0, limit=5.0),
                   inputs={"error": "0.5", "feedforward": "t"})
    bg.integrator("clock", "1")
    result = simulate(compile_system(derive_equations(bg)), 6.0, 0.5)
    expected = np.clip(2.0 * 0.5 + result.time, -5.0, 5.0)
    assert np.allclose(result["control.output"], expected, rtol=1e-12, atol=1e-12)


def test_piecewise_linear_needs_one_value_per_point():
    with pytest.raises(ModelError, match="as many values as points"):
        piecewise_linear("x", ["1", "2"], ["3"])


def test_scheduled_pid_refuses_heights_that_do_not_increase():
    with pytest.raises(ModelError, match="increasing"):
        scheduled_pid([2.0, 1.0], [1.0, 2.0])


SPEED_FEEDBACK = """
bondgraph: speed_feedback
elements:
  speed:   {type: Sensor, expression: motor.speed}
  current: {type: Sensor, expression: motor.current}
  control: {type: StateFeedback, kp: "0.2", ti: "0.5 s", feedback: {current: "1.5"},
            inputs: {error: "100 - speed.value", current: current.value}}
  supply:  {type: VoltageSource, inputs: {u: control.output}}
  motor:   {type: DCMotor, resistance: "2 ohm", inductance: "50 mH",
            torque_constant: "0.1 N*m/A", rotor_inertia: "0.01 kg*m^2",
            viscous_friction: "2e-3 N*m*s/rad"}
bonds:
  - [supply.electrical, motor.electrical]
"""


def test_state_feedback_from_a_netlist_has_the_closed_form_poles():
    from bondlift import parse_netlist
    from bondlift.library.registry import COMPONENTS

    model = compile_system(derive_equations(parse_netlist(SPEED_FEEDBACK, COMPONENTS).graph))
    system = linearize(model, np.zeros(len(model.state_names)))
    # states i, w, I: L i' = u - R i - K w, J w' = K i - B w, I' = (kp/ti)(w_ref - w),
    # u = I + kp (w_ref - w) - kc i
    R, L, K, J, B, kp, ti, kc = 2.0, 0.05, 0.1, 0.01, 2e-3, 0.2, 0.5, 1.5
    a = np.array([[-(R + kc) / L, -(K + kp) / L, 1 / L],
                  [K / J, -B / J, 0.0],
                  [0.0, -kp / ti, 0.0]])
    assert np.allclose(np.sort_complex(system.eigenvalues),
                       np.sort_complex(np.linalg.eigvals(a)), rtol=1e-9)
