"""The reduced 1-DOF scissor-lift model (paper-notes s. 6): for validation only.

The bond graph model must agree with it; it must never replace the bond graph.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp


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
