"""CVODES integrators of a compiled right-hand side, built once and cached by the model.

Two kinds: over a fixed output grid (a run's segments) and over a duration given at
run time (locating events, resolving the motion between output points). Both run the
native right-hand side where the model has one, else CasADi's virtual machine. A run's
segments over native code go to :mod:`bondlift.numerics.native_cvodes` first, the same
CVODES without CasADi's per-call layer; these integrators serve the rest.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from bondlift.numerics.symbolic import Symbolic


@dataclass(frozen=True)
class OdeFunctions:
    """What an integrator needs of a compiled model.

    Attributes
    ----------
    t, x, p
        Its symbols: time, the integrated state, the parameter vector.
    rhs
        ``x' = F(t, x, p)`` in those symbols.
    native
        ``F`` compiled to native code as a function of ``(x, p, t)``, or ``None``.
    sparse
        Use the sparse direct linear solver (large models with a sparse Jacobian).
    """

    t: Symbolic
    x: Symbolic
    p: Symbolic
    rhs: Symbolic
    native: ca.Function | None
    sparse: bool


ADAMS_CORRECTOR_COEFFICIENT = 0.01
"""Functional iteration of the Adams corrector stops when its estimated remaining
correction is below this fraction of the local error tolerance (CVODES' default 0.1).

The remainder left at each step has the same sign step after step (the iteration starts
from the predictor, on the same side of a smooth solution), so it adds up instead of
averaging out. At 0.1 it made the passive lift's global error 11 times the tolerance at
rtol 1e-7 (1.15e-6 m, no better than at 1e-6) and 33 times at 1e-9 (3.3e-8 m, worse than
at 1e-8); at 0.01 it is 0.2 to 2.2 times rtol from 1e-3 to 1e-9 (atol = rtol / 100) for
10-20 % more right-hand side evaluations. (At 1e-10 it stays 14 times, alike at 0.1 and
0.01: the same steps, so not the corrector.) Newton iteration converges fully too
(0.5 to 2.2 times rtol) but its Jacobians made it 30-50 % slower there.
"""


def solver_options(method: str, rtol: float, atol: float, max_steps: int,
                   max_order: int | None, sparse: bool) -> dict:
    """CVODES options: BDF with Newton or Adams with functional iteration.

    The Adams corrector is iterated to :data:`ADAMS_CORRECTOR_COEFFICIENT`.

    Parameters
    ----------
    method
        ``"cvodes"`` (BDF, Newton iteration) or ``"adams"`` (Adams, functional iteration).
    rtol, atol
        Relative (-) and absolute (state units) tolerances.
    max_steps
        Most steps between two output points.
    max_order
        Highest BDF/Adams order, or ``None`` for CVODES' default.
    sparse
        Use the sparse direct linear solver (csparse).
    """
    options: dict[str, object] = {"abstol": atol, "reltol": rtol, "max_num_steps": max_steps,
               "print_stats": False, "disable_internal_warnings": True,
               "show_eval_warnings": False}
    if method == "adams":
        options.update(linear_multistep_method="adams", nonlinear_solver_iteration="functional",
                       nonlin_conv_coeff=ADAMS_CORRECTOR_COEFFICIENT)
    if sparse:
        options["linear_solver"] = "csparse"
    if max_order is not None:
        options["max_order"] = float(max_order)
    return options


def grid_integrator(ode: OdeFunctions, method: str, grid: np.ndarray, rtol: float,
                    atol: float, max_steps: int, shifted: bool,
                    max_order: int | None = None) -> ca.Function:
    """An integrator over ``grid``, in absolute time or relative to a start time.

    Parameters
    ----------
    ode
        The right-hand side to integrate.
    method, rtol, atol, max_steps, max_order
        As for :func:`solver_options`.
    grid
        Output times (s), increasing; the first is the start.
    shifted
        ``grid`` is relative to a start time ``t0`` (s), the integrator's last parameter.
    """
    options = solver_options(method, rtol, atol, max_steps, max_order, ode.sparse)
    if ode.native is not None:
        x, p, t = ca.MX.sym("x", ode.x.shape), ca.MX.sym("p", ode.p.shape), ca.MX.sym("t")
        t0 = ca.MX.sym("t0")
        rates = ode.native(x, p, t + t0 if shifted else t)
        dae = {"x": x, "p": ca.vertcat(p, t0) if shifted else p, "t": t, "ode": rates}
    elif shifted:  # time relative to a start time t0 carried as an extra parameter
        t0 = type(ode.x).sym("t0")
        rates = ca.substitute(ode.rhs, ode.t, ode.t + t0)
        dae = {"x": ode.x, "p": ca.vertcat(ode.p, t0), "t": ode.t, "ode": rates}
    else:
        dae = {"x": ode.x, "p": ode.p, "t": ode.t, "ode": ode.rhs}
    return ca.integrator("bondlift", "cvodes", dae, float(grid[0]), list(grid), options)


def duration_integrator(ode: OdeFunctions, method: str, rtol: float, atol: float,
                        max_steps: int, max_order: int | None = None,
                        fractions: tuple[float, ...] = (1.0,)) -> ca.Function:
    """An integrator from ``t0`` over a duration ``h``, both run-time parameters.

    Time is scaled, ``t = t0 + h tau`` with ``tau`` in [0, 1], so one integrator serves
    every step length. Its parameters are ``[p, t0, h]``; its output ``xf`` holds the
    state at each of ``fractions`` of ``h``.

    Parameters
    ----------
    ode
        The right-hand side to integrate.
    method, rtol, atol, max_steps, max_order
        As for :func:`solver_options`.
    fractions
        Increasing fractions of the duration, in (0, 1], where the state is returned.
    """
    if ode.native is not None:
        x, p = ca.MX.sym("x", ode.x.shape), ca.MX.sym("p", ode.p.shape)
        t0, h, tau = ca.MX.sym("t0"), ca.MX.sym("h"), ca.MX.sym("tau")
        rates = h * ode.native(x, p, t0 + h * tau)
        dae = {"x": x, "p": ca.vertcat(p, t0, h), "t": tau, "ode": rates}
    else:
        symbolic = type(ode.x).sym
        t0, h, tau = symbolic("t0"), symbolic("h"), symbolic("tau")
        rates = h * ca.substitute(ode.rhs, ode.t, t0 + h * tau)
        dae = {"x": ode.x, "p": ca.vertcat(ode.p, t0, h), "t": tau, "ode": rates}
    return ca.integrator("bondlift_step", "cvodes", dae, 0.0, [float(f) for f in fractions],
                         solver_options(method, rtol, atol, max_steps, max_order, ode.sparse))
