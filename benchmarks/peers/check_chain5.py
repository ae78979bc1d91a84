"""Check and time the 5-link chain peer models against the tight reference.

Run from the repository root::

    .venv/bin/python -m benchmarks.peers.check_chain5
    .venv/bin/python benchmarks/peers/check_chain5.py --repeat 3

Steps
-----
1. Model consistency: the CasADi, NumPy and numba right-hand sides agree at
   random states, and the hand-coded numba Jacobian equals CasADi's AD one.
2. Physics of the reference: the joint gaps stay of order ``M G / K``; the
   energy plus the damper dissipation is conserved; for short times the
   angles follow a rigid 5-link pendulum (minimal coordinates, Lagrange).
3. Timing at the benchmark tolerances (default ``rtol = 1e-6``,
   ``atol = 1e-8``): wall time of build and run (after build / JIT) and the
   max abs angle error vs the reference.  The falling chain is chaotic (errors
   grow by roughly 1e3 from t = 1 s to t = 5 s), so at these tolerances the
   error at the end of the horizon is above 1e-4 rad for CVODES and LSODA;
   the error over ``t <= 2 s`` is printed as well.
4. Agreement: every peer, at the tighter agreement tolerances (default
   ``rtol = 1e-8``, ``atol = 1e-10``), must agree with the reference to
   ``--tol`` (default 1e-4 rad) over the whole grid.  Pass
   ``--check-rtol 1e-6 --check-atol 1e-8`` to assert at the benchmark
   tolerances instead.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Callable
from pathlib import Path

import casadi as ca
import numpy as np
from numpy.typing import NDArray

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from benchmarks.peers import chain5  # noqa: E402

FloatArray = NDArray[np.float64]
Builder = Callable[[float, float], Callable[[], tuple[FloatArray, FloatArray]]]

PEERS: dict[str, Builder] = {
    "casadi_cvodes": chain5.build_casadi_cvodes,
    "scipy_lsoda_numba": chain5.build_scipy_lsoda_numba,
    "scipy_radau_numpy": chain5.build_scipy_radau_numpy,
}


def check_model_consistency(n_samples: int = 20, seed: int = 0) -> None:
    """Assert that the three RHS implementations and the Jacobian agree.

    Parameters
    ----------
    n_samples : int, optional
        Number of random states.
    seed : int, optional
        Seed of the random generator.
    """
    x_sym = ca.SX.sym("x", chain5.N_STATES)
    f_sym = chain5.rhs_casadi(x_sym)
    fun = ca.Function("f", [x_sym], [f_sym, ca.jacobian(f_sym, x_sym)])
    rng = np.random.default_rng(seed)
    worst_f, worst_j = 0.0, 0.0
    for _ in range(n_samples):
        x = rng.normal(size=chain5.N_STATES)
        x[4 * chain5.N_LINKS :] *= 1e-5  # realistic joint gaps (m)
        f_ca, j_ca = (np.asarray(v) for v in fun(x))
        f_ca = f_ca.ravel()
        scale_f = np.abs(f_ca).max()
        for f in (chain5.rhs_numpy(0.0, x), chain5.rhs_numba(0.0, x)):
            worst_f = max(worst_f, float(np.abs(f - f_ca).max() / scale_f))
        j_nb = chain5.jac_numba(0.0, x)
        worst_j = max(worst_j, float(np.abs(j_nb - j_ca).max() / np.abs(j_ca).max()))
    print(f"  rhs casadi/numpy/numba max rel diff : {worst_f:.1e}")
    print(f"  jac numba vs casadi AD max rel diff : {worst_j:.1e}")
    assert worst_f < 1e-13 and worst_j < 1e-13


def rigid_chain_theta() -> FloatArray:
    """Angles of the rigid 5-link pendulum (minimal coordinates).

    Independent physics check: the stiff-joint model must approach this
    solution as ``K`` grows.  Lagrange's equations in the link angles are
    built with CasADi and integrated with CVODES at ``rtol = atol = 1e-12``.

    Returns
    -------
    numpy.ndarray
        Link angles (rad), shape ``(N_OUT, N_LINKS)``.
    """
    n, hl = chain5.N_LINKS, 0.5 * chain5.L
    q = ca.SX.sym("q", n)
    qd = ca.SX.sym("qd", n)
    xg, yg = [], []
    xa, ya = 0.0, 0.0
    for i in range(n):
        xg.append(xa + hl * ca.cos(q[i]))
        yg.append(ya + hl * ca.sin(q[i]))
        xa += chain5.L * ca.cos(q[i])
        ya += chain5.L * ca.sin(q[i])
    jx = ca.jacobian(ca.vertcat(*xg), q)
    jy = ca.jacobian(ca.vertcat(*yg), q)
    mass = chain5.M * (jx.T @ jx + jy.T @ jy) + chain5.J * ca.SX.eye(n)
    kinetic = 0.5 * ca.dot(qd, mass @ qd)
    potential = chain5.M * chain5.G * ca.sum1(ca.vertcat(*yg))
    force = ca.gradient(kinetic, q) - ca.gradient(potential, q) - ca.jtimes(mass @ qd, q, qd)
    dae = {"x": ca.vertcat(q, qd), "ode": ca.vertcat(qd, ca.solve(mass, force))}
    opts = {"reltol": 1e-12, "abstol": 1e-12, "max_num_steps": 1_000_000}
    integ = ca.integrator("rigid", "cvodes", dae, 0.0, chain5.output_grid(), opts)
    return np.asarray(integ(x0=np.zeros(2 * n))["xf"]).T[:, :n]


def check_reference_physics() -> None:
    """Assert joint gaps, energy balance and the rigid limit of the reference."""
    t = chain5.output_grid()
    x = chain5.reference_states()
    n4 = 4 * chain5.N_LINKS
    gap = np.abs(x[:, n4:]).max()
    static = chain5.M * chain5.G / chain5.K
    print(f"  max |delta| = {gap:.2e} m  (= {gap / static:.0f} M G / K, L = {chain5.L} m)")
    assert gap < 100 * static

    u = np.array([chain5.rhs_numpy(0.0, xi)[n4:] for xi in x])
    power = chain5.C * (u**2).sum(axis=1)
    dissipated = np.concatenate(([0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))))
    energy = chain5.energy(x)
    balance = np.abs(energy + dissipated).max()
    print(
        f"  energy: E(T) = {energy[-1]:.3e} J, dissipated = {dissipated[-1]:.3e} J, "
        f"max |E + dissipated| = {balance:.1e} J (trapezoid rule)"
    )
    assert balance < 0.05 * dissipated[-1]

    err = np.abs(rigid_chain_theta() - chain5.reference()[1]).max(axis=1)
    t1 = t <= 1.0 + 1e-12
    print(
        f"  rigid-pendulum limit: max |dtheta| = {err[t1].max():.1e} rad (t <= 1 s), "
        f"{err.max():.1e} rad (t <= {chain5.T_END} s, chaotic)"
    )
    assert err[t1].max() < 1e-3


def time_peer(
    builder: Builder, rtol: float, atol: float, repeat: int
) -> tuple[float, float, FloatArray]:
    """Build a peer, run it ``repeat`` times and measure.

    Parameters
    ----------
    builder : callable
        ``build_*`` function of :mod:`benchmarks.peers.chain5`.
    rtol, atol : float
        Tolerances (-, state units).
    repeat : int
        Number of timed runs; the best is reported.

    Returns
    -------
    build_s : float
        Wall time of the build, including JIT warm-up (s).
    run_s : float
        Best wall time of one run (s).
    theta : numpy.ndarray
        Link angles of the last run (rad), shape ``(N_OUT, N_LINKS)``.
    """
    t0 = time.perf_counter()
    run = builder(rtol, atol)
    build_s = time.perf_counter() - t0
    run_s = np.inf
    theta = np.empty(0)
    for _ in range(repeat):
        t0 = time.perf_counter()
        t, theta = run()
        run_s = min(run_s, time.perf_counter() - t0)
    assert t.shape == (chain5.N_OUT,) and theta.shape == (chain5.N_OUT, chain5.N_LINKS)
    assert np.allclose(t, chain5.output_grid(), rtol=0.0, atol=1e-12)
    return build_s, run_s, theta


def main(argv: list[str] | None = None) -> int:
    """Run all checks; return the process exit code."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rtol", type=float, default=chain5.RTOL, help="benchmark rtol")
    ap.add_argument("--atol", type=float, default=chain5.ATOL, help="benchmark atol")
    ap.add_argument("--check-rtol", type=float, default=1e-8, help="agreement rtol")
    ap.add_argument("--check-atol", type=float, default=1e-10, help="agreement atol")
    ap.add_argument("--tol", type=float, default=1e-4, help="agreement tolerance (rad)")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs per peer (best)")
    args = ap.parse_args(argv)

    print("1. model consistency (also JIT-compiles the numba functions)")
    check_model_consistency()

    print("2. reference physics")
    t0 = time.perf_counter()
    t_ref, theta_ref = chain5.reference()
    print(
        f"  reference (cvodes rtol={chain5.REF_RTOL:g}, atol={chain5.REF_ATOL:g}): "
        f"{time.perf_counter() - t0:.3f} s build+run"
    )
    check_reference_physics()
    early = t_ref <= 2.0 + 1e-12

    header = (
        f"  {'peer':20s} {'build [s]':>10s} {'run [s]':>10s} {'err [rad]':>10s} {'err t<=2s':>10s}"
    )
    print(
        f"3. benchmark tolerances rtol={args.rtol:g}, atol={args.atol:g} "
        f"(best of {args.repeat} run(s); numba already compiled in step 1)"
    )
    print(header)
    for name, builder in PEERS.items():
        build_s, run_s, theta = time_peer(builder, args.rtol, args.atol, args.repeat)
        err = np.abs(theta - theta_ref).max(axis=1)
        print(
            f"  {name:20s} {build_s:10.3f} {run_s:10.3f} {err.max():10.1e} {err[early].max():10.1e}"
        )

    print(
        f"4. agreement at rtol={args.check_rtol:g}, atol={args.check_atol:g}, tol={args.tol:g} rad"
    )
    print(header)
    failed = []
    for name, builder in PEERS.items():
        build_s, run_s, theta = time_peer(builder, args.check_rtol, args.check_atol, 1)
        err = np.abs(theta - theta_ref).max(axis=1)
        ok = err.max() < args.tol
        print(
            f"  {name:20s} {build_s:10.3f} {run_s:10.3f} {err.max():10.1e} "
            f"{err[early].max():10.1e}  {'ok' if ok else 'FAIL'}"
        )
        if not ok:
            failed.append(name)
    assert not failed, f"peers disagree with the reference: {failed}"
    print("all checks passed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
