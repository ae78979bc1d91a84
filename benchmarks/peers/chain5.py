r"""Peer models of a planar 5-link chain with stiff pin joints.

These are hand-written, independent implementations of one benchmark system,
used to compare bondlift against established ODE tool chains.  Every public
``run`` function returns ``(t, theta)``: the output grid (s) and the link
angles (rad) on it.

System
------
``N_LINKS`` identical uniform rigid links of length ``L`` (m), mass ``M`` (kg)
and centroidal inertia ``J = M L**2 / 12`` (kg m^2) move in the vertical
plane under gravity ``G`` (m/s^2) acting in -y.  Link ``i`` has centre
:math:`G_i`, angle :math:`\theta_i` to the +x axis and ends

.. math::

    A_i = G_i - \tfrac{L}{2} e_i, \qquad B_i = G_i + \tfrac{L}{2} e_i,
    \qquad e_i = (\cos\theta_i, \sin\theta_i).

With :math:`v_i = p_i / M` and :math:`\omega_i = h_i / J` the end velocities
are

.. math::

    v_{A,i} = v_i + \tfrac{L}{2}\omega_i(\sin\theta_i, -\cos\theta_i), \qquad
    v_{B,i} = v_i + \tfrac{L}{2}\omega_i(-\sin\theta_i, \cos\theta_i).

Joints are parasitic spring-dampers (stiffness ``K`` N/m, damping ``C``
N s/m per axis).  Joint 1 pins :math:`A_1` to the ground (origin); joint
:math:`j \ge 2` pins :math:`B_{j-1}` to :math:`A_j`.  With
:math:`v_{B,0} \equiv 0` (ground),

.. math::

    u_j = v_{B,j-1} - v_{A,j}, \qquad \dot\delta_j = u_j, \qquad
    F_j = K \delta_j + C u_j .

Sign convention: :math:`\delta_j = B_{j-1} - A_j` (first point minus second
point, ground for joint 1), so ``delta`` is the joint gap vector.  :math:`F_j`
acts with sign :math:`-F_j` on the first body (link ``j-1``, at
:math:`B_{j-1}`) and :math:`+F_j` on the second (link ``j``, at :math:`A_j`),
i.e. it pulls the two points together.  With :math:`F_{N+1} \equiv 0`,

.. math::

    \dot p_i &= F_i - F_{i+1} + (0, -M G), \\
    \dot h_i &= r_A \times F_i - r_B \times F_{i+1}
              = -\tfrac{L}{2}\big[\cos\theta_i (F_{i,y} + F_{i+1,y})
                                 - \sin\theta_i (F_{i,x} + F_{i+1,x})\big], \\
    \dot\theta_i &= h_i / J .

The total energy :math:`\sum_i (|p_i|^2/2M + h_i^2/2J + M G y_{G,i})
+ \sum_j K|\delta_j|^2/2` then decays at exactly
:math:`\sum_j C|u_j|^2`, and the joint gaps stay of order :math:`M G / K`.

State ordering (30 states)
--------------------------
``x[4*i : 4*i + 4] = (p_x, p_y, h, theta)`` of link ``i`` (0-based,
``i = 0..4``; N s, N s, N m s, rad), then
``x[20 + 2*j : 20 + 2*j + 2] = (delta_x, delta_y)`` of joint ``j``
(0-based, ``j = 0..4``; m).

Initial condition: all links horizontal along +x from the origin
(:math:`G_i = ((i - 1/2) L, 0)`), at rest, springs unstretched.  The chain
falls as a 5-link pendulum; it is simulated on ``[0, T_END]`` s with output
every ``DT_OUT`` s (``N_OUT`` points including ``t = 0``).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import casadi as ca
import numba
import numpy as np
from numpy.typing import NDArray
from scipy.integrate import solve_ivp

__all__ = [
    "ATOL",
    "C",
    "DT_OUT",
    "G",
    "J",
    "K",
    "L",
    "M",
    "N_JOINTS",
    "N_LINKS",
    "N_OUT",
    "N_STATES",
    "REF_ATOL",
    "REF_RTOL",
    "RTOL",
    "T_END",
    "THETA_INDEX",
    "build_casadi_cvodes",
    "build_scipy_lsoda_numba",
    "build_scipy_radau_numpy",
    "casadi_cvodes",
    "energy",
    "initial_state",
    "jac_numba",
    "output_grid",
    "reference",
    "reference_states",
    "rhs_casadi",
    "rhs_numba",
    "rhs_numpy",
    "scipy_lsoda_numba",
    "scipy_radau_numpy",
]

FloatArray = NDArray[np.float64]
Result = tuple[FloatArray, FloatArray]

# --------------------------------------------------------------------------
# Parameters (SI units)
# --------------------------------------------------------------------------
N_LINKS: int = 5
"""Number of links (-)."""
N_JOINTS: int = N_LINKS
"""Number of pin joints, including the ground pin (-)."""
L: float = 1.0
"""Link length (m)."""
M: float = 1.0
"""Link mass (kg)."""
J: float = M * L**2 / 12.0
"""Centroidal moment of inertia of a link (kg m^2)."""
G: float = 9.81
"""Gravitational acceleration, acting in -y (m/s^2)."""
K: float = 1.0e7
"""Joint stiffness per axis (N/m)."""
C: float = 2.0e3
"""Joint damping per axis (N s/m)."""
T_END: float = 5.0
"""End time of the simulation (s)."""
DT_OUT: float = 0.01
"""Output spacing (s)."""
N_OUT: int = int(round(T_END / DT_OUT)) + 1
"""Number of output points, including t = 0 (-)."""
RTOL: float = 1.0e-6
"""Default relative tolerance (-)."""
ATOL: float = 1.0e-8
"""Default absolute tolerance (state units)."""
REF_RTOL: float = 1.0e-12
"""Relative tolerance of the reference solution (-)."""
REF_ATOL: float = 1.0e-14
"""Absolute tolerance of the reference solution (state units)."""
N_STATES: int = 4 * N_LINKS + 2 * N_JOINTS
"""Number of states (-)."""
THETA_INDEX: NDArray[np.intp] = np.arange(N_LINKS) * 4 + 3
"""Indices of the link angles in the state vector."""

_HL: float = 0.5 * L
_D0: int = 4 * N_LINKS  # offset of the joint gaps in the state vector


def output_grid() -> FloatArray:
    """Return the output time grid.

    Returns
    -------
    numpy.ndarray
        Shape ``(N_OUT,)``, times ``0, DT_OUT, ..., T_END`` (s).
    """
    return np.linspace(0.0, T_END, N_OUT)


def initial_state() -> FloatArray:
    """Return the initial state: horizontal chain at rest, springs unstretched.

    Returns
    -------
    numpy.ndarray
        Shape ``(N_STATES,)``; all momenta, angles and gaps are zero.  (The
        centre positions ``G_i = ((i - 1/2) L, 0)`` are implied by the angles
        and gaps, they are not states.)
    """
    return np.zeros(N_STATES)


# --------------------------------------------------------------------------
# Right-hand sides
# --------------------------------------------------------------------------
def rhs_casadi(x: ca.SX) -> ca.SX:
    """Symbolic right-hand side, written scalar by scalar in CasADi SX.

    Parameters
    ----------
    x : casadi.SX
        State vector, shape ``(N_STATES, 1)`` (ordering in the module
        docstring).

    Returns
    -------
    casadi.SX
        Time derivative of ``x``, shape ``(N_STATES, 1)``.
    """
    cos = [ca.cos(x[4 * i + 3]) for i in range(N_LINKS)]
    sin = [ca.sin(x[4 * i + 3]) for i in range(N_LINKS)]
    va, vb = [], []
    for i in range(N_LINKS):
        vx, vy, w = x[4 * i] / M, x[4 * i + 1] / M, x[4 * i + 2] / J
        va.append((vx + _HL * sin[i] * w, vy - _HL * cos[i] * w))
        vb.append((vx - _HL * sin[i] * w, vy + _HL * cos[i] * w))
    u, f = [], []
    for j in range(N_JOINTS):
        first = (0.0, 0.0) if j == 0 else vb[j - 1]
        uj = (first[0] - va[j][0], first[1] - va[j][1])
        u.append(uj)
        f.append((K * x[_D0 + 2 * j] + C * uj[0], K * x[_D0 + 2 * j + 1] + C * uj[1]))
    f.append((0.0, 0.0))
    dx: list[ca.SX] = []
    for i in range(N_LINKS):
        sfx = f[i][0] + f[i + 1][0]
        sfy = f[i][1] + f[i + 1][1]
        dx += [
            f[i][0] - f[i + 1][0],
            f[i][1] - f[i + 1][1] - M * G,
            -_HL * (cos[i] * sfy - sin[i] * sfx),
            x[4 * i + 2] / J,
        ]
    for uj in u:
        dx += [uj[0], uj[1]]
    return ca.vertcat(*dx)


def rhs_numpy(t: float, x: FloatArray) -> FloatArray:
    """Right-hand side in vectorised NumPy.

    Parameters
    ----------
    t : float
        Time (s); unused, the system is autonomous.
    x : numpy.ndarray
        State vector, shape ``(N_STATES,)``.

    Returns
    -------
    numpy.ndarray
        Time derivative of ``x``, shape ``(N_STATES,)``.
    """
    links = x[:_D0].reshape(N_LINKS, 4)
    gaps = x[_D0:].reshape(N_JOINTS, 2)
    p, h, th = links[:, :2], links[:, 2], links[:, 3]
    w = h / J
    cs = np.column_stack((np.cos(th), np.sin(th)))
    # omega x r for r = -+ L/2 (cos, sin): (L/2) w (sin, -cos) at A
    wr = _HL * w[:, None] * np.column_stack((cs[:, 1], -cs[:, 0]))
    v = p / M
    va, vb = v + wr, v - wr
    u = np.vstack((np.zeros((1, 2)), vb[:-1])) - va
    f = K * gaps + C * u
    f_next = np.vstack((f[1:], np.zeros((1, 2))))
    dp = f - f_next
    dp[:, 1] -= M * G
    sf = f + f_next
    dh = -_HL * (cs[:, 0] * sf[:, 1] - cs[:, 1] * sf[:, 0])
    dlinks = np.column_stack((dp, dh, w))
    return np.concatenate((dlinks.ravel(), u.ravel()))


@numba.njit(cache=False)
def _forces_nb(
    x: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """Cos, sin, joint velocities and forces (with a zero force appended)."""
    n = N_LINKS
    cth = np.empty(n)
    sth = np.empty(n)
    ux = np.empty(n)
    uy = np.empty(n)
    fx = np.zeros(n + 1)
    fy = np.zeros(n + 1)
    vbx_prev = 0.0
    vby_prev = 0.0
    for i in range(n):
        b = 4 * i
        w = x[b + 2] / J
        c = np.cos(x[b + 3])
        s = np.sin(x[b + 3])
        cth[i] = c
        sth[i] = s
        vx = x[b] / M
        vy = x[b + 1] / M
        ux[i] = vbx_prev - (vx + _HL * s * w)
        uy[i] = vby_prev - (vy - _HL * c * w)
        fx[i] = K * x[_D0 + 2 * i] + C * ux[i]
        fy[i] = K * x[_D0 + 2 * i + 1] + C * uy[i]
        vbx_prev = vx - _HL * s * w
        vby_prev = vy + _HL * c * w
    return cth, sth, ux, uy, fx, fy


@numba.njit(cache=False)
def rhs_numba(t: float, x: FloatArray) -> FloatArray:
    """Right-hand side, compiled with numba.

    Parameters
    ----------
    t : float
        Time (s); unused.
    x : numpy.ndarray
        State vector, shape ``(N_STATES,)``.

    Returns
    -------
    numpy.ndarray
        Time derivative of ``x``, shape ``(N_STATES,)``.
    """
    cth, sth, ux, uy, fx, fy = _forces_nb(x)
    out = np.empty(N_STATES)
    for i in range(N_LINKS):
        b = 4 * i
        out[b] = fx[i] - fx[i + 1]
        out[b + 1] = fy[i] - fy[i + 1] - M * G
        out[b + 2] = -_HL * (cth[i] * (fy[i] + fy[i + 1]) - sth[i] * (fx[i] + fx[i + 1]))
        out[b + 3] = x[b + 2] / J
        out[_D0 + 2 * i] = ux[i]
        out[_D0 + 2 * i + 1] = uy[i]
    return out


@numba.njit(cache=False)
def jac_numba(t: float, x: FloatArray) -> FloatArray:
    """Analytic dense Jacobian of :func:`rhs_numba`, compiled with numba.

    Parameters
    ----------
    t : float
        Time (s); unused.
    x : numpy.ndarray
        State vector, shape ``(N_STATES,)``.

    Returns
    -------
    numpy.ndarray
        ``d rhs / d x``, shape ``(N_STATES, N_STATES)`` (row = derivative).
    """
    n = N_LINKS
    cth, sth, _, _, fx, fy = _forces_nb(x)
    # gradients of the joint velocities u_j and forces F_j (rows) w.r.t. x
    dux = np.zeros((n, N_STATES))
    duy = np.zeros((n, N_STATES))
    for j in range(n):
        c, s, w = cth[j], sth[j], x[4 * j + 2] / J
        b = 4 * j  # second point A_j of link j enters with a minus sign
        dux[j, b] -= 1.0 / M
        dux[j, b + 2] -= _HL * s / J
        dux[j, b + 3] -= _HL * c * w
        duy[j, b + 1] -= 1.0 / M
        duy[j, b + 2] += _HL * c / J
        duy[j, b + 3] -= _HL * s * w
        if j > 0:  # first point B_{j-1} of link j-1 enters with a plus sign
            c, s, w = cth[j - 1], sth[j - 1], x[4 * j - 2] / J
            b = 4 * (j - 1)
            dux[j, b] += 1.0 / M
            dux[j, b + 2] -= _HL * s / J
            dux[j, b + 3] -= _HL * c * w
            duy[j, b + 1] += 1.0 / M
            duy[j, b + 2] += _HL * c / J
            duy[j, b + 3] -= _HL * s * w
    dfx = np.zeros((n + 1, N_STATES))
    dfy = np.zeros((n + 1, N_STATES))
    for j in range(n):
        dfx[j] = C * dux[j]
        dfy[j] = C * duy[j]
        dfx[j, _D0 + 2 * j] += K
        dfy[j, _D0 + 2 * j + 1] += K
    jac = np.zeros((N_STATES, N_STATES))
    for i in range(n):
        b = 4 * i
        c, s = cth[i], sth[i]
        jac[b] = dfx[i] - dfx[i + 1]
        jac[b + 1] = dfy[i] - dfy[i + 1]
        jac[b + 2] = -_HL * (c * (dfy[i] + dfy[i + 1]) - s * (dfx[i] + dfx[i + 1]))
        jac[b + 2, b + 3] += _HL * (s * (fy[i] + fy[i + 1]) + c * (fx[i] + fx[i + 1]))
        jac[b + 3, b + 2] = 1.0 / J
        jac[_D0 + 2 * i] = dux[i]
        jac[_D0 + 2 * i + 1] = duy[i]
    return jac


def energy(x: FloatArray) -> FloatArray:
    """Total mechanical energy (kinetic + gravity + springs).

    The centre heights are rebuilt exactly from angles and gaps:
    ``A_1 = -delta_1``, ``A_j = B_{j-1} - delta_j``.

    Parameters
    ----------
    x : numpy.ndarray
        States, shape ``(N_STATES,)`` or ``(n_times, N_STATES)``.

    Returns
    -------
    numpy.ndarray
        Energy (J), shape ``()`` or ``(n_times,)``; zero at the initial state.
    """
    x = np.asarray(x, dtype=float)
    links = x[..., :_D0].reshape(*x.shape[:-1], N_LINKS, 4)
    gaps = x[..., _D0:].reshape(*x.shape[:-1], N_JOINTS, 2)
    kin = (links[..., 0] ** 2 + links[..., 1] ** 2) / (2.0 * M) + links[..., 2] ** 2 / (2.0 * J)
    half = _HL * np.sin(links[..., 3])
    # y_A_j = y_B_{j-1} - dy_j ; y_G = y_A + half ; y_B = y_A + 2 half
    y_a = np.cumsum(-gaps[..., 1] + 2.0 * half, axis=-1) - 2.0 * half
    y_g = y_a + half
    pot = M * G * y_g
    spring = 0.5 * K * (gaps**2).sum(axis=-1)
    return (kin + pot).sum(axis=-1) + spring.sum(axis=-1)


# --------------------------------------------------------------------------
# Peer 1: CasADi SX + SUNDIALS CVODES (BDF, exact Jacobian by AD)
# --------------------------------------------------------------------------
def _build_casadi_states(rtol: float, atol: float) -> Callable[[], FloatArray]:
    """Build the CVODES integrator; the callable returns all states."""
    x = ca.SX.sym("x", N_STATES)
    dae = {"x": x, "ode": rhs_casadi(x)}
    opts = {
        "reltol": rtol,
        "abstol": atol,
        "max_num_steps": 1_000_000,
        "linear_multistep_method": "bdf",
        "nonlinear_solver_iteration": "newton",
    }
    integrator = ca.integrator("chain5_cvodes", "cvodes", dae, 0.0, output_grid(), opts)
    x0 = ca.DM(initial_state())

    def run() -> FloatArray:
        xf = integrator(x0=x0)["xf"]
        return np.asarray(xf).T  # (N_OUT, N_STATES)

    return run


def build_casadi_cvodes(rtol: float = RTOL, atol: float = ATOL) -> Callable[[], Result]:
    """Build the CasADi/CVODES peer (expression graph and integrator).

    The right-hand side is a CasADi SX expression; CVODES (BDF, Newton
    iteration, direct sparse linear solver) uses the exact Jacobian generated
    by CasADi's algorithmic differentiation.  The whole output grid is
    integrated in a single integrator call.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation and returning
        ``(t, theta)``: times (s), shape ``(N_OUT,)``, and link angles (rad),
        shape ``(N_OUT, N_LINKS)``.
    """
    run_states = _build_casadi_states(rtol, atol)
    t = output_grid()

    def run() -> Result:
        return t.copy(), run_states()[:, THETA_INDEX]

    return run


def casadi_cvodes(rtol: float = RTOL, atol: float = ATOL) -> Result:
    """Build and run the CasADi/CVODES peer; see :func:`build_casadi_cvodes`.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    theta : numpy.ndarray
        Link angles (rad), shape ``(N_OUT, N_LINKS)``.
    """
    return build_casadi_cvodes(rtol, atol)()


# --------------------------------------------------------------------------
# Peer 2: numba RHS + analytic Jacobian, scipy LSODA
# --------------------------------------------------------------------------
def build_scipy_lsoda_numba(rtol: float = RTOL, atol: float = ATOL) -> Callable[[], Result]:
    """Build the numba/LSODA peer (compiles the RHS and Jacobian).

    ``scipy.integrate.solve_ivp(method='LSODA')`` with the numba-compiled
    right-hand side :func:`rhs_numba` and analytic dense Jacobian
    :func:`jac_numba`; output on the grid via ``t_eval``.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation and returning
        ``(t, theta)`` (s, rad), shapes ``(N_OUT,)`` and ``(N_OUT, N_LINKS)``.
    """
    x0 = initial_state()
    rhs_numba(0.0, x0)  # trigger JIT compilation outside the timed run
    jac_numba(0.0, x0)
    t = output_grid()

    def run() -> Result:
        sol = solve_ivp(
            rhs_numba,
            (0.0, T_END),
            x0,
            method="LSODA",
            t_eval=t,
            jac=jac_numba,
            rtol=rtol,
            atol=atol,
        )
        if not sol.success:
            raise RuntimeError(f"LSODA failed: {sol.message}")
        return sol.t, sol.y[THETA_INDEX].T

    return run


def scipy_lsoda_numba(rtol: float = RTOL, atol: float = ATOL) -> Result:
    """Build and run the numba/LSODA peer; see :func:`build_scipy_lsoda_numba`.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    theta : numpy.ndarray
        Link angles (rad), shape ``(N_OUT, N_LINKS)``.
    """
    return build_scipy_lsoda_numba(rtol, atol)()


# --------------------------------------------------------------------------
# Peer 3: plain numpy RHS, scipy Radau with finite-difference Jacobian
# --------------------------------------------------------------------------
def build_scipy_radau_numpy(rtol: float = RTOL, atol: float = ATOL) -> Callable[[], Result]:
    """Build the numpy/Radau peer.

    ``scipy.integrate.solve_ivp(method='Radau')`` with the plain NumPy
    right-hand side :func:`rhs_numpy` and no Jacobian (scipy estimates it by
    finite differences); output on the grid via ``t_eval``.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    Callable[[], tuple[numpy.ndarray, numpy.ndarray]]
        Zero-argument function running the simulation and returning
        ``(t, theta)`` (s, rad), shapes ``(N_OUT,)`` and ``(N_OUT, N_LINKS)``.
    """
    x0 = initial_state()
    t = output_grid()

    def run() -> Result:
        sol = solve_ivp(
            rhs_numpy,
            (0.0, T_END),
            x0,
            method="Radau",
            t_eval=t,
            rtol=rtol,
            atol=atol,
        )
        if not sol.success:
            raise RuntimeError(f"Radau failed: {sol.message}")
        return sol.t, sol.y[THETA_INDEX].T

    return run


def scipy_radau_numpy(rtol: float = RTOL, atol: float = ATOL) -> Result:
    """Build and run the numpy/Radau peer; see :func:`build_scipy_radau_numpy`.

    Parameters
    ----------
    rtol : float, optional
        Relative tolerance (-).
    atol : float, optional
        Absolute tolerance (state units).

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    theta : numpy.ndarray
        Link angles (rad), shape ``(N_OUT, N_LINKS)``.
    """
    return build_scipy_radau_numpy(rtol, atol)()


# --------------------------------------------------------------------------
# Reference
# --------------------------------------------------------------------------
@functools.lru_cache(maxsize=1)
def reference_states() -> FloatArray:
    """Tight reference solution, all states (cached in memory).

    CasADi/CVODES with ``rtol = 1e-12``, ``atol = 1e-14``.  (With
    ``atol = 1e-12`` the joint gaps, of order 1e-5 m, limit the accuracy to
    about 4e-8 rad; with 1e-14 it agrees with a Radau solution at
    ``rtol = 1e-11`` to about 3e-9 rad.)

    Returns
    -------
    numpy.ndarray
        States on the output grid, shape ``(N_OUT, N_STATES)`` (read-only).
    """
    x = _build_casadi_states(REF_RTOL, REF_ATOL)()
    x.setflags(write=False)
    return x


def reference() -> Result:
    """Tight reference solution (CasADi/CVODES, ``rtol = 1e-12``, ``atol = 1e-14``).

    The underlying integration is cached by :func:`reference_states`.

    Returns
    -------
    t : numpy.ndarray
        Output times (s), shape ``(N_OUT,)``.
    theta : numpy.ndarray
        Link angles (rad), shape ``(N_OUT, N_LINKS)``.
    """
    return output_grid(), reference_states()[:, THETA_INDEX].copy()
