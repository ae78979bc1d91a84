"""The continuous solution between output points: extremes, integrals and crossings.

A number a user acts on (a peak torque, an RMS current, the time a platform settles, a
speed warning) is a property of the motion, not of the output grid: a 10 ms grid can
step right over a 4 ms current spike. :func:`dense_solution` therefore builds, for a
few monitored quantities, a piecewise interpolant of the solution whose error is
controlled, and every extreme, integral and crossing is taken from it.

Method
------
At every node the quantity ``y``, its rate ``y'`` and its second rate ``y''`` are
evaluated exactly from the compiled model (``y' = g_t + g_x F(t, x)``; see
:meth:`~bondlift.numerics.compiled.CompiledModel.monitor_function`), so each interval
carries a quintic Hermite interpolant. The midpoint of the cubic Hermite interpolant
(from ``y`` and ``y'`` only) minus the quintic's estimates the cubic's error; where it
exceeds ``rtol`` times the quantity's magnitude, the interval is split and the check
repeats on the pieces: at the output point in its middle while it spans several; between
two neighbouring output points, in quarters, whose states are integrated from the
interval's left end by the model's own integrator (CVODES, at the run's tolerances). That
integration keeps the states at 16 to 256 equally spaced points (as many as the error
asks for; its outputs between the solver's steps are interpolated, nearly free), so the
deeper levels take their quarter points from them instead of integrating again. The quintic,
more accurate than the estimate, then gives values anywhere: extremes from 32
sub-samples per interval refined by a parabola, integrals by 5-point Gauss-Legendre
(exact for the quintic). Switching times of the inputs (``step()`` of time, profile
corners) are nodes, with one-sided rates on each side.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import casadi as ca
import numpy as np

from bondlift.errors import ModelError, SimulationError
from bondlift.numerics.compiled import CompiledModel
from bondlift.numerics.evaluation import at_points, over_points
from bondlift.numerics.native_cvodes import NativeSolverError

MAX_LEVELS = 24  # interval halvings at most (a 10 ms output step down to 0.6 ns)
MAX_NODES = 100_000  # nodes at most, whatever the tolerance asks
SUBSAMPLES = 32  # samples of the interpolant per interval, for extremes
QUARTERS = (0.25, 0.5, 0.75)  # where an interval between output points is split
MAX_RUN = 64  # neighbouring intervals integrated in one call at the most
FINE_QUARTERINGS = 4  # an integrated interval keeps its states at 4^2 to 4^4 points
STRIDE = 4  # the first nodes: every STRIDE-th output point (the others join where needed)

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(5)


def _quintic(s: np.ndarray) -> tuple[np.ndarray, ...]:
    """Quintic Hermite basis at ``s`` in [0, 1]: for y0, h y0', h^2 y0'', h^2 y1'', h y1',
    y1."""
    s2, s3 = s * s, s * s * s
    s4, s5 = s3 * s, s3 * s2
    return (1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5,
            0.5 * (s2 - 3 * s3 + 3 * s4 - s5), 0.5 * (s3 - 2 * s4 + s5),
            -4 * s3 + 7 * s4 - 3 * s5, 10 * s3 - 15 * s4 + 6 * s5)


_FINE = np.linspace(0.0, 1.0, 2001)
_BASIS = _quintic(_FINE)
# the largest weights of the rate and curvature terms of the basis, with a margin
_SUP_RATE = 1.01 * float(max(np.abs(_BASIS[1]).max(), np.abs(_BASIS[4]).max()))
_SUP_CURVATURE = 1.01 * float(max(np.abs(_BASIS[2]).max(), np.abs(_BASIS[3]).max()))


@dataclass(frozen=True)
class Extreme:
    """An extreme of a quantity over a run.

    Attributes
    ----------
    value
        The extreme value (the quantity's unit).
    time
        When it occurs (s).
    """

    value: float
    time: float


@dataclass(frozen=True, eq=False)
class DenseSolution:
    """Monitored quantities of a run as error-controlled quintic Hermite pieces.

    Attributes
    ----------
    names
        The monitored quantities.
    time
        Nodes (s), shape (N,): the output times, the inputs' switching times and the
        midpoints added where the output grid did not resolve the motion.
    values, rates, curvatures
        ``y``, ``y'`` and ``y''`` at the nodes, shape (N, len(names)), the rates as
        seen from the right of each node.
    left_rates, left_curvatures
        The same seen from the left (they differ only at switching times).
    rtol
        The relative tolerance the pieces were refined to.
    states
        The model's state at the nodes, shape (N, number of states): any other output
        can be evaluated there.
    """

    names: tuple[str, ...]
    time: np.ndarray
    values: np.ndarray
    rates: np.ndarray
    curvatures: np.ndarray
    left_rates: np.ndarray
    left_curvatures: np.ndarray
    rtol: float
    states: np.ndarray

    def _column(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise ModelError(f"not monitored (monitored: {', '.join(self.names)})",
                             f"quantity {name!r}") from None

    def _pieces(self, name: str, s: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """The interpolant at fractions ``s`` of the intervals ``rows`` (default every
        one): shape (len(rows), len(s))."""
        k = self._column(name)
        start = np.arange(len(self.time) - 1) if rows is None else rows
        h = (self.time[start + 1] - self.time[start])[:, None]
        y, d, c = self.values[:, k], self.rates[:, k], self.curvatures[:, k]
        d_left, c_left = self.left_rates[:, k], self.left_curvatures[:, k]
        basis = _quintic(np.asarray(s, float)[None, :])
        return (y[start, None] * basis[0] + h * d[start, None] * basis[1]
                + h * h * c[start, None] * basis[2] + h * h * c_left[start + 1, None] * basis[3]
                + h * d_left[start + 1, None] * basis[4] + y[start + 1, None] * basis[5])

    def _bound(self, name: str, sign: float) -> np.ndarray:
        """Per interval, an upper bound of ``sign * y`` inside it (the triangle inequality
        on the Hermite basis, whose value weights are in [0, 1] and sum to 1)."""
        k = self._column(name)
        h = np.diff(self.time)
        y = sign * self.values[:, k]
        return (np.maximum(y[:-1], y[1:])
                + h * (np.abs(self.rates[:-1, k]) + np.abs(self.left_rates[1:, k])) * _SUP_RATE
                + h * h * (np.abs(self.curvatures[:-1, k])
                           + np.abs(self.left_curvatures[1:, k])) * _SUP_CURVATURE)

    def at(self, name: str, times: Sequence[float] | np.ndarray) -> np.ndarray:
        """The quantity at ``times`` (s) inside the run, from the interpolant."""
        times = np.asarray(times, float)
        index = np.clip(np.searchsorted(self.time, times, side="right") - 1, 0,
                        len(self.time) - 2)
        h = self.time[index + 1] - self.time[index]
        s = (times - self.time[index]) / h
        k = self._column(name)
        basis = _quintic(s)
        y, d, c = self.values[:, k], self.rates[:, k], self.curvatures[:, k]
        return (y[index] * basis[0] + h * d[index] * basis[1] + h * h * c[index] * basis[2]
                + h * h * self.left_curvatures[index + 1, k] * basis[3]
                + h * self.left_rates[index + 1, k] * basis[4] + y[index + 1] * basis[5])

    @functools.cached_property
    def _extremes(self) -> dict[float, list[Extreme | None]]:
        """The maximum (``1.0``) and the minimum (``-1.0``) of every quantity, found
        together: the same arithmetic as :meth:`_extreme`, one pass over the pieces;
        ``None`` for a quantity without a candidate interval (NaN values)."""
        s = np.linspace(0.0, 1.0, SUBSAMPLES + 1)
        basis = _quintic(s[None, :])
        h = np.diff(self.time)
        y, d, c = self.values, self.rates, self.curvatures
        d_left, c_left = self.left_rates, self.left_curvatures
        rate = h[:, None] * (np.abs(d[:-1]) + np.abs(d_left[1:])) * _SUP_RATE
        curvature = (h * h)[:, None] * (np.abs(c[:-1]) + np.abs(c_left[1:])) * _SUP_CURVATURE
        found: dict[float, list[Extreme | None]] = {}
        for sign in (1.0, -1.0):
            signed = sign * y
            bound = np.maximum(signed[:-1], signed[1:]) + rate + curvature
            best_node = np.max(signed, axis=0)
            rows, columns = np.nonzero(bound >= best_node[None, :])
            order = np.argsort(columns, kind="stable")  # by quantity, rows ascending
            rows, columns = rows[order], columns[order]
            width = h[rows, None]
            samples = sign * (y[rows, columns, None] * basis[0]
                              + width * d[rows, columns, None] * basis[1]
                              + width * width * c[rows, columns, None] * basis[2]
                              + width * width * c_left[rows + 1, columns, None] * basis[3]
                              + width * d_left[rows + 1, columns, None] * basis[4]
                              + y[rows + 1, columns, None] * basis[5])
            starts = np.searchsorted(columns, np.arange(len(self.names) + 1))
            chosen: list[tuple[int, int, float, float]] = []
            for k in range(len(self.names)):
                group = samples[starts[k]:starts[k + 1]]
                if not len(group):
                    chosen.append((k, -1, 0.0, 0.0))
                    continue
                candidate, col = np.unravel_index(int(np.argmax(group)), group.shape)
                row = int(rows[starts[k] + candidate])
                fraction = s[col]
                if 0 < col < SUBSAMPLES:  # a parabola through the best sample and neighbours
                    left, mid, right = group[candidate, col - 1], group[candidate, col], \
                        group[candidate, col + 1]
                    bend = left - 2 * mid + right
                    if bend < 0:
                        fraction += 0.5 * (left - right) / bend / SUBSAMPLES
                time = float(self.time[row] + fraction * (self.time[row + 1] - self.time[row]))
                chosen.append((k, row, time, float(group[candidate, col])))
            valid = [entry for entry in chosen if entry[1] >= 0]
            at = self._interpolate(np.array([e[2] for e in valid]),
                                   np.array([e[0] for e in valid], dtype=int))
            values = iter(at)
            found[sign] = [Extreme(float(sign * max(sign * next(values), best)), time)
                           if row >= 0 else None for _, row, time, best in chosen]
        return found

    def _interpolate(self, times: np.ndarray, columns: np.ndarray) -> np.ndarray:
        """The interpolant of quantity ``columns[i]`` at ``times[i]`` (s)."""
        index = np.clip(np.searchsorted(self.time, times, side="right") - 1, 0,
                        len(self.time) - 2)
        h = self.time[index + 1] - self.time[index]
        s = (times - self.time[index]) / h
        basis = _quintic(s)
        k = columns
        y, d, c = self.values, self.rates, self.curvatures
        return (y[index, k] * basis[0] + h * d[index, k] * basis[1]
                + h * h * c[index, k] * basis[2]
                + h * h * self.left_curvatures[index + 1, k] * basis[3]
                + h * self.left_rates[index + 1, k] * basis[4] + y[index + 1, k] * basis[5])

    def _extreme(self, name: str, sign: float) -> Extreme:
        found = self._extremes[sign][self._column(name)]
        if found is not None:
            return found
        s = np.linspace(0.0, 1.0, SUBSAMPLES + 1)
        # only the intervals that can hold the extreme are sampled inside
        best_node = float(np.max(sign * self.values[:, self._column(name)]))
        rows = np.nonzero(self._bound(name, sign) >= best_node)[0]
        samples = sign * self._pieces(name, s, rows)
        candidate, col = np.unravel_index(int(np.argmax(samples)), samples.shape)
        row = int(rows[candidate])
        samples = samples[candidate][None, :]
        h = self.time[row + 1] - self.time[row]
        fraction = s[col]
        if 0 < col < SUBSAMPLES:  # a parabola through the best sample and its neighbours
            left, mid, right = samples[0, col - 1], samples[0, col], samples[0, col + 1]
            bend = left - 2 * mid + right
            if bend < 0:
                fraction += 0.5 * (left - right) / bend / SUBSAMPLES
        time = float(self.time[row] + fraction * h)
        value = float(sign * max(sign * self.at(name, [time])[0], samples[0, col]))
        return Extreme(value, time)

    def maximum(self, name: str) -> Extreme:
        """The largest value over the run, and when."""
        return self._extreme(name, 1.0)

    def minimum(self, name: str) -> Extreme:
        """The smallest value over the run, and when."""
        return self._extreme(name, -1.0)

    def peak(self, name: str) -> Extreme:
        """The largest magnitude ``|y|`` over the run (returned as the magnitude), and when."""
        high, low = self.maximum(name), self.minimum(name)
        return high if abs(high.value) >= abs(low.value) else Extreme(abs(low.value), low.time)

    def integral(self, name: str, power: int = 1) -> float:
        """``int y^power dt`` over the run (5-point Gauss-Legendre on each piece)."""
        pieces = self._pieces(name, 0.5 * (_GAUSS_NODES + 1.0))
        h = np.diff(self.time)
        return float(np.sum(0.5 * h * ((pieces**power) @ _GAUSS_WEIGHTS)))

    def rms(self, name: str) -> float:
        """Root mean square over the run, ``sqrt(int y^2 dt / T)``."""
        span = float(self.time[-1] - self.time[0])
        return float(np.sqrt(max(self.integral(name, 2), 0.0) / span))

    def spans(self, name: str, above: float) -> list[tuple[float, float]]:
        """The time spans (s) where ``y > above``, ends located inside the pieces."""
        s = np.linspace(0.0, 1.0, SUBSAMPLES + 1)
        # intervals that may cross ``above`` are sampled inside; the others by their start
        mixed = (self._bound(name, 1.0) > above) & (-self._bound(name, -1.0) <= above)
        rows = np.nonzero(mixed)[0]
        k = self._column(name)
        count = len(self.time) - 1
        times = [self.time[:-1, None]]
        values = [self.values[:-1, k, None]]
        if len(rows):
            h = (self.time[rows + 1] - self.time[rows])[:, None]
            inner = np.full((count, SUBSAMPLES - 1), np.nan)
            inner_times = np.full((count, SUBSAMPLES - 1), np.nan)
            inner[rows] = self._pieces(name, s[1:-1], rows)
            inner_times[rows] = self.time[rows, None] + h * s[None, 1:-1]
            times.append(inner_times)
            values.append(inner)
        flat_times = np.append(np.hstack(times).ravel(), self.time[-1])
        flat_values = np.append(np.hstack(values).ravel(), self.values[-1, k]) - above
        keep = ~np.isnan(flat_values)
        flat_times, flat_values = flat_times[keep], flat_values[keep]
        inside = flat_values > 0
        spans, start = [], flat_times[0] if inside[0] else None
        for i in np.nonzero(inside[1:] != inside[:-1])[0]:
            a, b = flat_values[i], flat_values[i + 1]
            crossing = float(flat_times[i] + (flat_times[i + 1] - flat_times[i]) * a / (a - b))
            if inside[i + 1]:
                start = crossing
            else:
                assert start is not None  # a span ends only after it began
                spans.append((float(start), crossing))
                start = None
        if start is not None:
            spans.append((float(start), float(flat_times[-1])))
        return spans

    def last_outside(self, name: str, low: float, high: float) -> float | None:
        """The last time (s) the quantity is outside ``[low, high]``: 0.0 if never,
        ``None`` if it is outside at the end."""
        exits = self.spans(name, high) + self.spans_below(name, low)
        if not exits:
            return 0.0
        end = max(b for _, b in exits)
        return None if end >= float(self.time[-1]) else end

    def spans_below(self, name: str, below: float) -> list[tuple[float, float]]:
        """The time spans (s) where ``y < below``."""
        mirrored = replace(self, values=-self.values, rates=-self.rates,
                           curvatures=-self.curvatures, left_rates=-self.left_rates,
                           left_curvatures=-self.left_curvatures)
        return mirrored.spans(name, -below)


def states_after(model: CompiledModel, x0: np.ndarray, parameters: np.ndarray, t0: float,
                 h: float, fractions: tuple[float, ...], rtol: float,
                 atol: float) -> np.ndarray:
    """The states at ``fractions`` of ``h`` from ``x0`` at ``t0``: shape (fractions, states).

    By CVODES over the native code directly where the model has that
    (:mod:`bondlift.numerics.native_cvodes`; a tenth of the cost through CasADi for
    these short integrations), else, or where that fails, by CasADi's integrator over a
    duration (which raises ``RuntimeError`` with the solver's message).

    Parameters
    ----------
    model
        The compiled model.
    x0, parameters
        The state at ``t0`` and the parameter vector.
    t0, h
        The start and the duration (s).
    fractions
        Increasing fractions of ``h`` in (0, 1].
    rtol, atol
        CVODES tolerances.
    """
    solver = model.grid_solver
    if solver is not None:
        offsets = h * np.concatenate([[0.0], fractions])
        try:
            states, _ = solver.solve(x0, parameters, t0, offsets, "cvodes", rtol, atol,
                                     100_000, None)
            return states[1:]
        except NativeSolverError:
            pass  # CasADi's integrator retries, to fail in its own words
    integrate = model.step_integrator("cvodes", rtol, atol, 100_000, fractions=fractions)
    result = integrate(x0=x0, p=np.concatenate([parameters, [t0, h]]))
    return np.array(result["xf"]).T


@functools.lru_cache(maxsize=128)
def _mapped(function: ca.Function, count: int) -> ca.Function:
    """``function`` mapped over ``count`` points, cached: building a CasADi map costs about
    as much as evaluating a thousand points."""
    return over_points(function, count)


@functools.lru_cache(maxsize=256)
def _fractions(parts: int, count: int) -> tuple[float, ...]:
    """The inner points of ``count`` neighbouring intervals cut in ``parts`` each, as
    fractions of the whole, those between two intervals included (the integrator's
    output times)."""
    return tuple((k + 1) / (parts * count) for k in range(parts * count - 1))


def _padded(count: int) -> int:
    """The mapped size used for ``count`` points: exact from 256 on (the output grid, the
    same run after run), else the next power of two (the refinements' few points)."""
    return count if count >= 256 else 1 << max(0, (count - 1).bit_length())


def dense_solution(model: CompiledModel, time: np.ndarray, states: np.ndarray,
                   parameters: np.ndarray, quantities: Mapping[str, str], *,
                   rtol: float = 1e-4, solver_rtol: float = 1e-6, solver_atol: float = 1e-8,
                   floors: Mapping[str, float] | None = None) -> DenseSolution:
    """The monitored ``quantities`` of a run between its output points, error-controlled.

    Parameters
    ----------
    model
        The compiled model the run was made with.
    time, states, parameters
        The run: output times (s), states at them (N, number of states) and the
        parameter vector.
    quantities
        Name to expression text in the model's names (outputs, signals, states,
        parameters, ``t``), e.g. ``{"power": "motor_voltage*motor_current"}``.
    rtol
        Interpolation tolerance relative to each quantity's largest magnitude.
    solver_rtol, solver_atol
        The integrator's tolerances for the added midpoints (those of the run).
    floors
        Per quantity, a magnitude below which it counts as zero (its unit): the
        tolerance is ``rtol * max(largest magnitude, floor)``.

    Returns
    -------
    DenseSolution
    """
    time = np.asarray(time, float)
    states = np.asarray(states, float).reshape(len(time), -1)
    if len(time) < 2:
        raise ModelError("a dense solution needs a run of two output points or more", "run")
    named = tuple(quantities.items())
    names = tuple(quantities)
    monitor = model.monitor_function(named)
    count = len(named)

    def evaluate(times: np.ndarray, x: np.ndarray) -> np.ndarray:
        n, size = len(times), _padded(len(times))
        if size - n > 8:  # in power-of-two pieces rather than padding (a point: ~10 us)
            head = 1 << (n.bit_length() - 1)
            return np.concatenate([evaluate(times[:head], x[:head]),
                                   evaluate(times[head:], x[head:])])
        if size > n:  # repeat the last point up to the mapped size
            times = np.concatenate([times, np.repeat(times[-1:], size - n)])
            x = np.vstack([x, np.repeat(x[-1:], size - n, axis=0)])
        values = at_points(_mapped(monitor, size), times, parameters, x)[:, :n]
        return values.T.reshape(n, 3, count)

    def advance(t0: np.ndarray, x0: np.ndarray, h: np.ndarray,
                fractions: tuple[float, ...] = QUARTERS) -> np.ndarray:
        """States at ``fractions`` of ``h`` from ``(t0, x0)``: shape (n, fractions, states)."""
        out = np.empty((len(t0), len(fractions), x0.shape[1]))
        for i in range(len(t0)):
            try:
                out[i] = states_after(model, x0[i], parameters, float(t0[i]), float(h[i]),
                                      fractions, solver_rtol, solver_atol)
            except RuntimeError as exc:
                raise SimulationError(
                    f"the solver failed between output points at t = {t0[i]:.6g} s while "
                    f"resolving the motion there: {str(exc).strip().splitlines()[-1][:160]}",
                    f"model {model.name!r}") from None
        return out

    def subdivided(time: np.ndarray, states: np.ndarray, between: np.ndarray,
                   widths: np.ndarray, parts: int) -> np.ndarray:
        """The states at the ``parts - 1`` equally spaced inner points of the intervals
        ``between`` (shape (n, parts - 1, states)): a run of neighbouring intervals of one
        width is integrated in one call from its left end (no solver restart at each
        interval, a tenfold saving in a start-up transient); a lone interval in one call
        of its own."""
        out = np.empty((len(between), parts - 1, states.shape[1]))
        start = 0
        while start < len(between):
            stop = start + 1
            while stop < len(between) and between[stop] == between[stop - 1] + 1 and \
                    abs(widths[stop] - widths[start]) <= 1e-9 * widths[start] and \
                    stop - start < MAX_RUN:
                stop += 1
            count = stop - start
            if count == 1:
                out[start] = advance(time[between[start:stop]], states[between[start:stop]],
                                     widths[start:stop],
                                     _fractions(parts, 1))[0]
            else:
                fractions = _fractions(parts, count)
                run = advance(time[between[start:start + 1]], states[between[start:start + 1]],
                              np.array([widths[start] * count]), fractions)[0]
                # every parts-th row is a (known) node between two intervals: skipped
                padded = np.vstack([run, run[-1:]]).reshape(count, parts, -1)
                out[start:stop] = padded[:, :parts - 1]
            start = stop
        return out

    # the nodes start at every STRIDE-th output point; a split interval takes the output
    # point at its middle while it spans several (its state is known), and integrates its
    # midpoint once it lies between two neighbouring output points
    grid, grid_states = time, states
    fine_known = np.zeros(len(grid), bool)  # known states integrated between output points
    index = np.unique(np.append(np.arange(0, len(grid), STRIDE), len(grid) - 1))
    time, states = grid[index], grid_states[index]
    # switching times of the inputs become nodes, reached from the output point before
    switches = model.breakpoints(parameters, grid)
    switches = switches[(switches > grid[0]) & (switches < grid[-1])]
    switches = switches[~np.isin(switches, grid)]
    if len(switches):
        before = np.searchsorted(grid, switches) - 1
        added = advance(grid[before], grid_states[before], switches - grid[before],
                        (1.0,))[:, 0]
        order = np.argsort(np.concatenate([time, switches]), kind="stable")
        time = np.concatenate([time, switches])[order]
        states = np.vstack([states, added])[order]
        index = np.concatenate([index, np.full(len(switches), -1)])[order]
    nodes = evaluate(time, states)
    left = nodes[:, 1:].copy()
    if len(switches):
        at_switch = np.isin(time, switches)
        shift = 1e-9 * np.maximum(1.0, np.abs(time[at_switch]))
        left[at_switch] = evaluate(time[at_switch] - shift, states[at_switch])[:, 1:]
    floor = np.array([(floors or {}).get(name, 0.0) for name in names]) + 1e-300
    minimum_width = 1e-12 * max(1.0, float(np.max(np.abs(time))))
    # an accepted interval stays accepted (its nodes stay, the scale only grows): only
    # the intervals made by the last split are checked again
    unchecked = np.ones(len(time) - 1, bool)
    for _ in range(MAX_LEVELS):
        rows = np.nonzero(unchecked)[0]
        h = (time[rows + 1] - time[rows])[:, None]
        y, d, c = nodes[:, 0], nodes[:, 1], nodes[:, 2]
        d_left, c_left = left[:, 0], left[:, 1]
        mean = 0.5 * (y[rows] + y[rows + 1])
        slope = d[rows] - d_left[rows + 1]
        cubic = mean + h * slope / 8
        quintic = mean + 5 * h * slope / 32 + h * h * (c[rows] + c_left[rows + 1]) / 64
        scale = np.maximum(np.max(np.abs(y), axis=0), floor)
        error = np.abs(cubic - quintic)
        coarse = np.any(error > rtol * scale, axis=1) & (h[:, 0] > minimum_width)
        flagged = rows[coarse]
        if not len(flagged) or len(time) + len(flagged) > MAX_NODES:
            break
        first, last = index[flagged], index[flagged + 1]
        fine = (first >= 0) & (last == first + 1)
        if np.any(fine):
            # between two neighbouring known states: integrated through once and its
            # states at equally spaced points kept (the solver's steps are those of the
            # motion; its outputs between them interpolated, nearly free), so that the
            # deeper levels take their quarter points from them instead of integrating
            # again from the left end at every level
            ends = flagged[fine]
            # the cubic's error falls 16-fold a halving: two halvings more than its error
            # asks for, a power of four (quartered down to neighbours again) from 16 up
            # to 256 points; one count for a run of neighbours
            excess = np.nan_to_num(np.max(error[coarse][fine] / (rtol * scale), axis=1),
                                   nan=1.0, posinf=1e300)
            halvings = np.ceil(np.log(np.maximum(excess, 1.0)) / np.log(16.0)) + 2
            parts = 4 ** np.clip(np.ceil(halvings / 2), 2, FINE_QUARTERINGS).astype(int)
            spans = time[ends + 1] - time[ends]
            starts = np.nonzero(np.concatenate([[True], (np.diff(ends) != 1) | (
                np.abs(np.diff(spans)) > 1e-9 * spans[:-1])]))[0]
            parts = np.repeat(np.maximum.reduceat(parts, starts),
                              np.diff(np.append(starts, len(ends))))
            fine_times, fine_states = [grid], [grid_states]
            for pieces in np.unique(parts):
                chosen = ends[parts == pieces]
                widths = time[chosen + 1] - time[chosen]
                fine_times.append((time[chosen, None]
                                   + widths[:, None] * (np.arange(1, pieces) / pieces)).ravel())
                fine_states.append(subdivided(time, states, chosen, widths, int(pieces))
                                   .reshape(-1, states.shape[1]))
            flags = [fine_known, np.ones(len(np.concatenate(fine_times[1:])), bool)]
            order = np.argsort(np.concatenate(fine_times), kind="stable")
            grid = np.concatenate(fine_times)[order]
            grid_states = np.vstack(fine_states)[order]
            fine_known = np.concatenate(flags)[order]
            known = index >= 0
            index[known] = np.searchsorted(grid, time[known])
            first, last = index[flagged], index[flagged + 1]
        on_grid = (first >= 0) & (last > first + 1)
        finely = on_grid & fine_known[np.where(on_grid, first + 1, 0)] \
            & ((last - first) % 4 == 0)
        halved, quartered = on_grid & ~finely, finely
        integrated = ~on_grid
        # an interval spanning output points is halved at the middle one; one inside an
        # integrated stretch is quartered at its known points; one with an end that is
        # neither (a switching time) is quartered by one integration from its left end
        known_index = np.concatenate([
            (first[halved] + last[halved]) // 2,
            (first[quartered, None] + (last[quartered, None] - first[quartered, None])
             * np.arange(1, 4) // 4).ravel()])
        between = flagged[integrated]
        quarters = np.asarray(QUARTERS)
        widths = time[between + 1] - time[between]
        added_times = np.concatenate([grid[known_index],
                                      (time[between, None] + widths[:, None] * quarters).ravel()])
        added_states = np.vstack([grid_states[known_index],
                                  subdivided(time, states, between, widths,
                                             len(QUARTERS) + 1).reshape(-1, states.shape[1])])
        position = np.concatenate([flagged[halved] + 1, np.repeat(flagged[quartered] + 1, 3),
                                   np.repeat(between + 1, len(quarters))])
        order = np.argsort(position, kind="stable")
        position, added_times, added_states = position[order], added_times[order], \
            added_states[order]
        added_index = np.concatenate([known_index,
                                      np.full(len(between) * len(quarters), -1)])[order]
        added = evaluate(added_times, added_states)
        time = np.insert(time, position, added_times)
        states = np.insert(states, position, added_states, axis=0)
        index = np.insert(index, position, added_index)
        nodes = np.insert(nodes, position, added, axis=0)
        left = np.insert(left, position, added[:, 1:], axis=0)
        unchecked = np.zeros(len(unchecked), bool)
        unchecked[flagged] = True
        unchecked = np.insert(unchecked, position, True)
    return DenseSolution(names, time, nodes[:, 0].copy(), nodes[:, 1].copy(),
                         nodes[:, 2].copy(), left[:, 0].copy(), left[:, 1].copy(), rtol, states)


def states_at(model: CompiledModel, solution: DenseSolution, times: np.ndarray,
              parameters: np.ndarray, *, solver_rtol: float = 1e-6,
              solver_atol: float = 1e-8) -> tuple[np.ndarray, np.ndarray]:
    """The solution's nodes with ``times`` added: ``(times, states)``, sorted.

    The state at an added time is integrated from the node before it (CVODES at the
    given tolerances), so any output can be evaluated exactly there, e.g. at the times
    of the monitored quantities' extremes.

    Parameters
    ----------
    model
        The compiled model the solution is of.
    solution
        The resolved solution: its nodes and states.
    times
        Times (s) to add; those outside the solution's span or at a node are ignored.
    parameters
        Parameter vector (SI) of the run.
    solver_rtol, solver_atol
        CVODES tolerances of the integration from the node before each added time.
    """
    extra = np.unique(np.asarray(times, float))
    extra = extra[(extra > solution.time[0]) & (extra < solution.time[-1])
                  & ~np.isin(extra, solution.time)]
    if not len(extra):
        return solution.time, solution.states
    before = np.searchsorted(solution.time, extra) - 1
    added = np.empty((len(extra), solution.states.shape[1]))
    for i, (k, t) in enumerate(zip(before, extra, strict=True)):
        start = float(solution.time[k])
        added[i] = states_after(model, solution.states[k], parameters, start, t - start,
                                (1.0,), solver_rtol, solver_atol)[0]
    order = np.argsort(np.concatenate([solution.time, extra]), kind="stable")
    return (np.concatenate([solution.time, extra])[order],
            np.vstack([solution.states, added])[order])
