"""Check the passive-lift peers and the reference against each other.

Run from the repository root::

    .venv/bin/python -m benchmarks.peers.check_lift

Steps
-----
1. Reference: the 30-digit energy quadrature against a DOP853 solution of the
   hand-written equation at ``rtol = 1e-12`` and against bondlift's
   ``ReducedLift`` (its validation model, ``rtol = 1e-11``); and a 40-digit
   quadrature against the 30-digit one.
2. Model consistency: the Kane right-hand side (sympy) equals the
   hand-written one at random states.
3. Error and run time (best of ``--repeat``) of every peer, scipy at several
   tolerances and MuJoCo at three time steps for each integrator/constraint
   setting.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from benchmarks.peers import lift_mujoco, lift_pydy, lift_scipy  # noqa: E402
from benchmarks.peers import lift_reference as lift  # noqa: E402


def best_time(run, repeat: int) -> tuple[float, np.ndarray]:
    """Best wall time of ``repeat`` runs (s) and the last heights (m)."""
    best, height = np.inf, np.empty(0)
    for _ in range(repeat):
        started = time.perf_counter()
        _, height = run()
        best = min(best, time.perf_counter() - started)
    return best, height


def check_reference() -> None:
    """Assert the quadrature reference agrees with tight ODE solutions."""
    t, h_ref = lift.reference()
    tight = lift.max_error(lift_scipy.scipy_lift(1e-12, 1e-14, "DOP853")[1])
    print(f"  hand-written equation, DOP853 rtol 1e-12 : {tight:.1e} m")
    assert tight < 1e-11
    try:
        from bondlift.scissor.reduced import ReducedLift
    except ImportError:  # pragma: no cover - running outside the project
        print("  bondlift ReducedLift not importable, skipped")
    else:
        reduced = ReducedLift(
            lift.STAGES, lift.L, lift.LINK_MASS, lift.PLATFORM_MASS, lift.SLIDER_MASS, lift.G
        )
        theta = reduced.simulate(lift.THETA0, lambda _: lift.SLIDER_FORCE, t)
        error = lift.max_error(lift.height(theta))
        print(f"  bondlift ReducedLift, DOP853 rtol 1e-11  : {error:.1e} m")
        assert error < 1e-10
    digits40 = np.abs(lift._reference_height.__wrapped__(40) - h_ref).max()
    print(f"  40-digit against 30-digit quadrature     : {digits40:.1e} m")
    assert digits40 < 1e-14
    print(f"  H(0.5 s) = {h_ref[-1]:.12f} m (drop {lift.H0 - h_ref[-1]:.6f} m)")


def check_kane_rhs(samples: int = 50, seed: int = 0) -> None:
    """Assert the Kane and hand-written right-hand sides agree."""
    kane, hand = lift_pydy.rhs(lift_pydy.derive()), lift_scipy.rhs()
    rng = np.random.default_rng(seed)
    worst = 0.0
    for _ in range(samples):
        y = rng.uniform([0.05, -3.0], [1.5, 3.0])
        a, b = kane(0.0, y)[1], hand(0.0, y)[1]
        worst = max(worst, abs(a - b) / max(abs(b), 1.0))
    print(f"  Kane vs hand-written acceleration, max rel diff: {worst:.1e}")
    assert worst < 1e-12


def main(argv: list[str] | None = None) -> int:
    """Run all checks; return the process exit code."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="timed runs per setting (best)")
    args = parser.parse_args(argv)

    print("1. reference (energy quadrature, mpmath)")
    check_reference()
    print("2. model consistency")
    check_kane_rhs()

    print("3. peers: max |H - H_ref| and best run time")
    rows = []
    for method in ("RK45", "LSODA", "DOP853"):
        for rtol in (1e-3, 5e-4, 1e-4, 1e-6, 1e-8):
            run = lift_scipy.build_scipy(rtol, lift.ATOL, method)
            rows.append((f"scipy {method} rtol {rtol:.0e}", *best_time(run, args.repeat)))
    rows.append(("Kane RK45 rtol 1e-06", *best_time(lift_pydy.build_pydy(), args.repeat)))
    for integrator, constraints in (
        ("Euler", "default"),
        ("implicitfast", "default"),
        ("RK4", "default"),
        ("implicitfast", "stiff"),
        ("RK4", "stiff"),
    ):
        for dt in (2e-3, 1e-3, 5e-4):
            run = lift_mujoco.build_mujoco(dt, integrator, constraints)
            label = f"MuJoCo {integrator} {constraints} dt {dt:g}"
            rows.append((label, *best_time(run, args.repeat)))
    print(f"  {'setting':40s} {'run [ms]':>9s} {'error [m]':>10s}")
    for label, wall, height in rows:
        print(f"  {label:40s} {wall * 1e3:9.3f} {lift.max_error(height):10.2e}")
    print("all checks passed")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
