"""The continuous solution at and between its nodes (numerics/dense.py), beyond
test_dense.py: the interpolant through the nodes, states integrated to added times,
spans below a level, the last exit from a band, and the mapped sizes.

The model and its closed form are those of test_dense.py: a mass-spring-damper pushed
by a force step at t0 = 0.5 s, sampled every 0.3 s (coarser than half its period) for 14 s.
"""

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.numerics.dense import _padded, dense_solution, states_at

M, K, C, F0, T0 = 2.0, 50.0, 1.5, 10.0, 0.5
WN, ZETA = np.sqrt(K / M), C / (2 * np.sqrt(K * M))
WD = WN * np.sqrt(1 - ZETA**2)


def displacement(t):
    tau = np.clip(np.asarray(t, float) - T0, 0.0, None)
    decay = np.exp(-ZETA * WN * tau)
    return F0 / K * (1 - decay * (np.cos(WD * tau) + ZETA * WN / WD * np.sin(WD * tau)))


@pytest.fixture(scope="module")
def run():
    bg = BondGraph("msd")
    bg.add("force", "Se", effort=f"{F0}*step({T0})")
    bg.add("j", "1")
    bg.add("mass", "I", inertia=M)
    bg.add("spring", "C", stiffness=K)
    bg.add("damper", "R", resistance=C)
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    model = compile_system(derive_equations(bg))
    result = simulate(model, 14.0, 0.3, rtol=1e-10, atol=1e-12)  # settled within 2 % by 14 s
    dense = dense_solution(model, result.time, result.states, result.parameters,
                           {"x": "spring.q", "v": "mass.f"},
                           rtol=1e-7, solver_rtol=1e-10, solver_atol=1e-12)
    return model, result, dense


def test_the_interpolant_meets_the_output_samples_to_its_tolerance(run):
    # nodes start at every 4th output point and join the others only where needed, so
    # between nodes the interpolant meets the samples to the refinement's rtol (1e-7)
    _, result, dense = run
    scale = np.max(np.abs(result["spring.q"]))
    np.testing.assert_allclose(dense.at("x", result.time), result["spring.q"],
                               rtol=0, atol=1e-7 * scale)
    nodes = np.isin(result.time, dense.time)
    np.testing.assert_allclose(dense.at("x", result.time[nodes]),
                               result["spring.q"][nodes], rtol=0, atol=1e-12)


def test_the_nodes_span_the_run_and_include_the_switching_time(run):
    _, result, dense = run
    assert dense.time[0] == result.time[0] and dense.time[-1] == result.time[-1]
    assert np.any(np.isclose(dense.time, T0, atol=1e-12))
    assert np.all(np.diff(dense.time) > 0)


def test_states_at_added_times_are_integrated_to_the_closed_form(run):
    model, result, dense = run
    extra = np.array([0.123, 0.77, 3.33, 9.99, 50.0, -1.0])  # the last two outside
    times, states = states_at(model, dense, extra, result.parameters,
                              solver_rtol=1e-10, solver_atol=1e-12)
    assert np.all(np.diff(times) > 0) and len(times) == len(dense.time) + 4
    q = states[:, model.state_names.index("spring.q")]
    np.testing.assert_allclose(q, displacement(times), rtol=0, atol=1e-8)


def test_spans_below_a_level_and_the_last_exit_from_a_band(run):
    _, _, dense = run
    final = F0 / K
    # before the step the spring is at rest: below 1 % of its final deflection until
    # shortly after t0
    ((start, end), *_) = dense.spans_below("x", 0.01 * final)
    assert start == 0.0 and T0 < end < T0 + 0.1
    settled = dense.last_outside("x", 0.98 * final, 1.02 * final)
    assert settled is not None and T0 < settled < 14.0
    later = np.linspace(settled + 1e-6, 14.0, 200)
    assert np.all(np.abs(displacement(later) - final) <= 0.02 * final + 1e-9)


@pytest.mark.parametrize(("count", "size"), [(1, 1), (2, 2), (3, 4), (17, 32), (255, 256),
                                             (256, 256), (3001, 3001)])
def test_mapped_sizes_are_powers_of_two_below_256_and_exact_above(count, size):
    assert _padded(count) == size


def test_nodes_between_output_points_carry_the_integrated_state(run):
    # the 0.3 s samples do not resolve the ringing: the refinement integrates between
    # neighbouring output points and keeps states there; each is the motion's own
    model, result, dense = run
    inner = ~np.isin(dense.time, result.time) & ~np.isclose(dense.time, T0, atol=1e-12)
    assert inner.sum() > 10
    q = dense.states[inner, model.state_names.index("spring.q")]
    np.testing.assert_allclose(q, displacement(dense.time[inner]), rtol=0, atol=1e-8)
    np.testing.assert_allclose(dense.values[inner, dense.names.index("x")],
                               displacement(dense.time[inner]), rtol=0, atol=1e-8)
