r"""Peer: Kane's method (``sympy.physics.mechanics``) for the 2-stage lift.

The closed chain has one degree of freedom.  Following the usual way of
modelling closed kinematic chains with minimal coordinates, the dependent
coordinates are eliminated by walking the chain from the fixed pin and the
slider: every point is a function of the single generalised coordinate
:math:`q = \theta` (rad, angle of every link to the horizontal), so the loop
closures (cross pins, knees, top pin; the roller is then satisfied as well)
hold identically.  The equation of motion is *not* written by hand: sympy
builds the velocities with the two-point theorem, collects the bodies and
loads and forms Kane's equations, which are then turned into numerical code
with ``lambdify`` (common subexpressions eliminated) and integrated with
``scipy.integrate.solve_ivp``.

Conventions (sympy's frame): ``N.x`` horizontal (+x away from the fixed pin),
``N.y`` vertical up, rotations about ``N.z``.  Links ``A_i`` are at angle
:math:`\theta`, links ``B_i`` at :math:`\pi - \theta`.

* ``A1`` from the fixed pin ``O``; the slider ``S`` at ``L cos(q) N.x``;
  ``B1`` from ``S``.
* ``B_{i+1}`` from the top of ``A_i`` (right knee), ``A_{i+1}`` from the top
  of ``B_i`` (left knee).
* The platform is a particle at the top of ``B_n`` (top pin); it translates.

State ``y = (q, u)`` (rad, rad/s), ``u = q'``; ``H = n L sin(q)`` (m).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import sympy as sm
import sympy.physics.mechanics as me
from numpy.typing import NDArray

from benchmarks.peers import lift_reference as lift

__all__ = [
    "KaneLift",
    "build_pydy",
    "derive",
    "rhs",
]

FloatArray = NDArray[np.float64]
Result = tuple[FloatArray, FloatArray]


@dataclass(frozen=True)
class KaneLift:
    """The symbolic result of :func:`derive`.

    Attributes
    ----------
    q, u : sympy.Function
        Generalised coordinate (rad) and speed (rad/s), functions of time.
    constants : tuple of sympy.Symbol
        ``(L, m, m_s, M_p, g, F)``: link length (m), link mass (kg), slider
        mass (kg), platform mass (kg), gravity (m/s^2), slider force (N).
    mass : sympy.Expr
        Generalised inertia (kg m^2), the 1x1 Kane mass matrix.
    forcing : sympy.Expr
        Kane forcing term (N m): ``mass * u' = forcing``.
    height : sympy.Expr
        Platform height (m).
    """

    q: sm.Function
    u: sm.Function
    constants: tuple[sm.Symbol, ...]
    mass: sm.Expr
    forcing: sm.Expr
    height: sm.Expr


def derive(stages: int = lift.STAGES) -> KaneLift:
    """Derive the lift's equation of motion with Kane's method.

    Parameters
    ----------
    stages : int, optional
        Number of stages n (-).

    Returns
    -------
    KaneLift
        Mass, forcing and platform height as sympy expressions.
    """
    q = me.dynamicsymbols("q")
    u = me.dynamicsymbols("u")
    length, m, ms, mp, g, force = sm.symbols("L m m_s M_p g F", positive=True)
    inertia_g = m * length**2 / 12  # centroidal inertia of a uniform link

    frame_n = me.ReferenceFrame("N")
    frame_a = frame_n.orientnew("A", "Axis", (q, frame_n.z))
    frame_b = frame_n.orientnew("B", "Axis", (sm.pi - q, frame_n.z))
    frame_a.set_ang_vel(frame_n, u * frame_n.z)
    frame_b.set_ang_vel(frame_n, -u * frame_n.z)

    origin = me.Point("O")
    origin.set_vel(frame_n, 0)
    slider = origin.locatenew("S", length * sm.cos(q) * frame_n.x)
    slider.set_vel(frame_n, slider.pos_from(origin).dt(frame_n).subs(q.diff(), u))

    bodies: list[me.RigidBody | me.Particle] = []
    loads: list[tuple[me.Point, me.Vector]] = []

    def link(name: str, bottom: me.Point, frame: me.ReferenceFrame) -> me.Point:
        """Add a link hinged at ``bottom``; return its top point."""
        centre = bottom.locatenew(f"{name}_G", length / 2 * frame.x)
        top = bottom.locatenew(f"{name}_top", length * frame.x)
        centre.v2pt_theory(bottom, frame_n, frame)
        top.v2pt_theory(bottom, frame_n, frame)
        body = me.RigidBody(name, centre, frame, m, (me.inertia(frame, 0, 0, inertia_g), centre))
        bodies.append(body)
        loads.append((centre, -m * g * frame_n.y))
        return top

    a_bottom, b_bottom = origin, slider
    for i in range(1, stages + 1):
        a_top = link(f"A{i}", a_bottom, frame_a)
        b_top = link(f"B{i}", b_bottom, frame_b)
        a_bottom, b_bottom = b_top, a_top  # left knee, right knee
    platform = b_top  # top pin at the top of B_n

    bodies.append(me.Particle("slider", slider, ms))
    bodies.append(me.Particle("platform", platform, mp))
    loads.append((slider, force * frame_n.x - ms * g * frame_n.y))
    loads.append((platform, -mp * g * frame_n.y))

    kane = me.KanesMethod(frame_n, q_ind=[q], u_ind=[u], kd_eqs=[q.diff() - u])
    kane.kanes_equations(bodies, loads)
    height = platform.pos_from(origin).dot(frame_n.y)
    return KaneLift(
        q,
        u,
        (length, m, ms, mp, g, force),
        sm.simplify(kane.mass_matrix[0, 0]),
        kane.forcing[0, 0],
        height,
    )


def rhs(
    model: KaneLift, force: float = lift.SLIDER_FORCE
) -> Callable[[float, FloatArray], list[float]]:
    """Generate the numerical right-hand side with ``lambdify``.

    Parameters
    ----------
    model : KaneLift
        Output of :func:`derive`.
    force : float, optional
        Horizontal slider force (N, +x away from the fixed pin).

    Returns
    -------
    Callable[[float, numpy.ndarray], list[float]]
        ``f(t, y) -> [q', u']`` with ``y = (q, u)`` (rad, rad/s).
    """
    qs, us = sm.symbols("q u")
    replace = {model.q: qs, model.u: us}
    exprs = [model.mass.subs(replace), model.forcing.subs(replace)]
    numeric = sm.lambdify((qs, us, *model.constants), exprs, modules="math", cse=True)
    values = (lift.L, lift.LINK_MASS, lift.SLIDER_MASS, lift.PLATFORM_MASS, lift.G, force)

    def f(t: float, y: FloatArray) -> list[float]:
        q, u = y
        mass, forcing = numeric(q, u, *values)
        return [u, forcing / mass]

    return f


def build_pydy(
    rtol: float = lift.RTOL, atol: float = lift.ATOL, method: str = "RK45"
) -> Callable[[], Result]:
    """Build the Kane peer: derivation, code generation and the integrator call.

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
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation and returning
        ``(t, H)``: output times (s) and platform height (m), both of shape
        ``(N_OUT,)``.
    """
    model = derive()
    f = rhs(model)
    qs = sm.Symbol("q")
    numeric_height = sm.lambdify(
        (qs, *model.constants[:1]), model.height.subs(model.q, qs), modules="numpy"
    )
    return lift.ivp_runner(f, method, rtol, atol,
                           lambda theta: numeric_height(theta, lift.L))

