"""CVODES driven directly over native code, :mod:`bondlift.numerics.native_cvodes`.

References: the closed-form step response of a mass-spring-damper, CasADi's own CVODES
integrator over the same native right-hand side (the path runs took before, and still
take where the driver is off), and the logistic equation's closed form. Tolerances are
stated per test: two CVODES runs at one tolerance differ by the tolerance's order, not
by round-off, because their Newton iterations solve differently.
"""

from __future__ import annotations

import numpy as np
import pytest
from tests.graph_cases import msd

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import SimulationError
from bondlift.numerics import native, native_cvodes
from bondlift.numerics.integrators import grid_integrator

needs_driver = pytest.mark.skipif(native.compiler() is None or native_cvodes.driver() is None,
                                  reason="no C compiler, or CasADi's CVODES not as expected")


def _step_response(t: np.ndarray) -> np.ndarray:
    # x = F0/k (1 - e^{-zeta wn t'} (cos wd t' + zeta/sqrt(1 - zeta^2) sin wd t'))
    wn, zeta = np.sqrt(50.0 / 2.0), 1.5 / (2.0 * np.sqrt(100.0))
    wd, after = wn * np.sqrt(1 - zeta**2), np.clip(t - 0.5, 0.0, None)
    return 0.2 * (1 - np.exp(-zeta * wn * after) * (
        np.cos(wd * after) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * after)))


def _logistic() -> BondGraph:
    """q' = q (1 - q): q(t) = 1 / (1 + 9 e^{-t}) from q = 0.1."""
    graph = BondGraph("logistic")
    graph.integrator("q", "q*(1 - q)", 0.1)
    return graph


def _blow_up() -> BondGraph:
    """q' = q^2 from q = 1: q = 1 / (1 - t), infinite at t = 1 s."""
    graph = BondGraph("blow_up")
    graph.integrator("q", "q**2", 1.0)
    return graph


@needs_driver
@pytest.mark.parametrize("method", ["cvodes", "adams"])
def test_runs_by_the_driver_match_the_closed_form(method):
    model = compile_system(derive_equations(msd()), jit=True)
    assert model.grid_solver is not None
    result = simulate(model, 5.0, 0.01, rtol=1e-10, atol=1e-12, method=method)
    # the step at 0.5 s is a segment boundary: two driver calls
    assert result.statistics["steps"] > 100
    assert np.abs(result["spring.q"] - _step_response(result.time)).max() < 2e-8


@needs_driver
def test_the_driver_and_casadi_integrator_agree_to_the_tolerance():
    model = compile_system(derive_equations(_logistic()), jit=True)
    grid = np.linspace(0.0, 8.0, 801)
    x0 = model.initial_state()
    p = model.parameter_vector()
    for rtol in (1e-6, 1e-9):
        states, statistics = model.grid_solver.solve(x0, p, 0.0, grid, "cvodes", rtol,
                                                     rtol * 1e-2, 10_000, None)
        exact = 1.0 / (1.0 + 9.0 * np.exp(-grid))
        through_casadi = np.array(grid_integrator(
            model._ode, "cvodes", grid, rtol, rtol * 1e-2, 10_000, False)(x0=x0, p=p)["xf"]).T
        driver_error = np.abs(states[:, 0] - exact).max()
        casadi_error = np.abs(through_casadi[:, 0] - exact).max()
        # each within a few tolerances of the exact value, and of each other
        assert driver_error < 30 * rtol and casadi_error < 30 * rtol
        assert np.abs(states - through_casadi).max() < 30 * rtol
        assert statistics["steps"] > 0 and statistics["rhs_evaluations"] >= statistics["steps"]


@needs_driver
def test_an_offset_start_time_is_the_same_run_shifted():
    model = compile_system(derive_equations(msd()), jit=True)
    x0, p = model.initial_state(), model.parameter_vector()
    grid = np.linspace(0.0, 1.0, 11)
    # from 0.5 s (the step) in relative time, against CasADi's shifted integrator
    shifted, _ = model.grid_solver.solve(x0, p, 0.5, grid, "cvodes", 1e-10, 1e-12, 10_000,
                                         None)
    expected = _step_response(0.5 + grid)
    names = model.state_names
    assert np.abs(shifted[:, names.index("spring.q")] - expected).max() < 1e-8


@needs_driver
def test_a_failure_raises_with_cvodes_message_and_the_run_reports_it_as_before():
    model = compile_system(derive_equations(_blow_up()), jit=True)
    grid = np.linspace(0.0, 2.0, 21)
    with pytest.raises(native_cvodes.NativeSolverError, match=r"of 21 output times"):
        model.grid_solver.solve(model.initial_state(), model.parameter_vector(), 0.0, grid,
                                "cvodes", 1e-6, 1e-8, 500, None)
    # the run retries the segment through CasADi, which fails in its own words, with the
    # outputs before the failure kept
    with pytest.raises(SimulationError) as through_driver:
        simulate(model, 2.0, 0.1, max_steps=500)
    without = compile_system(derive_equations(_blow_up()), jit=True)
    without.__dict__["grid_solver"] = None
    with pytest.raises(SimulationError) as through_casadi:
        simulate(without, 2.0, 0.1, max_steps=500)
    assert str(through_driver.value) == str(through_casadi.value)
    partial = through_driver.value.partial
    assert partial.time[-1] < 1.0 and len(partial.time) == len(through_casadi.value.partial.time)


def test_no_driver_where_it_does_not_apply(monkeypatch):
    model = compile_system(derive_equations(msd()))  # the virtual machine: no library
    assert model.native_library is None and model.grid_solver is None
    assert native_cvodes.grid_solver(None, 2, False) is None
    monkeypatch.setenv(native_cvodes.ENVIRONMENT, "0")
    assert not native_cvodes.enabled()
    if native.compiler() is not None:
        jitted = compile_system(derive_equations(msd()), jit=True)
        assert jitted.native is not None and jitted.grid_solver is None
        monkeypatch.setenv(native_cvodes.ENVIRONMENT, "1")
        assert native_cvodes.grid_solver(jitted.native_library, 2, True) is None  # sparse
        assert native_cvodes.grid_solver(jitted.native_library,
                                         native_cvodes.MAX_STATES + 1, False) is None


@needs_driver
def test_a_signal_stops_a_long_run_in_the_driver():
    # Ctrl+C, or any signal whose Python handler raises: the kernel's timer stands in for
    # the terminal (the driver holds the GIL, so no Python thread could send it)
    import re
    import signal

    class StopError(Exception):
        pass

    def stop(signum, frame):
        raise StopError

    graph = BondGraph("oscillator")  # q'' = -q: it never settles
    graph.integrator("q", "v", 1.0)
    graph.integrator("v", "-q", 0.0)
    model = compile_system(derive_equations(graph), jit=True)
    grid = np.linspace(0.0, 2e5, 400_001)  # about 6 s of solving
    previous = signal.signal(signal.SIGALRM, stop)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        with pytest.raises(StopError) as stopped:
            model.grid_solver.solve(model.initial_state(), model.parameter_vector(), 0.0, grid,
                                    "cvodes", 1e-10, 1e-12, 100_000, None)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    # stopped in the run, not after it: the note says how far it got
    note = re.search(r"after (\d+) of 400001 output times", " ".join(stopped.value.__notes__))
    assert note and 0 < int(note.group(1)) < 400_001 / 2


@needs_driver
def test_short_integrations_of_the_dense_solution_by_the_driver_match_casadi():
    from bondlift.numerics.dense import states_after

    model = compile_system(derive_equations(msd()), jit=True)
    x0, p = model.initial_state(), model.parameter_vector()
    fractions = (0.25, 0.5, 0.75, 1.0)
    names = model.state_names
    # from the step at 0.5 s over 0.8 s, against the closed form
    start = model.grid_solver.solve(x0, p, 0.0, np.array([0.0, 0.5]), "cvodes", 1e-11,
                                    1e-13, 10_000, None)[0][-1]
    direct = states_after(model, start, p, 0.5, 0.8, fractions, 1e-10, 1e-12)
    expected = _step_response(0.5 + 0.8 * np.array(fractions))
    assert np.abs(direct[:, names.index("spring.q")] - expected).max() < 1e-8
    model.__dict__["grid_solver"] = None
    through_casadi = states_after(model, start, p, 0.5, 0.8, fractions, 1e-10, 1e-12)
    assert np.abs(direct - through_casadi).max() < 1e-8


@needs_driver
def test_a_run_names_the_cvodes_path_it_took():
    model = compile_system(derive_equations(msd()), jit=True)
    assert simulate(model, 1.0, 0.1).statistics["integrator"] == "native driver"
    model.__dict__["grid_solver"] = None
    assert simulate(model, 1.0, 0.1).statistics["integrator"] == "CasADi"
    assert "integrator" not in simulate(model, 1.0, 0.1, method="RK45").statistics
