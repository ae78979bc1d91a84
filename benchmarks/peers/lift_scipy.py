r"""Peer: the reduced 1-DOF lift equation written by hand, integrated with scipy.

This is what a user would write instead of a bond graph: Lagrange's equation
in the link angle :math:`\theta` (paper-notes s. 6), derived here from the
geometry of paper-notes s. 2 (independently of ``bondlift.scissor.reduced``).

Derivation
----------
Stage ``i`` (``i = 1..n``) has two links whose centres sit at
:math:`(s/2,\ (i - 1/2) L\sin\theta)` with :math:`s = L\cos\theta`; both turn
at the rate :math:`\pm\dot\theta`.  The centre velocity is
:math:`\dot\theta\,(-\tfrac L2\sin\theta,\ (i-\tfrac12)L\cos\theta)`, the
platform moves with :math:`\dot H = nL\cos\theta\,\dot\theta` and the slider
with :math:`\dot s = -L\sin\theta\,\dot\theta`.  The kinetic energy is
:math:`\tfrac12 M(\theta)\dot\theta^2` with

.. math::

    M(\theta) = C_0 + A\sin^2\theta + B\cos^2\theta, \qquad
    C_0 = 2n\,\frac{mL^2}{12}, \quad
    A = 2n\,m\frac{L^2}{4} + m_s L^2, \quad
    B = 2mL^2\sum_{i=1}^n (i-\tfrac12)^2 + M_p n^2L^2,

where :math:`\sum_{i=1}^n (i-\tfrac12)^2 = n(4n^2-1)/12`, so
:math:`M'(\theta) = 2\sin\theta\cos\theta\,(A - B)`.  The potential energy is
:math:`V = g\,(M_p\,nL\sin\theta + \sum_i 2m(i-\tfrac12)L\sin\theta)
= gL\sin\theta\,(M_p n + m n^2)`, and a horizontal slider force :math:`F`
does the generalised force :math:`Q = F\,ds/d\theta = -FL\sin\theta`.
Lagrange's equation is

.. math::

    M(\theta)\,\ddot\theta + \tfrac12 M'(\theta)\,\dot\theta^2 + V'(\theta) = Q .

State ``y = (theta, omega)`` (rad, rad/s); ``H = n L sin(theta)`` (m).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from benchmarks.peers import lift_reference as lift

__all__ = [
    "MATCHED_ATOL",
    "MATCHED_RTOL",
    "build_scipy",
    "coefficients",
    "rhs",
    "scipy_lift",
]

FloatArray = NDArray[np.float64]
Result = tuple[FloatArray, FloatArray]

MATCHED_RTOL: float = 5.0e-4
"""RK45 relative tolerance whose error matches bondlift's parasitic model (-).

bondlift's compliant pins (k = 1e8 N/m) put its height about 7.5e-6 m off the
rigid reference at any solver tolerance; RK45 at ``rtol = 5e-4`` (with the
default ``atol``) is about as accurate (7e-6 m); at ``rtol = 1e-6`` it is
200 times more accurate (4e-8 m)."""
MATCHED_ATOL: float = lift.ATOL
"""Absolute tolerance paired with :data:`MATCHED_RTOL` (rad, rad/s)."""


def coefficients() -> tuple[float, float, float, float]:
    """Coefficients of the generalised inertia and potential.

    Returns
    -------
    c0, a, b : float
        ``M(theta) = c0 + a sin^2(theta) + b cos^2(theta)`` (kg m^2).
    cv : float
        ``V(theta) = cv sin(theta)`` (N m).
    """
    n, length, m = lift.STAGES, lift.L, lift.LINK_MASS
    c0 = 2 * n * m * length**2 / 12.0
    a = 2 * n * m * length**2 / 4.0 + lift.SLIDER_MASS * length**2
    b = 2 * m * length**2 * n * (4 * n**2 - 1) / 12.0 + lift.PLATFORM_MASS * (n * length) ** 2
    cv = lift.G * length * (lift.PLATFORM_MASS * n + m * n**2)
    return c0, a, b, cv


def rhs(force: float = lift.SLIDER_FORCE) -> Callable[[float, FloatArray], list[float]]:
    """Right-hand side of the reduced lift equation for a constant slider force.

    Parameters
    ----------
    force : float, optional
        Horizontal slider force (N, +x away from the fixed pin).

    Returns
    -------
    Callable[[float, numpy.ndarray], list[float]]
        ``f(t, y) -> [theta', omega']`` with ``y = (theta, omega)``
        (rad, rad/s; derivatives in rad/s, rad/s^2).
    """
    c0, a, b, cv = coefficients()
    length = lift.L

    def f(t: float, y: FloatArray) -> list[float]:
        theta, omega = y
        s, c = math.sin(theta), math.cos(theta)
        mass = c0 + a * s * s + b * c * c
        dmass = 2.0 * s * c * (a - b)
        q = -force * length * s
        return [omega, (q - 0.5 * dmass * omega * omega - cv * c) / mass]

    return f


def build_scipy(
    rtol: float = lift.RTOL, atol: float = lift.ATOL, method: str = "RK45"
) -> Callable[[], Result]:
    """Build the scipy peer: ``solve_ivp`` on the hand-written reduced equation.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (rad, rad/s).
    method : str, optional
        ``solve_ivp`` method (the non-stiff default ``"RK45"``; ``"LSODA"``,
        ``"DOP853"``, ... also work).

    Returns
    -------
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation and returning
        ``(t, H)``: output times (s) and platform height (m), both of shape
        ``(N_OUT,)``.
    """
    return lift.ivp_runner(rhs(), method, rtol, atol)


def scipy_lift(rtol: float = lift.RTOL, atol: float = lift.ATOL, method: str = "RK45") -> Result:
    """Build and run the scipy peer; see :func:`build_scipy`.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (rad, rad/s).
    method : str, optional
        ``solve_ivp`` method.

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    H : numpy.ndarray
        Platform height (m), shape ``(N_OUT,)``.
    """
    return build_scipy(rtol, atol, method)()
