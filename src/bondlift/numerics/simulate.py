"""Time integration of a compiled model.

Solvers
-------
``"cvodes"`` (default)
    SUNDIALS CVODES, variable-order BDF with Newton iterations and the exact
    Jacobian: for stiff systems (parasitic joints, motors).
``"adams"``
    CVODES Adams-Moulton with functional iteration: non-stiff systems.
``"RK45"``, ``"DOP853"``, ``"Radau"``, ``"BDF"``, ``"LSODA"``
    :func:`scipy.integrate.solve_ivp`, fed the compiled right-hand side and Jacobian.
"""

from __future__ import annotations

import math
import time as clock
import weakref
from collections.abc import Callable, Mapping, Sequence

import casadi as ca
import numpy as np

from bondlift.errors import ModelError, PivotGrowthError, SimulationError
from bondlift.numerics.compiled import CompiledModel, StopEvent
from bondlift.numerics.evaluation import at_points, function_buffer
from bondlift.numerics.integrators import ADAMS_CORRECTOR_COEFFICIENT
from bondlift.numerics.methods import CASADI_METHODS, METHODS
from bondlift.numerics.native_cvodes import NativeSolverError
from bondlift.numerics.pivoting import GROWTH_CHECKS, GROWTH_LIMIT
from bondlift.numerics.result import Result
from bondlift.numerics.switching import PointMaps

MAX_OUTPUT_POINTS = 10_000_000  # output times of one run at the most (memory)
CHUNK = 5000  # output intervals per integrator call (progress and events are checked between)
MIN_OUTPUT_SPACING = 1e-9  # s, between output times (CVODES' time resolution here)
MAX_ORDERS = {"cvodes": 5, "adams": 12}  # CVODES' highest BDF and Adams orders
# statistics["integrator"] of a CVODES run: which path integrated its segments
NATIVE_INTEGRATOR, CASADI_INTEGRATOR = "native driver", "CasADi"


def output_grid(t_end: float, dt_out: float, t_start: float = 0.0) -> np.ndarray:
    """Uniform output times from ``t_start`` to ``t_end`` inclusive (s).

    Parameters
    ----------
    t_end
        Last output time (s), after ``t_start``; appended where the step misses it.
    dt_out
        Output step (s), positive.
    t_start
        First output time (s).
    """
    # finite, or the grid is an overflow (t_end = inf) or a single NaN time (dt_out = inf)
    if not (np.isfinite(t_start) and np.isfinite(t_end) and t_end > t_start):
        raise ModelError(f"t_end must be finite and exceed the start time {t_start}, "
                         f"got {t_end}", "t_end")
    if not (np.isfinite(dt_out) and dt_out > 0):
        raise ModelError(f"dt_out must be positive and finite, got {dt_out}", "dt_out")
    intervals = float(np.floor((t_end - t_start) / dt_out + 1e-9))  # inf for 1e9 / 1e-300
    if intervals + 1 > MAX_OUTPUT_POINTS:
        raise ModelError(f"{t_end - t_start:g} s at an output step of {dt_out:g} s is "
                         f"{intervals + 1:.3g} output points, more than the limit of "
                         f"{MAX_OUTPUT_POINTS:.0e} ({MAX_OUTPUT_POINTS * 8 * 2 / 1e9:.1g} GB "
                         "for time and one state); give a larger output step", "dt_out")
    grid = t_start + dt_out * np.arange(int(intervals) + 1)
    if t_end - grid[-1] > 1e-9 * max(1.0, abs(t_end)):
        grid = np.append(grid, t_end)
    return grid


def simulate(model: CompiledModel, t_end: float, dt_out: float | None = None, *,
             t_eval: Sequence[float] | None = None,
             parameters: Mapping[str, float] | None = None,
             initial: Mapping[str, float] | np.ndarray | None = None,
             method: str = "cvodes", rtol: float = 1e-6, atol: float = 1e-8,
             events: Sequence[StopEvent] = (), max_steps: int = 100_000,
             max_order: int | None = None,
             progress: Callable[[float], None] | None = None) -> Result:
    """Simulate ``model`` from t = 0 (or ``t_eval[0]``) to ``t_end``.

    Parameters
    ----------
    model
        A compiled model.
    t_end
        Final time (s).
    dt_out
        Output interval (s); default ``t_end / 500``.
    t_eval
        Explicit output times instead of ``dt_out``.
    parameters
        Parameter values overriding the model's defaults (SI).
    initial
        Initial state overrides by state name, or a full state vector.
    method
        One of :data:`METHODS`.
    rtol, atol
        Relative and absolute tolerances.
    events
        Stop events: the run ends where the first one fires.
    max_steps
        Maximum internal steps per integrator call.
    max_order
        Highest BDF/Adams order for CVODES (default 5). BDF beyond order 2 is not
        A-stable: through CasADi's integrator, lightly damped oscillatory systems (rigid
        mechanisms under feedback) run faster with 3. Over native code (models of up to
        20 states) CVODES is driven directly (:mod:`bondlift.numerics.native_cvodes`)
        with its stability limit detection, which lowers the order where it must.
    progress
        Called with the simulated time reached (s) as the run advances.

    Returns
    -------
    Result

    Raises
    ------
    SimulationError
        The solver failed; ``err.partial`` holds the result up to the failure.
    """
    if method not in METHODS:
        raise ModelError(f"unknown solver {method!r} (choose from {', '.join(METHODS)})",
                         "method")
    for name, value in (("rtol", rtol), ("atol", atol)):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            raise ModelError(f"must be a positive finite tolerance, got {value!r}", name)
    if not (isinstance(max_steps, int) and max_steps > 0):
        raise ModelError(f"must be a positive whole number, got {max_steps!r}", "max_steps")
    highest = MAX_ORDERS.get(method)
    if max_order is not None and highest is not None and not (
            isinstance(max_order, int) and not isinstance(max_order, bool)
            and 1 <= max_order <= highest):
        raise ModelError(f"must be a whole number from 1 to {highest} for {method!r} "
                         f"(or None for {highest}), got {max_order!r}", "max_order")
    grid = np.asarray(t_eval, float) if t_eval is not None else \
        output_grid(t_end, dt_out if dt_out is not None else t_end / 500)
    if grid.ndim != 1 or len(grid) < 2 or not np.all(np.isfinite(grid)) \
            or np.any(np.diff(grid) <= 0):
        raise ModelError("output times must be finite and increasing, at least two",
                         "t_eval")
    if np.any(np.diff(grid) < MIN_OUTPUT_SPACING):
        # CVODES (through CasADi, and the native driver alike) takes a point this close
        # to the last as reached, so a finer grid would never leave its start
        raise ModelError(f"output times closer than {MIN_OUTPUT_SPACING:g} s to the one "
                         "before: the solver's resolution (rescale time for faster "
                         "motion)", "t_eval")
    if len(grid) > MAX_OUTPUT_POINTS:
        raise ModelError(f"{len(grid)} output times, more than the limit of "
                         f"{MAX_OUTPUT_POINTS:.0e}", "t_eval")
    p = model.parameter_vector(parameters)
    if isinstance(initial, np.ndarray):
        x0 = np.asarray(initial, float).copy()
        if x0.shape != (len(model.state_names),):
            raise ModelError(f"initial state must have {len(model.state_names)} entries",
                             "initial")
    else:
        x0 = model.initial_state(parameters, initial)
    started = clock.perf_counter()
    run: _CasadiRun | _ScipyRun
    if method in CASADI_METHODS:
        run = _CasadiRun(model, grid, p, x0, method, rtol, atol, events, max_steps, progress,
                         max_order)
    else:
        run = _ScipyRun(model, grid, p, x0, method, rtol, atol, events, progress, max_steps)
    result = run.execute()
    # a failed run too: a pivot that vanishes on the way fails the solver before any check
    growth = _checked_pivots(model, result) if len(result.time) else 0.0
    # the run's own, fresh dictionary: completed here rather than copying the result
    result.statistics.update({"solver": method, "rtol": rtol, "atol": atol,
                              "states": len(x0), "pivot_growth": growth,
                              "wall_time": clock.perf_counter() - started})
    if result.status == "failed":
        error = SimulationError(result.message, f"model {model.name!r}")
        error.partial = result
        raise error
    return result


def _checked_pivots(model: CompiledModel, result: Result) -> float:
    """The largest LU multiplier of the model's implicit solves over the run, at
    :data:`~bondlift.numerics.pivoting.GROWTH_CHECKS` output points spread over it (the
    first and the last included).

    Raises :class:`~bondlift.errors.PivotGrowthError` (the run attached as ``partial``)
    where it exceeds :data:`~bondlift.numerics.pivoting.GROWTH_LIMIT`: the pivot order
    chosen at the initial configuration no longer holds on the way.
    """
    if model.pivots == (None, None):
        return 0.0
    last = len(result.time) - 1
    rows = (np.arange(GROWTH_CHECKS) * last + (GROWTH_CHECKS - 1) // 2) // (GROWTH_CHECKS - 1)
    growths = model.pivot_growth(result.time[rows], result.states[rows], result.parameters)
    growth = float(growths.max())
    beyond = np.nonzero(~(growths <= GROWTH_LIMIT))[0]  # (NaN too)
    if len(beyond):
        first = rows[beyond[0]]
        error = PivotGrowthError(
            f"the pivot order of the implicit solves, chosen at the initial configuration, "
            f"no longer holds by t = {result.time[first]:.6g} s (LU multipliers up to "
            f"{growth:.3g}, limit {GROWTH_LIMIT:g}): the results would lose precision; "
            "compile with pivoting=False (sparse QR; in a netlist, simulate: "
            "{implicit_solve: qr})", f"model {model.name!r}")
        error.partial = result
        raise error
    return growth


class _CasadiRun:
    def __init__(self, model, grid, p, x0, method, rtol, atol, events, max_steps, progress,
                 max_order=None):
        self.model, self.grid, self.p, self.x0 = model, grid, p, x0
        self.max_order = max_order
        self.method, self.rtol, self.atol, self.max_steps = method, rtol, atol, max_steps
        self.events = list(events)
        self.progress = progress
        self.event_function = model.event_function(self.events) if self.events else None
        self.steps = 0
        self.integrators: set[str] = set()  # which CVODES path integrated the segments

    def execute(self) -> Result:
        """Integrate segment by segment (the same segments whether watched or not).

        Segments end every :data:`CHUNK` output intervals and at the switching times of
        ``step()`` inputs, where the solver restarts: it never steps over an input that
        switches, however quiet the start, and needs no cap on its step size.
        """
        # blocks of output times and states, joined at the end
        times, states = [self.grid[:1]], [np.asarray(self.x0, float)[None, :]]
        x = states[0][0]  # the state at the start of the next segment (not always an output)
        for start, stop, segment, stop_is_output in self.segments():
            relative = np.round(segment - start, 12)
            try:
                on_grid, steps = self.integrate(x, start, relative)
            except RuntimeError as exc:
                hit = self.advance_to_failure(times, states, segment, x, stop_is_output)
                if hit is not None:  # the run stops at an event before the failure
                    return self.stopped(times, states, *hit)
                # the last time reached: an output, or this segment's start (a switching
                # time ends a segment without an output; its block is empty)
                last = next((float(block[-1]) for block in reversed(times) if len(block)),
                            start)
                return self.result(times, states, "failed",
                                   _solver_failure(exc, max(last, start)))
            self.steps += steps
            values = on_grid[1:]
            if self.event_function is not None:
                hit = self.first_event(start, x, segment[1:], values)
                if hit is not None:
                    index, name, t_event, x_event = hit
                    # the points before the crossing are inside the segment: outputs
                    times.append(segment[1:index + 1])
                    states.append(values[:index])
                    return self.stopped(times, states, name, t_event, x_event)
            last = len(values) if stop_is_output else len(values) - 1
            times.append(segment[1:last + 1])
            states.append(values[:last])
            x = values[-1]
            if self.progress is not None:
                self.progress(float(stop))
        return self.result(times, states)

    def integrate(self, x: np.ndarray, start: float,
                  relative: np.ndarray) -> tuple[np.ndarray, int]:
        """The states on ``start + relative`` from ``x``, and the steps taken.

        By CVODES over the native code directly where the model has that
        (:mod:`bondlift.numerics.native_cvodes`), else, or where that fails, by CasADi's
        integrator, which raises ``RuntimeError`` with CVODES' message on a failure.
        """
        solver = self.model.grid_solver
        if solver is not None:
            coefficient = ADAMS_CORRECTOR_COEFFICIENT if self.method == "adams" else 0.0
            try:
                states, statistics = solver.solve(
                    x, self.p, start, relative, self.method, self.rtol, self.atol,
                    self.max_steps, self.max_order, coefficient)
                self.integrators.add(NATIVE_INTEGRATOR)
                return states, statistics["steps"]
            except NativeSolverError:
                pass  # CasADi's integrator retries the segment, to fail in its own words
        integrator = self.model.integrator(self.method, relative, self.rtol, self.atol,
                                           self.max_steps, shifted=True,
                                           max_order=self.max_order)
        self.integrators.add(CASADI_INTEGRATOR)
        on_grid, statistics = _states_on_grid(integrator, x, np.append(self.p, start),
                                              len(relative))
        return on_grid, int(statistics.get("nsteps", 0))

    def segments(self) -> list[tuple[float, float, np.ndarray, bool]]:
        """``(start, stop, times, stop_is_output)`` of each integrator call.

        ``times`` includes both ends; the points between them are output times, the
        end is one unless it is a switching time only.
        """
        grid = self.grid
        if self.model.breakpoints.function is None and len(grid) - 1 <= CHUNK:
            return [(float(grid[0]), float(grid[-1]), grid, True)]  # one call, no switch
        boundaries = {float(grid[0]), float(grid[-1])}
        boundaries |= set(grid[CHUNK:-1:CHUNK].tolist())
        switches = self.model.breakpoints(self.p, grid)
        boundaries |= {float(b) for b in switches if grid[0] < b < grid[-1]}
        ordered = np.array(sorted(boundaries))
        first = np.searchsorted(grid, ordered[:-1], side="right")
        last = np.searchsorted(grid, ordered[1:], side="left")
        is_output = last < len(grid)
        is_output[is_output] = grid[last[is_output]] == ordered[1:][is_output]
        return [(float(a), float(b), np.concatenate([[a], grid[i:j], [b]]), bool(out))
                for a, b, i, j, out in zip(ordered[:-1], ordered[1:], first, last, is_output,
                                           strict=True)]

    def result(self, times, states, status="complete", message="", event=None) -> Result:
        time = np.concatenate(times).astype(float)
        return Result(time, np.vstack(states).astype(float).reshape(len(time), -1),
                      self.p, self.model, status, message, event,
                      {"steps": self.steps, "integrator": " + ".join(sorted(self.integrators))})

    def stopped(self, times, states, name, t_event, x_event) -> Result:
        """The result ending at stop event ``name`` (at ``t_event``, state ``x_event``)."""
        times.append(np.array([t_event]))
        states.append(np.asarray(x_event)[None, :])
        return self.result(times, states, "event",
                           f"stop event {name!r} at t = {t_event:.6g} s", name)

    def advance_to_failure(self, times: list, states: list, segment: np.ndarray,
                           x: np.ndarray, stop_is_output: bool):
        """Integrate a failed segment one output interval at a time, keeping what succeeds.

        Returns ``(name, t_event, x_event)`` if a stop event fires before the failure.
        """
        for k, (start, stop) in enumerate(zip(segment[:-1], segment[1:], strict=True)):
            relative = np.round(np.array([0.0, stop - start]), 12)
            integrator = self.model.integrator(self.method, relative, self.rtol, self.atol,
                                               self.max_steps, shifted=True,
                                               max_order=self.max_order)
            try:
                out = integrator(x0=x, p=np.append(self.p, start))
            except RuntimeError:
                return None
            x_next = np.array(out["xf"])[:, -1]
            if self.event_function is not None:
                hit = self.first_event(start, x, np.array([stop]), x_next[None, :])
                if hit is not None:
                    return hit[1:]
            x = x_next
            if k < len(segment) - 2 or stop_is_output:
                times.append(np.array([stop]))
                states.append(x[None, :])
        return None

    def event_values(self, t, x) -> np.ndarray:
        return np.array(self.event_function(t, x, self.p)).ravel()

    def first_event(self, t_prev, x_prev, chunk_times, chunk):
        """The first output interval of ``chunk`` in which an event fires, located inside."""
        times = np.concatenate([[t_prev], chunk_times])
        mapped = _event_maps(self.model, self.events)(len(times))
        values = at_points(mapped, times, self.p, np.vstack([x_prev, chunk]))
        first, which = len(chunk_times), None
        for i, event in enumerate(self.events):
            hits = np.nonzero(_crossings(values[i], event.direction))[0]
            if len(hits) and hits[0] < first:
                first, which = int(hits[0]), i
        if which is None:
            return None
        t_left = chunk_times[first - 1] if first else t_prev
        x_left = chunk[first - 1] if first else x_prev
        t_event, x_event = self.locate(which, t_left, x_left, chunk_times[first])
        return first, self.events[which].name, t_event, x_event

    def locate(self, i, t_left, x_left, t_right):
        """Find the crossing of event ``i`` in (t_left, t_right] by regula falsi (Illinois)."""
        step = self.model.step_integrator(self.method, self.rtol, self.atol, self.max_steps,
                                          self.max_order)

        def state_at(t):
            out = step(x0=x_left, p=np.concatenate([self.p, [t_left, t - t_left]]))
            return np.array(out["xf"]).ravel()

        a, b = t_left, t_right
        ga = self.event_values(a, x_left)[i]
        xb = state_at(b)
        gb = self.event_values(b, xb)[i]
        side = 0
        for _ in range(60):
            if abs(b - a) <= 1e-12 * max(1.0, abs(b)):
                break
            c = b - gb * (b - a) / (gb - ga) if gb != ga else 0.5 * (a + b)
            if not a < c < b:
                c = 0.5 * (a + b)
            xc = state_at(c)
            gc = self.event_values(c, xc)[i]
            if gc == 0:
                return c, xc
            if np.sign(gc) == np.sign(gb):
                b, gb, xb = c, gc, xc
                if side == -1:
                    ga /= 2
                side = -1
            else:
                a, ga = c, gc
                if side == 1:
                    gb /= 2
                side = 1
        return b, xb


def _states_on_grid(integrator: ca.Function, x0: np.ndarray, parameters: np.ndarray,
                    count: int) -> tuple[np.ndarray, dict]:
    """The states at the ``count`` times of a grid integrator, shape (count, states),
    and the solver's statistics of the call.

    Numpy memory is handed to CasADi directly (its function buffers): converting the
    states of thousands of output points through CasADi's own matrices costs more than
    a short run integrates. Raises ``RuntimeError`` where the solver fails.
    """
    initial = np.ascontiguousarray(x0, float)
    parameters = np.ascontiguousarray(parameters, float)
    # CasADi's matrices are column-major: the state at each time is one contiguous row
    states = np.empty((count, initial.size))
    buffer, evaluate = function_buffer(integrator)
    buffer.set_arg(0, initial.data)
    buffer.set_arg(2, parameters.data)
    buffer.set_res(0, states.data)
    evaluate()
    if buffer.ret() != 0:
        integrator(x0=initial, p=parameters)  # raises the solver's own message
        raise RuntimeError("the integrator failed")
    return states, buffer.stats()


_EVENT_MAPS: weakref.WeakKeyDictionary[CompiledModel, dict[tuple, PointMaps]] = \
    weakref.WeakKeyDictionary()


def _event_maps(model: CompiledModel, events: Sequence[StopEvent]) -> PointMaps:
    """The stop events' function of ``model`` over any number of points, kept per model."""
    maps = _EVENT_MAPS.setdefault(model, {})
    key = tuple(events)
    if key not in maps:
        maps[key] = PointMaps(model.event_function(events))
    return maps[key]


def _crossings(values: np.ndarray, direction: int) -> np.ndarray:
    """Per interval of ``values``: does it cross zero in ``direction`` (+1, -1, 0 both)?"""
    previous, current = values[:-1], values[1:]
    rising = (previous < 0) & (current >= 0)
    falling = (previous > 0) & (current <= 0)
    if direction > 0:
        return rising
    return falling if direction < 0 else rising | falling


_SUNDIALS_REASONS = {
    "CV_TOO_MUCH_WORK": "too many internal steps (raise max_steps, or the solution escapes)",
    "CV_CONV_FAILURE": "Newton iterations did not converge",
    "CV_ERR_FAILURE": "the error test failed repeatedly at the smallest step",
    "CV_RHSFUNC_FAIL": "the right-hand side could not be evaluated (infinite or NaN)",
    "CV_TOO_CLOSE": "the output interval is too short",
}


def _solver_failure(exc: Exception, t_reached: float) -> str:
    text = str(exc)
    reason = next((plain for code, plain in _SUNDIALS_REASONS.items() if code in text),
                  text.strip().splitlines()[-1][:160] if text.strip() else "unknown error")
    return (f"the solver failed after t = {t_reached:.6g} s: {reason}; the model may be "
            "singular there, or too stiff for the tolerances")


RHS_EVALUATIONS_PER_STEP = 12  # DOP853 uses 12 a step, the others fewer


class _TooMuchWorkError(Exception):
    def __init__(self, time: float) -> None:
        super().__init__(f"too much work at t = {time}")
        self.time = float(time)


class _ScipyRun:
    def __init__(self, model, grid, p, x0, method, rtol, atol, events, progress,
                 max_steps=100_000):
        self.model, self.grid, self.p, self.x0 = model, grid, p, x0
        self.method, self.rtol, self.atol = method, rtol, atol
        self.events = list(events)
        self.progress = progress
        # scipy has no step limit: bound the right-hand side evaluations instead (an
        # explicit method on a stiff model otherwise runs without end)
        self.max_evaluations = RHS_EVALUATIONS_PER_STEP * max_steps

    def execute(self) -> Result:
        from scipy.integrate import solve_ivp

        rhs, jacobian, p = self.model.rhs, self.model.jacobian, self.p

        evaluations = 0

        def fun(t, x):
            nonlocal evaluations
            evaluations += 1
            if evaluations > self.max_evaluations:
                raise _TooMuchWorkError(t)
            return np.array(rhs(t, x, p)).ravel()

        def jac(t, x):
            return np.array(jacobian(t, x, p))

        scipy_events = []
        if self.events:
            g = self.model.event_function(self.events)
            for i, event in enumerate(self.events):
                def crossing(t, x, i=i):
                    return float(g(t, x, p)[i])
                # solve_ivp reads these attributes of an event function
                crossing.terminal = True  # type: ignore[attr-defined]
                crossing.direction = event.direction  # type: ignore[attr-defined]
                scipy_events.append(crossing)
        options = {"jac": jac} if self.method in ("Radau", "BDF", "LSODA") else {}
        try:
            solution = solve_ivp(fun, (self.grid[0], self.grid[-1]), self.x0,
                                 method=self.method, t_eval=self.grid, rtol=self.rtol,
                                 atol=self.atol, max_step=float(np.max(np.diff(self.grid))),
                                 events=scipy_events or None, **options)
        except _TooMuchWorkError as stop:
            message = (f"the solver failed after t = {stop.time:.6g} s: more than "
                       f"{self.max_evaluations} right-hand side evaluations (max_steps "
                       f"{self.max_evaluations // RHS_EVALUATIONS_PER_STEP}); the model is "
                       f"probably too stiff for {self.method}: use cvodes, Radau or BDF")
            empty = np.zeros((0, len(self.x0)))
            return Result(self.grid[:0], empty, p, self.model, "failed", message, None,
                          {"rhs_evaluations": evaluations})
        times, states = solution.t, solution.y.T
        stats = {"steps": int(solution.nfev), "rhs_evaluations": int(solution.nfev)}
        if solution.status == 1:
            fired = next(i for i, te in enumerate(solution.t_events) if len(te))
            t_event = float(solution.t_events[fired][0])
            times = np.append(times, t_event)
            states = np.vstack([states, solution.y_events[fired][0]])
            name = self.events[fired].name
            return Result(times, states, p, self.model, "event",
                          f"stop event {name!r} at t = {t_event:.6g} s", name, stats)
        if solution.status < 0:
            return Result(times, states, p, self.model, "failed",
                          f"the solver failed: {solution.message}", None, stats)
        if self.progress is not None:  # scipy runs in one call: progress at its end
            self.progress(float(times[-1]))
        return Result(times, states, p, self.model, "complete", "", None, stats)
