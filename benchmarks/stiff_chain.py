"""Workload: the stiff 30-state planar 5-link chain (engine kernel).

bondlift's compiled bond graph against the same equations written by hand for
CasADi CVODES, scipy LSODA with numba right-hand side and Jacobian, and scipy
Radau with a plain numpy right-hand side (peers in ``benchmarks/peers``).
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.peers import chain5
from benchmarks.timing import Measurement, median_time
from bondlift import compile_system, derive_equations, simulate
from bondlift.library.planar import pendulum_chain

WORKLOAD = "stiff_chain"


def _errors(theta: np.ndarray) -> tuple[float, float]:
    t_ref, theta_ref = chain5.reference()
    error = np.abs(theta - theta_ref)
    return float(error.max()), float(error[t_ref <= 2.0].max())


def bondlift_tool(repeats: int) -> Measurement:
    started = time.perf_counter()
    graph = pendulum_chain(chain5.N_LINKS, chain5.L, chain5.M, chain5.K, chain5.C, chain5.G)
    model = compile_system(derive_equations(graph))
    grid = chain5.output_grid()
    simulate(model, chain5.T_END, t_eval=grid, rtol=chain5.RTOL, atol=chain5.ATOL)
    compile_s = time.perf_counter() - started

    def run():
        return simulate(model, chain5.T_END, t_eval=grid, rtol=chain5.RTOL, atol=chain5.ATOL)

    wall, result = median_time(run, repeats)
    theta = np.column_stack([result[f"link{i}.theta"] for i in range(1, chain5.N_LINKS + 1)])
    error, early = _errors(theta)
    return Measurement(WORKLOAD, "bondlift (CasADi CVODES backend)", wall, compile_s, error,
                       {"error_t_le_2s": early, "states": len(model.state_names)})


def peer_tool(label: str, build, repeats: int) -> Measurement:
    started = time.perf_counter()
    run = build(chain5.RTOL, chain5.ATOL)
    run()
    compile_s = time.perf_counter() - started
    wall, (_, theta) = median_time(run, repeats)
    error, early = _errors(theta)
    return Measurement(WORKLOAD, label, wall, compile_s, error, {"error_t_le_2s": early})


def measure(repeats: int = 5, slow_repeats: int = 1) -> list[Measurement]:
    """Run every tool on the workload; bondlift first (the ratio base)."""
    return [
        bondlift_tool(repeats),
        peer_tool("CasADi CVODES (hand-written SX)", chain5.build_casadi_cvodes, repeats),
        peer_tool("scipy LSODA + numba rhs/jac", chain5.build_scipy_lsoda_numba, repeats),
        peer_tool("scipy Radau + numpy rhs", chain5.build_scipy_radau_numpy, slow_repeats),
    ]
