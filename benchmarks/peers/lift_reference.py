r"""The ``passive_lift`` workload: parameters, output grid and a tight reference.

System
------
A 2-stage scissor lift (paper-notes s. 2): ``2 * STAGES`` uniform links of
length ``L`` (m), mass ``LINK_MASS`` (kg) and centroidal inertia
``m L**2 / 12`` (kg m^2), crossed at their centres; a slider of mass
``SLIDER_MASS`` (kg) on the base; a platform (with payload) of mass
``PLATFORM_MASS`` (kg); gravity ``G`` (m/s^2).  Every link makes the angle
:math:`\theta` with the horizontal, the platform height is
:math:`H = n L \sin\theta` and the slider position :math:`s = L\cos\theta`.

The lift starts at rest at ``H0`` (m).  A constant horizontal slider force
``SLIDER_FORCE = FORCE_FRACTION * HOLDING_FORCE`` (N, +x away from the fixed
pin) acts, where the static holding force is

.. math::

    F_{hold} = -n\,(W + W_a/2)\cot\theta_0,

W the platform weight and :math:`W_a` the weight of all links.  The force is
too small to hold the load, so the lift sinks (about 0.13 m in
``T_END`` = 0.5 s).  Output every ``DT_OUT`` s.

Reference
---------
:func:`reference` is *not* an ODE solution.  The rigid 1-DOF lift is
conservative, so with the generalised inertia :math:`M(\theta)` and
potential :math:`V(\theta)` (paper-notes s. 6, coefficients derived in
:mod:`benchmarks.peers.lift_scipy`) energy gives

.. math::

    \tfrac12 M(\theta)\dot\theta^2 = T(\theta)
      = V(\theta_0) - V(\theta) + F\,(s(\theta) - s(\theta_0)),

and the time to fall to :math:`\theta` is the quadrature
:math:`t(\theta) = \int_\theta^{\theta_0} d\varphi / \sqrt{2T(\varphi)/M(\varphi)}`.
With :math:`\varphi = \theta_0 - u^2` the inverse-square-root singularity at
the start disappears and, writing :math:`T` with half-angle identities, the
integrand is free of cancellation.  It is evaluated with mpmath (tanh-sinh,
30 digits) and inverted for :math:`\theta(t_k)` by Newton's method, so
:math:`H_{ref}(t_k)` is exact to float64 round-off (about 1e-15 m).
Checks (:mod:`benchmarks.peers.check_lift`): a DOP853 solution of the
hand-written equation at ``rtol = 1e-12`` agrees to 2e-13 m, bondlift's
``ReducedLift`` (``rtol = 1e-11``) to 2e-12 m, and MuJoCo with RK4 and stiff
constraints converges towards it (3e-9 m at a 0.5 ms step).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable

import mpmath as mp
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

__all__ = [
    "ATOL",
    "DT_OUT",
    "FORCE_FRACTION",
    "G",
    "H0",
    "HOLDING_FORCE",
    "L",
    "LINK_MASS",
    "N_OUT",
    "PLATFORM_MASS",
    "RTOL",
    "S0",
    "SLIDER_FORCE",
    "SLIDER_MASS",
    "STAGES",
    "T_END",
    "THETA0",
    "height",
    "max_error",
    "output_grid",
    "reference",
]

FloatArray = NDArray[np.float64]

# --------------------------------------------------------------------------
# Parameters (SI units)
# --------------------------------------------------------------------------
STAGES: int = 2
"""Number of stages n (-)."""
L: float = 4.0
"""Link length, pin to pin (m)."""
LINK_MASS: float = 45.0
"""Mass of one link (kg)."""
PLATFORM_MASS: float = 550.0
"""Platform plus payload mass (kg)."""
SLIDER_MASS: float = 15.0
"""Slider mass (kg)."""
G: float = 9.80665
"""Gravitational acceleration, acting in -z (m/s^2)."""
H0: float = 5.0
"""Initial platform height (m)."""
FORCE_FRACTION: float = 0.9
"""Applied slider force as a fraction of the static holding force (-)."""
T_END: float = 5.0e-1
"""End time of the simulation (s)."""
DT_OUT: float = 1.0e-2
"""Output spacing (s)."""
N_OUT: int = int(round(T_END / DT_OUT)) + 1
"""Number of output points, including t = 0 (-)."""
RTOL: float = 1.0e-6
"""Default relative tolerance of the ODE peers (-)."""
ATOL: float = 1.0e-8
"""Default absolute tolerance of the ODE peers (state units)."""

THETA0: float = math.asin(H0 / (STAGES * L))
"""Initial link angle to the horizontal (rad)."""
S0: float = L * math.cos(THETA0)
"""Initial slider position from the fixed pin (m)."""
HOLDING_FORCE: float = (
    -STAGES * (PLATFORM_MASS * G + 0.5 * 2 * STAGES * LINK_MASS * G) / math.tan(THETA0)
)
"""Static holding force at ``H0`` (N, +x away from the fixed pin; negative = pull)."""
SLIDER_FORCE: float = FORCE_FRACTION * HOLDING_FORCE
"""Constant slider force applied for t >= 0 (N)."""


def output_grid() -> FloatArray:
    """Return the output time grid.

    Returns
    -------
    numpy.ndarray
        Shape ``(N_OUT,)``, times ``0, DT_OUT, ..., T_END`` (s).
    """
    return np.linspace(0.0, T_END, N_OUT)


def height(theta: FloatArray) -> FloatArray:
    """Platform height ``H = n L sin(theta)``.

    Parameters
    ----------
    theta : numpy.ndarray
        Link angle (rad).

    Returns
    -------
    numpy.ndarray
        Platform height (m), same shape as ``theta``.
    """
    return STAGES * L * np.sin(theta)


# --------------------------------------------------------------------------
# Energy quadrature in multiple precision
# --------------------------------------------------------------------------
def _mp_model() -> tuple[mp.mpf, ...]:
    """Exact-decimal parameters and coefficients in the current mp precision."""
    n = mp.mpf(STAGES)
    length, m = mp.mpf(str(L)), mp.mpf(str(LINK_MASS))
    mp_, ms, g = mp.mpf(str(PLATFORM_MASS)), mp.mpf(str(SLIDER_MASS)), mp.mpf(str(G))
    theta0 = mp.asin(mp.mpf(str(H0)) / (n * length))
    # M(theta) = c0 + a sin^2 + b cos^2 (see lift_scipy for the derivation)
    c0 = n * m * length**2 / 6
    a = n * m * length**2 / 2 + ms * length**2
    b = m * length**2 * n * (4 * n**2 - 1) / 6 + mp_ * n**2 * length**2
    cv = g * length * (mp_ * n + m * n**2)  # V = cv sin(theta)
    hold = -n * (mp_ * g + n * m * g) * mp.cos(theta0) / mp.sin(theta0)
    force = mp.mpf(str(FORCE_FRACTION)) * hold
    return theta0, c0, a, b, cv, force, length


def _integrand(u: mp.mpf, p: tuple[mp.mpf, ...]) -> mp.mpf:
    r"""``dt/du`` with ``theta = theta0 - u**2``, free of cancellation.

    ``T = 2 sin(d/2) [cv cos(theta0 - d/2) + F L sin(theta0 - d/2)]`` with
    ``d = u**2`` (half-angle identities), so ``T / u**2`` is evaluated
    without subtracting nearly equal numbers.
    """
    theta0, c0, a, b, cv, force, length = p
    d = u * u
    half = d / 2
    ratio = mp.sin(half) / half if half != 0 else mp.mpf(1)  # 2 sin(d/2) / d
    t_over_d = ratio * (cv * mp.cos(theta0 - half) + force * length * mp.sin(theta0 - half))
    theta = theta0 - d
    mass = c0 + a * mp.sin(theta) ** 2 + b * mp.cos(theta) ** 2
    return 2 / mp.sqrt(2 * t_over_d / mass)


def _float_guess(times: FloatArray) -> FloatArray:
    """A float64 ODE solution, only used as the Newton starting point."""
    p = [float(v) for v in _mp_model()]
    theta0, c0, a, b, cv, force, length = p

    def rhs(t: float, y: FloatArray) -> list[float]:
        th, w = y
        s, c = math.sin(th), math.cos(th)
        mass = c0 + a * s * s + b * c * c
        dmass = 2.0 * s * c * (a - b)
        return [w, (-force * length * s - cv * c - 0.5 * dmass * w * w) / mass]

    sol = solve_ivp(
        rhs, (0.0, times[-1]), [theta0, 0.0], t_eval=times, method="DOP853", rtol=1e-12, atol=1e-14
    )
    return sol.y[0]


@functools.lru_cache(maxsize=1)
def _reference_height(dps: int = 30) -> FloatArray:
    """Reference heights on the output grid (cached, read-only)."""
    times = output_grid()
    guess = _float_guess(times)
    out = np.empty(N_OUT)
    with mp.workdps(dps):
        p = _mp_model()
        theta0 = p[0]
        out[0] = float(STAGES * p[6] * mp.sin(theta0))
        for k in range(1, N_OUT):
            tk = mp.mpf(k) * mp.mpf(str(DT_OUT))
            w = mp.sqrt(max(theta0 - mp.mpf(float(guess[k])), mp.mpf(0)))
            for _ in range(12):
                residual = mp.quad(lambda u: _integrand(u, p), [0, w]) - tk
                step = residual / _integrand(w, p)
                w -= step
                if abs(step) < mp.mpf(10) ** (-(dps - 8)):
                    break
            else:  # pragma: no cover - would mean a broken model
                raise RuntimeError(f"reference Newton iteration did not converge at t = {tk}")
            out[k] = float(STAGES * p[6] * mp.sin(theta0 - w * w))
    out.setflags(write=False)
    return out


def reference() -> tuple[FloatArray, FloatArray]:
    """Exact rigid-lift trajectory (energy quadrature, 30 digits; cached).

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    H : numpy.ndarray
        Platform height (m), shape ``(N_OUT,)``.
    """
    return output_grid(), _reference_height().copy()


def max_error(height_m: FloatArray) -> float:
    """Maximum absolute height error against :func:`reference`.

    Parameters
    ----------
    height_m : numpy.ndarray
        Platform height on the output grid (m), shape ``(N_OUT,)``.

    Returns
    -------
    float
        ``max |H(t) - H_ref(t)|`` (m).
    """
    height_m = np.asarray(height_m, dtype=float)
    if height_m.shape != (N_OUT,):
        raise ValueError(f"expected {N_OUT} heights on the output grid, got {height_m.shape}")
    return float(np.abs(height_m - _reference_height()).max())


def ivp_runner(rhs, method: str, rtol: float, atol: float,
               height=None) -> Callable[[], tuple[FloatArray, FloatArray]]:
    """A zero-argument run of ``solve_ivp`` on a 1-DOF ``(theta, theta')`` right-hand side.

    Returns ``(t, H)`` on :func:`output_grid`; ``height`` maps theta to H (m), default
    :func:`height`. Raises ``RuntimeError`` if the solver fails.
    """
    times, start = output_grid(), [THETA0, 0.0]
    to_height = height or globals()["height"]

    def run() -> tuple[FloatArray, FloatArray]:
        solution = solve_ivp(rhs, (0.0, T_END), start, method=method, t_eval=times,
                             rtol=rtol, atol=atol)
        if not solution.success:
            raise RuntimeError(f"solve_ivp {method} failed: {solution.message}")
        return solution.t, np.asarray(to_height(solution.y[0]), dtype=float)

    return run
