"""The reduced 1-DOF scissor-lift model (paper-notes s. 6): for validation only.

The bond graph model must agree with it; it must never replace the bond graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.integrate import solve_ivp

from bondlift.errors import ModelError

if TYPE_CHECKING:
    from bondlift.scissor.spec import LiftSpec


@dataclass(frozen=True)
class ReducedLift:
    """Lagrangian 1-DOF model in theta.

    Parameters
    ----------
    stages, length, link_mass, platform_mass, slider_mass, gravity
        n, L (m), m (kg), M_p (kg), m_s (kg), g (m/s^2).
    rotor_inertia, gear_ratio, screw_lead
        J_m (kg m^2), N_g, l_s (m) of a motor drive; rotor_inertia 0 for none.
    """

    stages: int
    length: float
    link_mass: float
    platform_mass: float
    slider_mass: float
    gravity: float = 9.80665
    rotor_inertia: float = 0.0
    gear_ratio: float = 1.0
    screw_lead: float = 1.0

    def mass(self, theta: float) -> float:
        """Generalised inertia M(theta) (kg m^2)."""
        n, L, m = self.stages, self.length, self.link_mass
        s, c = np.sin(theta), np.cos(theta)
        J = m * L * L / 12.0
        links = sum(2 * (m * ((L / 2) ** 2 * s * s + ((i - 0.5) * L) ** 2 * c * c) + J)
                    for i in range(1, n + 1))
        rotor = self.rotor_inertia * (2 * np.pi * self.gear_ratio * L * s / self.screw_lead) ** 2
        return links + self.platform_mass * (n * L * c) ** 2 + self.slider_mass * (L * s) ** 2 \
            + rotor

    def mass_derivative(self, theta: float, step: float = 1e-6) -> float:
        return (self.mass(theta + step) - self.mass(theta - step)) / (2 * step)

    def potential_derivative(self, theta: float) -> float:
        """dV/dtheta with V = g L sin(theta) (M_p n + m n^2) (N m)."""
        n = self.stages
        return self.gravity * self.length * np.cos(theta) * (
            self.platform_mass * n + self.link_mass * n * n)

    def rhs(self, slider_force):
        """Right-hand side of (theta, theta') for a slider force F(t) (N, +x)."""
        def f(t, y):
            theta, rate = y
            generalised = slider_force(t) * (-self.length * np.sin(theta))  # F ds/dtheta
            acceleration = (generalised - 0.5 * self.mass_derivative(theta) * rate ** 2
                            - self.potential_derivative(theta)) / self.mass(theta)
            return [rate, acceleration]
        return f

    def simulate(self, theta0: float, slider_force, t_eval: np.ndarray,
                 rate0: float = 0.0) -> np.ndarray:
        """theta(t) (rad) on ``t_eval`` at tight tolerance (rtol 1e-11)."""
        solution = solve_ivp(self.rhs(slider_force), (t_eval[0], t_eval[-1]), [theta0, rate0],
                             t_eval=t_eval, rtol=1e-11, atol=1e-13, method="DOP853")
        return solution.y[0]


@dataclass(frozen=True)
class ReducedClosedLoop:
    """The reduced 1-DOF lift with the paper's drive and controller (validation only).

    States ``(theta, theta', i, I, z)``: link angle (rad), its rate (rad/s), armature
    current (A), PID integral action (V) and derivative-filter state (m). The motor
    turns ``d theta_m / d theta = 2 pi N_g L sin(theta) / l_s`` per link radian; the PID is
    the 20-sim form with a voltage clip and back-calculation anti-windup (tracking time
    ``sqrt(ti td)``), on the error ``target - n L sin(theta)``.

    Parameters
    ----------
    body
        The mechanism, with the rotor inertia reflected (``rotor_inertia`` etc.).
    resistance, inductance, torque_constant, viscous_friction
        R_a (ohm), L_a (H), K (N m/A), b_m (N m s/rad).
    kp, ti, td, tameness, voltage_limit
        Controller: V/m, s, s, -, V.
    """

    body: ReducedLift
    resistance: float
    inductance: float
    torque_constant: float
    viscous_friction: float
    kp: float
    ti: float
    td: float
    tameness: float
    voltage_limit: float

    def motor_ratio(self, theta: float) -> float:
        b = self.body
        return 2 * np.pi * b.gear_ratio * b.length * np.sin(theta) / b.screw_lead

    def rhs(self, target: float):
        """Right-hand side for a step to ``target`` (m) at t = 0."""
        b = self.body
        height = b.stages * b.length
        tracking = np.sqrt(self.ti * self.td)
        filter_time = self.tameness * self.td

        def f(t, y):
            theta, rate, current, integral, filtered = y
            error = target - height * np.sin(theta)
            unlimited = self.kp * error + integral + self.kp * (error - filtered) / self.tameness
            voltage = min(max(unlimited, -self.voltage_limit), self.voltage_limit)
            ratio = self.motor_ratio(theta)
            speed = ratio * rate
            generalised = (self.torque_constant * current - self.viscous_friction * speed) * ratio
            acceleration = (generalised - 0.5 * b.mass_derivative(theta) * rate**2
                            - b.potential_derivative(theta)) / b.mass(theta)
            return [rate, acceleration,
                    (voltage - self.resistance * current - self.torque_constant * speed)
                    / self.inductance,
                    self.kp / self.ti * error + (voltage - unlimited) / tracking,
                    (error - filtered) / filter_time]
        return f

    def holding_state(self, theta0: float) -> list[float]:
        """At rest at ``theta0``: holding current, integral preloaded, filter settled."""
        current = self.body.potential_derivative(theta0) / (
            self.torque_constant * self.motor_ratio(theta0))
        return [theta0, 0.0, current, self.resistance * current, 0.0]

    def simulate(self, theta0: float, target: float, t_eval: np.ndarray, rtol: float = 1e-11,
                 atol: float = 1e-12, method: str = "Radau") -> np.ndarray:
        """Platform height (m) on ``t_eval`` for the move from ``theta0`` to ``target``."""
        solution = solve_ivp(self.rhs(target), (t_eval[0], t_eval[-1]),
                             self.holding_state(theta0), t_eval=t_eval, method=method,
                             rtol=rtol, atol=atol, max_step=float(np.min(np.diff(t_eval))))
        return self.body.stages * self.body.length * np.sin(solution.y[0])

    @classmethod
    def of(cls, spec: LiftSpec) -> ReducedClosedLoop:
        """From a lift with a motor drive and controller.

        Parameters
        ----------
        spec
            The lift (``spec.drive.type == "motor"``).

        Returns
        -------
        ReducedClosedLoop
            Its numbers, by keyword.
        """
        motor, drive, pid = spec.drive.motor, spec.drive, spec.controller
        assert motor is not None and pid is not None, "a motor drive has both"
        assert drive.gear_ratio is not None and drive.screw_lead is not None
        if pid.ti is None or pid.voltage_limit is None:
            raise ModelError("the reduced closed loop is the paper's PID with an integral "
                             "time and a voltage limit: give controller.ti and "
                             "controller.voltage_limit", "scissor_lift.controller")
        body = ReducedLift(stages=spec.stages, length=spec.link.length,
                           link_mass=spec.link.mass, platform_mass=spec.platform.mass,
                           slider_mass=spec.slider.mass, gravity=spec.gravity,
                           rotor_inertia=motor.rotor_inertia, gear_ratio=drive.gear_ratio,
                           screw_lead=drive.screw_lead)
        return cls(body=body, resistance=motor.resistance, inductance=motor.inductance,
                   torque_constant=motor.torque_constant,
                   viscous_friction=motor.viscous_friction, kp=pid.kp, ti=pid.ti, td=pid.td,
                   tameness=pid.tameness, voltage_limit=pid.voltage_limit)
