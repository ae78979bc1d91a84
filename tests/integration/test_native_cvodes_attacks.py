"""Attacks on the native CVODES driver (review N of 63e544f, fa774a0).

Each test runs a model through the driver (:mod:`bondlift.numerics.native_cvodes`,
checked to have served the run rather than its CasADi fallback) and compares it with
a reference written here: a closed form, ``scipy.linalg.expm`` of a linear system, or
CasADi's own integrator (at tight tolerances in the virtual machine, or over the same
native code) (the path runs took before; for failures, the
message and partial result must be the same). Tolerances are stated per test; two CVODES
runs at one tolerance differ by the tolerance's order, since their Newton iterations
solve differently.

Found: the LU's back substitution applied row interchanges in LINPACK's order to a
LAPACK-style factorisation (fixed, now numerics/dense_lu.c; the stiff chain took 996103
steps).
Found and fixed: output times closer than 1e-9 s to each other never advanced (both
paths; now refused), and an illegal ``max_order`` was not a
:class:`~bondlift.errors.ModelError` (now it is).
"""

from __future__ import annotations

import pickle
import resource
import threading

import numpy as np
import pytest
from scipy.linalg import expm
from tests.graph_cases import msd

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError, SimulationError
from bondlift.numerics import native, native_cvodes
from bondlift.numerics.simulate import CHUNK

pytestmark = pytest.mark.skipif(
    native.compiler() is None or native_cvodes.driver() is None,
    reason="no C compiler, or CasADi's CVODES not as expected")


def _compiled(graph: BondGraph):
    model = compile_system(derive_equations(graph), jit=True)
    assert model.grid_solver is not None
    return model


def _forced_driver(model) -> None:
    """Runs of ``model`` through the driver even beyond its size limit (the policy's
    :data:`~bondlift.numerics.native_cvodes.MAX_STATES` leaves larger models to CasADi,
    where the driver is slower; its solve must still be right)."""
    assert native_cvodes.grid_solver(model.native_library, len(model.state_names),
                                     False) is None
    model.__dict__["grid_solver"] = native_cvodes.GridSolver(model.native_library,
                                                             len(model.state_names))


def _without_driver(model) -> None:
    """Runs of ``model`` through CasADi's integrator from here on."""
    model.__dict__["grid_solver"] = None  # the cached property's value
    assert model.grid_solver is None


@pytest.fixture
def driver_calls(monkeypatch):
    """The outcome of every driver call: ``"ok"`` or the NativeSolverError's text."""
    calls: list[str] = []
    original = native_cvodes.GridSolver.solve

    def watched(self, *args, **kwargs):
        try:
            solved = original(self, *args, **kwargs)
        except native_cvodes.NativeSolverError as failure:
            calls.append(str(failure))
            raise
        calls.append("ok")
        return solved

    monkeypatch.setattr(native_cvodes.GridSolver, "solve", watched)
    return calls


def _step_response(t: np.ndarray) -> np.ndarray:
    """msd's spring.q: F0/k (1 - e^{-zeta wn t'} (cos wd t' + zeta/sqrt(1-zeta^2) sin wd t'))."""
    wn, zeta = np.sqrt(50.0 / 2.0), 1.5 / (2.0 * np.sqrt(100.0))
    wd, after = wn * np.sqrt(1 - zeta**2), np.clip(t - 0.5, 0.0, None)
    return 0.2 * (1 - np.exp(-zeta * wn * after) * (
        np.cos(wd * after) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * after)))


# --- Jacobian layouts -------------------------------------------------------------


def test_a_dense_jacobian_layout_matches_the_matrix_exponential(driver_calls):
    # every entry of A nonzero: CasADi's generated pattern is the dense [3, 3, 1]
    a = np.array([[-1.0, 2.0, 0.5], [-3.0, -0.5, 1.0], [0.2, -1.0, -2.0]])
    graph = BondGraph("dense")
    for i, name in enumerate("abc"):
        graph.integrator(name, " + ".join(f"({a[i, j]})*{s}" for j, s in enumerate("abc")),
                         (1.0, 0.0, -1.0)[i])
    model = _compiled(graph)
    result = simulate(model, 3.0, 0.01, rtol=1e-11, atol=1e-13)
    exact = np.array([expm(a * t) @ [1.0, 0.0, -1.0] for t in result.time])
    assert driver_calls == ["ok"]
    assert np.abs(result.states - exact).max() < 1e-9  # measured 1.85e-10, CasADi alike


def test_empty_jacobian_columns_zero_rates_and_one_state(driver_calls):
    # b appears nowhere in the rates but a's; c's rate is time only; d's is zero
    graph = BondGraph("empty_columns")
    graph.integrator("a", "-b", 1.0)
    graph.integrator("b", "0", 2.0)
    graph.integrator("c", "t", 0.0)
    graph.integrator("d", "0", -1.5)
    result = simulate(_compiled(graph), 2.0, 0.01, rtol=1e-11, atol=1e-13)
    t = result.time
    exact = np.column_stack([1 - 2 * t, 2 + 0 * t, t**2 / 2, -1.5 + 0 * t])
    assert np.abs(result.states - exact).max() < 1e-11  # measured 4.2e-13
    one = BondGraph("one_state")  # a 1 x 1 Jacobian (dense pattern [1, 1, 1])
    one.integrator("q", "-3*q", 2.0)
    single = simulate(_compiled(one), 1.0, 0.01, rtol=1e-11, atol=1e-13)
    assert np.abs(single.states[:, 0] - 2 * np.exp(-3 * single.time)).max() < 1e-9  # 2.1e-10
    assert driver_calls == ["ok", "ok"]


# --- the LU with row interchanges (the bug fixed here) ------------------------------


def test_the_stiff_chain_needs_row_interchanges_and_takes_casadi_steps():
    # Newton matrices I - gamma J of the 5-link chain (pins of 1e7 N/m; the stiff_chain
    # benchmark's model) need partial pivoting beyond the first column. With the
    # interchanges misapplied the driver took 996103 steps and 46905 Newton failures in
    # the first 0.5 s alone, 0.195 rad from the reference; fixed: 4505 steps over 5 s, no
    # Newton failure (CasADi: 5176). Reference: CasADi's integrator (its direct solve)
    # at rtol 1e-11 in the virtual machine.
    from bondlift.library.planar import pendulum_chain

    graph = pendulum_chain(5, 1.0, 1.0, 1.0e7, 2.0e3, 9.81)
    model = compile_system(derive_equations(graph), jit=True)
    _forced_driver(model)  # 30 states
    grid = np.linspace(0.0, 2.0, 201)
    states, statistics = model.grid_solver.solve(
        model.initial_state(), model.parameter_vector(), 0.0, grid, "cvodes", 1e-6, 1e-8,
        100_000, None)
    reference_model = compile_system(derive_equations(graph))
    reference = simulate(reference_model, None, t_eval=grid, rtol=1e-11, atol=1e-13)
    through_casadi = simulate(reference_model, None, t_eval=grid, rtol=1e-6, atol=1e-8)
    angles = [model.state_names.index(f"link{i}.theta") for i in range(1, 6)]
    error = np.abs(states[:, angles] - reference.states[:, angles]).max()
    casadi_error = np.abs(through_casadi.states[:, angles]
                          - reference.states[:, angles]).max()
    assert statistics["nonlinear_failures"] < 50  # measured 0
    assert statistics["steps"] < 2 * through_casadi.statistics["steps"]
    assert error < 1e-4 and casadi_error < 1e-4  # measured 1.7e-5 (CasADi 1.1e-5)


def test_the_parasitic_paper_lift_by_the_driver_matches_a_tight_reference(driver_calls):
    # 50 states, pins of 2e9 N/m (beyond the driver's size limit: forced here). Before
    # the fix 64045 steps and 23051 Newton failures (2.1 s); now 8219 and 0 (CasADi: 7293)
    from dataclasses import replace

    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.simulation import SINGULAR_STOPS, prepare

    spec = load_preset("paper-2stage")
    spec = replace(spec, scenario=replace(spec.scenario, formulation="parasitic"))
    prepared = prepare(spec, jit=True)
    model, scenario = prepared.model, prepared.spec.scenario
    assert len(model.state_names) == 50
    _forced_driver(model)

    def height(rtol):
        result = simulate(model, scenario.duration, scenario.output_step,
                          parameters=prepared.parameters or None,
                          initial=prepared.initial_state, rtol=rtol, atol=rtol * 1e-2,
                          events=SINGULAR_STOPS)
        return result, result["platform_height"]

    direct, by_driver = height(scenario.rtol)
    assert driver_calls and set(driver_calls) == {"ok"}  # the driver ran it, no fallback
    _without_driver(model)
    through_casadi, by_casadi = height(scenario.rtol)
    _, reference = height(1e-10)
    assert direct.status == through_casadi.status == "complete"
    assert np.abs(by_driver - reference).max() < 2e-6  # measured 4.6e-7 m
    assert np.abs(by_casadi - reference).max() < 2e-6  # measured 2.3e-7 m
    assert direct.statistics["steps"] < 1.5 * through_casadi.statistics["steps"]


# --- grids and segments -------------------------------------------------------------


def test_more_than_a_chunk_of_intervals_across_a_step_input(driver_calls):
    model = _compiled(msd())
    q = model.state_names.index("spring.q")
    result = simulate(model, 12.0, 0.001, rtol=1e-10, atol=1e-12)
    assert len(result.time) == 12_001 > 2 * CHUNK
    assert result.time[-1] == 12.0
    # the switch at 0.5 s, then chunks of 5000 intervals: 4 segments, all by the driver
    assert driver_calls == ["ok"] * 4
    assert np.abs(result.states[:, q] - _step_response(result.time)).max() < 5e-9  # 8.9e-10


def test_output_times_from_a_later_start_and_beside_the_switch(driver_calls):
    model = _compiled(msd())
    q = model.state_names.index("spring.q")
    zero = np.zeros(len(model.state_names))  # at rest at 0.3 s, as from 0 (the step is at 0.5)
    later = simulate(model, 3.0, t_eval=np.linspace(0.3, 3.0, 7001), initial=zero,
                     rtol=1e-10, atol=1e-12)
    assert later.time[0] == 0.3
    assert np.abs(later.states[:, q] - _step_response(later.time)).max() < 5e-9  # 6.5e-10
    beside = np.array([0.0, 0.2, 0.5 - 1e-9, 0.5 + 1e-9, 0.7, 2.0])  # (closer: refused)
    near = simulate(model, 2.0, t_eval=beside, rtol=1e-10, atol=1e-12)
    assert np.array_equal(near.time, beside)
    assert np.abs(near.states[:, q] - _step_response(beside)).max() < 1e-9
    assert driver_calls and set(driver_calls) == {"ok"}


def test_output_times_half_a_nanosecond_apart_are_refused():
    # were: skipped without the solver's time advancing, through the driver and CasADi's
    # integrator alike (a grid of 0.5 ns steps never left the initial state: 1.0 off at
    # 1 us on q' = 1e6)
    graph = BondGraph("fast_ramp")
    graph.integrator("q", "1e6", 0.0)
    times = np.arange(2001) * 0.5e-9
    for through_driver in (True, False):
        model = _compiled(graph)
        if not through_driver:
            _without_driver(model)
        with pytest.raises(ModelError, match="closer than 1e-09 s") as refused:
            simulate(model, None, t_eval=times, rtol=1e-10, atol=1e-12)
        assert refused.value.where == "t_eval"
    # two nanoseconds apart are resolved: q = 1e6 t
    result = simulate(_compiled(graph), None, t_eval=np.arange(2001) * 2e-9, rtol=1e-10,
                      atol=1e-12)
    assert np.abs(result.states[:, 0] - 1e6 * result.time).max() < 1e-9


def test_a_stop_event_after_driver_segments_is_where_the_closed_form_crosses(driver_calls):
    from scipy.optimize import brentq

    from bondlift.numerics.compiled import StopEvent

    crossing = brentq(lambda t: _step_response(np.array(t)) - 0.3, 0.5, 1.1, xtol=1e-14)
    stopped = []
    for through_driver in (True, False):
        model = _compiled(msd())
        if not through_driver:
            _without_driver(model)
        stopped.append(simulate(model, 20.0, 0.01, rtol=1e-10, atol=1e-12,
                                events=[StopEvent("high", "spring.q - 0.3", 1)]))
    assert [r.status for r in stopped] == ["event", "event"]
    assert abs(stopped[0].time[-1] - crossing) < 1e-8  # measured 2.4e-10 s, either way
    assert len(stopped[0].time) == len(stopped[1].time)
    assert np.abs(stopped[0].time - stopped[1].time).max() < 1e-9  # located from
    # output states that differ at the tolerance's order
    assert np.abs(stopped[0].states - stopped[1].states).max() < 1e-9
    assert set(driver_calls) == {"ok"}


# --- failures ---------------------------------------------------------------------


@pytest.mark.parametrize("rate, start", [("sqrt(1 - t)", 0.0),    # NaN after 1 s
                                         ("1/(1 - t)", 0.0),      # infinite at 1 s
                                         ("-q", float("nan"))])   # NaN from the start
def test_a_failing_rate_fails_alike_with_and_without_the_driver(rate, start, capfd,
                                                                driver_calls):
    graph = BondGraph("failing")
    graph.integrator("q", rate, start)
    direct, through_casadi = _compiled(graph), _compiled(graph)
    _without_driver(through_casadi)
    capfd.readouterr()
    with pytest.raises(SimulationError) as by_driver:
        simulate(direct, 2.0, 0.1)
    assert capfd.readouterr().err == ""  # CVODES' own messages go to its handler
    assert driver_calls and driver_calls[0] != "ok"  # it failed in the driver, then in CasADi
    with pytest.raises(SimulationError) as by_casadi:
        simulate(through_casadi, 2.0, 0.1)
    assert str(by_driver.value) == str(by_casadi.value)
    one, other = by_driver.value.partial, by_casadi.value.partial
    assert np.array_equal(one.time, other.time)
    assert np.array_equal(one.states, other.states, equal_nan=True)


def test_too_few_steps_in_the_driver_reports_the_step_limit(driver_calls):
    model = _compiled(msd())
    with pytest.raises(native_cvodes.NativeSolverError, match=r"mxstep.*after 1 of 11"):
        model.grid_solver.solve(model.initial_state(), model.parameter_vector(), 0.0,
                                np.linspace(0.0, 1.0, 11), "cvodes", 1e-8, 1e-10, 1, None)


@pytest.mark.parametrize("order", [-1, 0, 6, 2**40, 2.0, True])
def test_an_illegal_highest_order_is_a_model_error(order):
    # was: with the driver -1 and 2**40 (ctypes wrapped it to 0) ran at order 5, while
    # CasADi's integrator raised a bare RuntimeError (CV_ILL_INPUT); 6 that either way
    model = _compiled(msd())
    with pytest.raises(ModelError, match="max_order"):
        simulate(model, 1.0, 0.1, max_order=order)
    with pytest.raises(ModelError, match="from 1 to 12"):
        simulate(model, 1.0, 0.1, method="adams", max_order=13)
    assert simulate(model, 1.0, 0.1, method="adams", max_order=12).status == "complete"


# --- memory, threads, the model store -----------------------------------------------


def _resident_kb() -> int:
    with open("/proc/self/statm") as statm:
        return int(statm.read().split()[1]) * resource.getpagesize() // 1024


@pytest.mark.skipif(not __import__("os").path.exists("/proc/self/statm"), reason="Linux")
def test_twenty_thousand_driver_runs_do_not_grow_the_process():
    graph = BondGraph("oscillator")
    graph.integrator("q", "v", 1.0)
    graph.integrator("v", "-q - 0.001*v", 0.0)
    model = _compiled(graph)
    solver, x0, p = model.grid_solver, model.initial_state(), model.parameter_vector()
    grid = np.linspace(0.0, 1.0, 11)
    for _ in range(1000):  # warm: allocator pools, ctypes' caches
        solver.solve(x0, p, 0.0, grid, "cvodes", 1e-6, 1e-8, 1000, None)
    before = _resident_kb()
    for _ in range(20_000):
        solver.solve(x0, p, 0.0, grid, "cvodes", 1e-6, 1e-8, 1000, None)
    for _ in range(5000):  # failing runs leave through the other exit
        with pytest.raises(native_cvodes.NativeSolverError):
            solver.solve(x0, p, 0.0, grid, "cvodes", 1e-6, 1e-8, 1, None)
    # a run allocates ~ 10 kB (CVODES' memory, GMRES' Krylov vectors): a leak of even
    # 100 bytes a run would be 2.5 MB here; measured +4 kB and +36 kB
    assert _resident_kb() - before < 1024


def test_threads_sharing_one_model_each_get_the_closed_form(driver_calls):
    model = _compiled(msd())
    q = model.state_names.index("spring.q")
    alone = simulate(model, 5.0, 0.001, rtol=1e-10, atol=1e-12)
    results: dict[int, object] = {}

    def run(k: int) -> None:
        results[k] = simulate(model, 5.0, 0.001, rtol=1e-10, atol=1e-12)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(4)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    assert sorted(results) == [0, 1, 2, 3]
    for result in results.values():
        # the driver holds the GIL: the runs take turns, each the same as alone
        assert np.array_equal(result.states, alone.states)
    assert np.abs(alone.states[:, q] - _step_response(alone.time)).max() < 5e-9
    assert set(driver_calls) == {"ok"}


def test_a_stored_model_whose_library_file_is_gone(tmp_path, monkeypatch):
    monkeypatch.setenv(native.CACHE_ENVIRONMENT, str(tmp_path))
    model = compile_system(derive_equations(msd()), jit=True)
    library = model.native_library
    assert library is not None and library.parent == tmp_path
    loaded = pickle.loads(pickle.dumps(model))  # what the model store keeps and loads
    assert loaded.native_library == library and loaded.grid_solver is not None
    q = model.state_names.index("spring.q")
    first = simulate(loaded, 2.0, 0.01, rtol=1e-10, atol=1e-12)
    assert np.abs(first.states[:, q] - _step_response(first.time)).max() < 5e-9
    # the cache emptied under a loaded model: the mapped library stays usable
    again = pickle.loads(pickle.dumps(model))
    library.unlink()
    for kept in (loaded, again):  # a driver made before, and one made after the unlink
        result = simulate(kept, 2.0, 0.01, rtol=1e-10, atol=1e-12)
        assert np.abs(result.states[:, q] - _step_response(result.time)).max() < 5e-9


# --- stability limit detection ------------------------------------------------------


def test_order_five_on_a_lightly_damped_oscillator_matches_the_closed_form(driver_calls):
    # zeta = 0.001 at 1 Hz over 50 periods: BDF 3..5 is stability-limited there
    zeta, w = 0.001, 2 * np.pi
    graph = BondGraph("light")
    graph.integrator("q", "v", 1.0)
    graph.integrator("v", f"-({w**2})*q - ({2 * zeta * w})*v", 0.0)
    model = _compiled(graph)
    result = simulate(model, 50.0, 0.01, rtol=1e-8, atol=1e-10)
    t, wd = result.time, w * np.sqrt(1 - zeta**2)
    exact = np.exp(-zeta * w * t) * (np.cos(wd * t) + zeta / np.sqrt(1 - zeta**2) *
                                     np.sin(wd * t))
    assert np.abs(result.states[:, 0] - exact).max() < 2e-5  # measured 4.0e-6, 7829 steps
    low = simulate(model, 50.0, 0.01, rtol=1e-8, atol=1e-10, max_order=3)
    # order 3 takes 33487 steps to an error of 4.7e-5: 5 is better on both
    assert result.statistics["steps"] < low.statistics["steps"]
    assert set(driver_calls) == {"ok"}


# --- the driver's own inputs ----------------------------------------------------------


def test_vectors_of_the_wrong_length_are_refused_before_the_c_reads_them():
    # fresh arrays (a slice of the right vector would hide the read past its end)
    model = _compiled(msd())
    x0, p = model.initial_state(), model.parameter_vector()
    grid = np.linspace(0.0, 1.0, 3)
    for states, parameters, times in ((x0[:1].copy(), p, grid), (x0, p[:1].copy(), grid),
                                      (x0, np.append(p, 1.0), grid), (x0, p, grid[:0])):
        with pytest.raises(ModelError, match="the driver takes 2 initial states, 2 param"):
            model.grid_solver.solve(states, parameters, 0.0, times, "cvodes", 1e-8, 1e-10,
                                    100, None)


def test_a_step_limit_beyond_the_c_long_is_no_limit_rather_than_one():
    # ctypes wrapped 2**64 + 1 to 1 step: the run failed in the driver (measured before
    # the fix: "mxstep steps taken before reaching tout" at t = 1.7e-4 s)
    model = _compiled(msd())
    x0, p = model.initial_state(), model.parameter_vector()
    grid = np.array([0.0, 5.0])
    huge, _ = model.grid_solver.solve(x0, p, 0.0, grid, "cvodes", 1e-8, 1e-10, 2**64 + 1,
                                      None)
    plain, statistics = model.grid_solver.solve(x0, p, 0.0, grid, "cvodes", 1e-8, 1e-10,
                                                100_000, None)
    assert statistics["steps"] > 1 and np.array_equal(huge, plain)
