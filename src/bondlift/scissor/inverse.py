"""Inverse dynamics: the drive effort that moves the lift along a prescribed profile.

The exact lift (ideal pins) is driven by an *ideal constraint* on the slider: its
velocity is held at the value the platform-height profile demands, and the constraint's
Lagrange multiplier is the slider force needed (N, +x away from the fixed pin). The
motor torque follows through the screw and gearbox, with the rotor's inertia and
viscous friction. For motor sizing along a set-point profile without a controller.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bondlift.core.equations import derive_equations
from bondlift.errors import ModelError
from bondlift.library.control import setpoint_ramp, setpoint_scurve
from bondlift.numerics.compiled import compile_system
from bondlift.numerics.simulate import simulate
from bondlift.scissor.model import build_mechanism
from bondlift.scissor.simulation import design_of
from bondlift.scissor.spec import LiftSpec


@dataclass
class InverseRun:
    """Time series (SI) of the drive along a prescribed motion."""

    time: np.ndarray
    platform_height: np.ndarray
    slider_velocity: np.ndarray
    slider_force: np.ndarray
    motor_speed: np.ndarray | None
    motor_torque: np.ndarray | None

    @property
    def peak_motor_torque(self) -> float | None:
        return None if self.motor_torque is None else float(np.abs(self.motor_torque).max())

    @property
    def rms_motor_torque(self) -> float | None:
        if self.motor_torque is None:
            return None
        return float(np.sqrt(np.trapezoid(self.motor_torque**2, self.time)
                             / (self.time[-1] - self.time[0])))


def inverse_dynamics(spec: LiftSpec, max_speed: float, max_acceleration: float | None = None,
                     rtol: float = 1e-9, atol: float = 1e-11) -> InverseRun:
    """Drive effort along an S-curve (or, without ``max_acceleration``, a ramp) profile.

    Parameters
    ----------
    spec
        The lift (its scenario's initial and target heights and duration are used).
    max_speed, max_acceleration
        Profile limits on the platform (m/s, m/s^2).
    rtol, atol
        Solver tolerances.

    Returns
    -------
    InverseRun
    """
    scenario = spec.scenario
    design = design_of(spec)
    n = spec.stages
    lift = build_mechanism(design, scenario.initial_height, "exact")
    start, end = scenario.initial_height, scenario.target_height
    profile = (setpoint_scurve(start, end, max_speed, max_acceleration, 0.0)
               if max_acceleration is not None else setpoint_ramp(start, end, max_speed, 0.0))
    lift.instantiate("profile", profile)
    # dH/dt = -n cot(theta) ds/dt, so ds/dt = -tan(theta) dH/dt / n
    lift.add("drive", "MSf", constraint=True,
             flow=f"-tan(lift_angle)*profile.speed/{n}")
    lift.connect("drive", "slider.x")
    lift.signal("slider_force", "drive.e")
    model = compile_system(derive_equations(lift))
    result = simulate(model, scenario.duration, scenario.output_step, rtol=rtol, atol=atol,
                      method="adams")
    velocity = result["slider_velocity"]
    force = result["slider_force"]
    acceleration = np.gradient(velocity, result.time)
    speed = torque = None
    if spec.drive.type == "motor":
        motor, drive = spec.drive.motor, spec.drive
        if motor is None or drive.gear_ratio is None or drive.screw_lead is None:
            raise ModelError("a motor drive needs its motor, gear_ratio and screw_lead",
                             "scissor_lift.drive")
        ratio = 2 * np.pi * drive.gear_ratio / drive.screw_lead  # motor rad per slider metre
        speed = -ratio * velocity
        torque = (-force / ratio - motor.rotor_inertia * ratio * acceleration
                  + motor.viscous_friction * speed)
        # the rotor's inertia and friction are carried by the motor, not the slider force
    return InverseRun(result.time, result["platform_height"], velocity, force, speed, torque)
