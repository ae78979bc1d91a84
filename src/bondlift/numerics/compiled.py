"""Compile an equation system once; simulate it for any parameter set.

:func:`compile_system` turns an :class:`~bondlift.core.equations.EquationSystem`
into a :class:`CompiledModel`: CasADi functions for the right-hand side, its
exact Jacobian, the initial state and every output, with the parameters as a
run-time argument. Nothing is derived again when parameters change.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import casadi as ca
import numpy as np
import sympy as sp

from bondlift.core.equations import EquationSystem
from bondlift.core.expressions import TIME, parse_expression, symbol
from bondlift.core.graph import check_bound
from bondlift.errors import ModelError
from bondlift.numerics.codegen import CasadiTranslator


@dataclass(frozen=True)
class StopEvent:
    """Stop the simulation when ``expression`` crosses zero.

    Parameters
    ----------
    name
        Name reported in the result.
    expression
        Expression text in the model's names (states, outputs, parameters, ``t``).
    direction
        ``+1`` only rising crossings, ``-1`` only falling, ``0`` both.
    """

    name: str
    expression: str
    direction: int = 0


SYMBOLIC_SOLVE_LIMIT = 8  # unknowns solved symbolically; more go to a sparse numeric QR


class CompiledModel:
    """A model compiled to CasADi functions, reusable across parameter sets.

    Parameters
    ----------
    system
        The equation system.

    Attributes
    ----------
    state_names, parameter_names, output_names
        Orders of the state vector, the parameter vector and the output vector.
    compile_time
        Wall time of the compilation (s).
    """

    def __init__(self, system: EquationSystem) -> None:
        started = time.perf_counter()
        self.system = system
        self.state_names = system.state_names
        self.parameter_names = list(system.parameters)
        self.defaults = np.array([system.parameters[n] for n in self.parameter_names], float)
        self.t = ca.SX.sym("t")
        self.x = ca.SX.sym("x", len(self.state_names))
        self.p = ca.SX.sym("p", len(self.parameter_names))
        environment = {TIME: self.t}
        environment.update({symbol(n): self.x[i] for i, n in enumerate(self.state_names)})
        environment.update({symbol(n): self.p[i] for i, n in enumerate(self.parameter_names)})
        implicit = [*system.dependent, *system.constraints]
        unknowns = ca.SX.sym("z", len(implicit))
        environment.update({item.unknown: unknowns[i] for i, item in enumerate(implicit)})
        self.translator = CasadiTranslator(environment)
        for variable, expression in system.definitions:
            self.translator.define(variable, expression)
        rates = ca.vertcat(*[self.translator(r) for r in system.rates]) \
            if system.rates else ca.SX(0, 1)
        self._unknowns = unknowns
        self._sx = (self.t, self.x, self.p)
        initial = [self._parameter_expression(s.initial, f"initial value of {s.name}")
                   for s in system.states]
        self.output_names = list(system.outputs)
        outputs = ca.vertcat(*[self.translator(expr) for expr in system.outputs.values()])
        matrix, right = self._implicit_system(system, unknowns, rates)
        if unknowns.numel() <= SYMBOLIC_SOLVE_LIMIT:
            self.dependent_values = ca.solve(matrix, right) if unknowns.numel() else ca.SX(0, 1)
            self.rhs_expression = ca.substitute(rates, unknowns, self.dependent_values)
            outputs = ca.substitute(outputs, unknowns, self.dependent_values)
        else:  # a numeric sparse solve inside the right-hand side: no expression swell
            sx_inputs = [self.t, self.x, self.p, unknowns]
            implicit_parts = ca.Function("implicit", sx_inputs[:3], [matrix, right])
            with_unknowns = ca.Function("with_unknowns", sx_inputs, [rates, outputs])
            self.t, self.x = ca.MX.sym("t"), ca.MX.sym("x", len(self.state_names))
            self.p = ca.MX.sym("p", len(self.parameter_names))
            matrix_mx, right_mx = implicit_parts(self.t, self.x, self.p)
            self.dependent_values = ca.solve(matrix_mx, right_mx, "qr")
            self.rhs_expression, outputs = with_unknowns(self.t, self.x, self.p,
                                                         self.dependent_values)
        self.rhs = ca.Function("rhs", [self.t, self.x, self.p], [self.rhs_expression])
        self.jacobian = ca.Function("rhs_jacobian", [self.t, self.x, self.p],
                                    [ca.jacobian(self.rhs_expression, self.x)])
        self.initial_state_function = ca.Function("x0", [self._sx[2]], [ca.vertcat(*initial)]) \
            if initial else None
        self.output_function = ca.Function("outputs", [self.t, self.x, self.p], [outputs])
        self._outputs_expression = outputs
        self._subsets: dict[tuple, ca.Function] = {}
        self.switching_function = self._switching(system)
        self._switching_maps: dict[int, ca.Function] = {}
        self._events: dict[tuple, ca.Function] = {}
        self._integrators: dict[tuple, ca.Function] = {}
        self.compile_time = time.perf_counter() - started

    def _implicit_system(self, system: EquationSystem, unknowns: ca.SX,
                         rates: ca.SX) -> tuple[ca.SX, ca.SX]:
        """Solve for the unknown efforts/flows of dependent storage and ideal constraints.

        ``x' = F(x, z)`` is affine in the unknowns ``z``. A storage element in derivative
        causality gives ``z_k = dP_k/dt = J_P x' + P_t`` (its energy variable
        ``P_k(x, t)``); an ideal constraint with flow ``c(x, t)`` and target ``r(t)``
        gives ``J_c x' + c_t - r_t = -a (c - r)`` (Baumgarte rate ``a``). Substituting
        ``x' = F(x, 0) + F_z z`` makes one linear system in ``z`` (the implicit inertia
        of the rigid couplings). Returns its matrix and right-hand side; small systems
        are solved symbolically, larger ones by a sparse QR inside the right-hand side.
        """
        if unknowns.numel() == 0:
            return ca.SX(0, 0), ca.SX(0, 1)
        where = f"model {system.name!r}"
        names = ", ".join(item.element for item in [*system.dependent, *system.constraints])
        coupling = ca.jacobian(rates, unknowns)
        if ca.depends_on(coupling, unknowns):
            raise ModelError(f"the state rates are nonlinear in the unknown efforts/flows of "
                             f"{names}; only linear coupling is eliminated", where)
        free_rates = ca.substitute(rates, unknowns, ca.SX.zeros(unknowns.shape))
        rows, right = [], []
        count = len(system.dependent)
        for k, storage in enumerate(system.dependent):
            integral = self.translator(storage.integral)
            sensitivity = ca.jacobian(integral, self.x)
            explicit_time = ca.jacobian(integral, self.t)
            unit = ca.SX.zeros(1, unknowns.numel())
            unit[k] = 1
            rows.append(unit - ca.mtimes(sensitivity, coupling))
            right.append(ca.mtimes(sensitivity, free_rates) + explicit_time)
        rate = system.stabilization
        for constraint in system.constraints:
            error = self.translator(constraint.flow) - self.translator(constraint.target)
            sensitivity, explicit_time = ca.jacobian(error, self.x), ca.jacobian(error, self.t)
            rows.append(ca.mtimes(sensitivity, coupling))
            right.append(-(ca.mtimes(sensitivity, free_rates) + explicit_time + rate * error))
        dependencies = ca.vertcat(*[self.translator(s.integral) for s in system.dependent]) \
            if count else ca.SX(0, 1)
        if ca.depends_on(dependencies, unknowns) or ca.depends_on(ca.vertcat(*right), unknowns):
            raise ModelError(f"the energy variables or constraint flows of {names} depend on "
                             "the unknown efforts/flows themselves; this cannot be eliminated",
                             where)
        return ca.vertcat(*rows), ca.vertcat(*right)

    # ------------------------------------------------------------------ helpers
    def _parameter_expression(self, expression: sp.Expr, where: str) -> ca.SX:
        value = self.translator(expression)
        if ca.depends_on(value, self.x) or ca.depends_on(value, self.t) or (
                self._unknowns.numel() and ca.depends_on(value, self._unknowns)):
            raise ModelError("must depend on parameters only", where)
        return value

    def _switching(self, system: EquationSystem) -> ca.Function | None:
        """Switching functions of the inputs: zero where an input of time alone switches.

        From ``step()``, ``min``/``max``/``clip``, ``abs`` and ``sign`` whose arguments do
        not depend on the states (set-point profiles, timed loads). Returns a function of
        ``(t, p)`` or ``None``.
        """
        candidates = set()
        for expression in [e for _, e in system.definitions] + list(system.rates):
            for atom in expression.atoms(sp.Heaviside, sp.Abs, sp.sign):
                candidates.add(atom.args[0])
            for atom in expression.atoms(sp.Min, sp.Max):
                arguments = atom.args
                candidates |= {a - b for a, b in zip(arguments[:-1], arguments[1:],
                                                     strict=True)}
        sx_t, sx_x, sx_p = self._sx
        functions = []
        for candidate in candidates:
            value = self.translator(candidate)
            independent = not ca.depends_on(value, sx_x) and not (
                self._unknowns.numel() and ca.depends_on(value, self._unknowns))
            if independent and ca.depends_on(value, sx_t):
                functions.append(value)
        if not functions:
            return None
        return ca.Function("switching", [sx_t, sx_p], [ca.vertcat(*functions)])

    def breakpoints(self, parameters: np.ndarray, grid: np.ndarray) -> np.ndarray:
        """Times (s) in ``grid``'s span where an input of time alone switches.

        Found as sign changes of the switching functions between grid points, refined by
        bisection; two switches within one output interval are not resolved.
        """
        if self.switching_function is None:
            return np.zeros(0)
        key = len(grid)
        if key not in self._switching_maps:
            self._switching_maps[key] = self.switching_function.map(key)
        values = np.array(self._switching_maps[key](grid.reshape(1, -1),
                                                    parameters))
        times = []
        for row, series in enumerate(values):
            sign = np.sign(series)
            zero = sign == 0
            # a run of exact zeros (a function at rest, e.g. max(0, t - t0)) switches where
            # it starts and where it ends
            times += [float(grid[k]) for k in np.nonzero(zero[1:] & ~zero[:-1])[0] + 1]
            times += [float(grid[k]) for k in np.nonzero(zero[:-1] & ~zero[1:])[0]]
            for k in np.nonzero(sign[:-1] * sign[1:] < 0)[0]:
                low, high = float(grid[k]), float(grid[k + 1])
                for _ in range(60):
                    middle = 0.5 * (low + high)
                    value = float(self.switching_function(middle, parameters)[row])
                    if np.sign(value) == sign[k]:
                        low = middle
                    else:
                        high = middle
                    if high - low <= 1e-13 * max(1.0, abs(high)):
                        break
                times.append(high)
        return np.unique(np.array(times))

    def output_subset(self, names: tuple[str, ...], count: int) -> ca.Function:
        """A cached function returning the outputs ``names`` at ``count`` points at once."""
        key = (names, count)
        if key not in self._subsets:
            index = [self.output_names.index(name) for name in names]
            subset = ca.Function("output_subset", [self.t, self.x, self.p],
                                 [self._outputs_expression[index]])
            self._subsets[key] = subset.map(count)
        return self._subsets[key]

    @cached_property
    def jacobian_sparsity(self) -> float:
        """Fraction of non-zero entries of the Jacobian."""
        n = max(len(self.state_names), 1)
        return self.jacobian.sparsity_out(0).nnz() / (n * n)

    def parameter_vector(self, parameters: Mapping[str, float] | None = None) -> np.ndarray:
        """Parameter vector with ``parameters`` overriding the defaults.

        Raises
        ------
        ModelError
            An unknown parameter name (the message lists close matches).
        """
        vector = self.defaults.copy()
        for name, value in (parameters or {}).items():
            try:
                vector[self.parameter_names.index(name)] = float(value)
            except ValueError:
                import difflib

                close = difflib.get_close_matches(name, self.parameter_names, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ModelError(f"unknown parameter{hint}", f"parameter {name!r}") from None
            if name in self.system.parameter_bounds:
                check_bound(float(value), *self.system.parameter_bounds[name],
                            f"parameter {name!r}")
        return vector

    def initial_state(self, parameters: Mapping[str, float] | None = None,
                      overrides: Mapping[str, float] | None = None) -> np.ndarray:
        """Initial state vector from the model's initial values, then ``overrides``."""
        p = self.parameter_vector(parameters)
        x0 = (np.array(self.initial_state_function(p)).ravel()
              if self.initial_state_function is not None else np.zeros(0))
        for name, value in (overrides or {}).items():
            if name not in self.state_names:
                raise ModelError(f"not a state (states: {', '.join(self.state_names)})",
                                 f"initial {name!r}")
            x0[self.state_names.index(name)] = float(value)
        return x0

    def event_function(self, events: Sequence[StopEvent], count: int | None = None,
                       ) -> ca.Function:
        """Stop-event expressions as one CasADi function g(t, x, p), cached.

        With ``count``, the function mapped over ``count`` points at once.
        """
        key = (tuple(events), count)
        if key not in self._events:
            function = self._event_function(events)
            self._events[key] = function if count is None else function.map(count)
        return self._events[key]

    def _event_function(self, events: Sequence[StopEvent]) -> ca.Function:
        values = []
        for event in events:
            expression = parse_expression(event.expression, f"stop event {event.name!r}")
            for sym in expression.free_symbols:
                if sym != TIME and sym not in self.translator.environment:
                    raise ModelError(f"unknown name {sym.name!r} in {event.expression!r}",
                                     f"stop event {event.name!r}")
            values.append(self.translator(expression))
        values = ca.vertcat(*values)
        if self._unknowns.numel() and not ca.depends_on(values, self._unknowns):
            # cheap: no multiplier solve needed (e.g. an event on a position)
            return ca.Function("events", list(self._sx), [values])
        if isinstance(self.x, ca.MX):
            sx_t, sx_x, sx_p = self._sx
            events = ca.Function("events_sx", [sx_t, sx_x, sx_p, self._unknowns], [values])
            values = events(self.t, self.x, self.p, self.dependent_values)
        else:
            values = ca.substitute(values, self._unknowns, self.dependent_values)
        return ca.Function("events", [self.t, self.x, self.p], [values])

    def integrator(self, method: str, grid: np.ndarray, rtol: float, atol: float,
                   max_steps: int, shifted: bool = False,
                   max_order: int | None = None) -> ca.Function:
        """A cached CasADi integrator over ``grid`` (relative to a start time if ``shifted``)."""
        key = (method, shifted, grid[0], grid[-1], len(grid), rtol, atol, max_steps, max_order)
        if key not in self._integrators:
            self._integrators[key] = self._make_integrator(method, grid, rtol, atol,
                                                           max_steps, shifted, max_order)
        return self._integrators[key]

    def step_integrator(self, method: str, rtol: float, atol: float,
                        max_steps: int, max_order: int | None = None) -> ca.Function:
        """A cached integrator from ``t0`` over a duration ``h``, both run-time parameters.

        Time is scaled, ``t = t0 + h tau`` with ``tau`` in [0, 1], so one integrator
        serves every step length (used to locate events). Its parameters are
        ``[p, t0, h]``.
        """
        key = ("step", method, rtol, atol, max_steps, max_order)
        if key not in self._integrators:
            symbolic = type(self.x).sym
            t0, h, tau = symbolic("t0"), symbolic("h"), symbolic("tau")
            ode = h * ca.substitute(self.rhs_expression, self.t, t0 + h * tau)
            dae = {"x": self.x, "p": ca.vertcat(self.p, t0, h), "t": tau, "ode": ode}
            self._integrators[key] = ca.integrator("bondlift_step", "cvodes", dae, 0.0, [1.0],
                                                   self._options(method, rtol, atol, max_steps,
                                                                 max_order))
        return self._integrators[key]

    def _options(self, method: str, rtol: float, atol: float, max_steps: int,
                 max_order: int | None = None) -> dict:
        options = {"abstol": atol, "reltol": rtol, "max_num_steps": max_steps,
                   "print_stats": False, "disable_internal_warnings": True,
                   "show_eval_warnings": False}
        if method == "adams":
            options.update(linear_multistep_method="adams",
                           nonlinear_solver_iteration="functional")
        if len(self.state_names) > 60 and self.jacobian_sparsity < 0.2:
            options["linear_solver"] = "csparse"
        if max_order is not None:
            options["max_order"] = float(max_order)
        return options

    def _make_integrator(self, method: str, grid: np.ndarray, rtol: float, atol: float,
                         max_steps: int, shifted: bool,
                         max_order: int | None = None) -> ca.Function:
        options = self._options(method, rtol, atol, max_steps, max_order)
        if shifted:  # time relative to a start time t0 carried as an extra parameter
            t0 = type(self.x).sym("t0")
            ode = ca.substitute(self.rhs_expression, self.t, self.t + t0)
            dae = {"x": self.x, "p": ca.vertcat(self.p, t0), "t": self.t, "ode": ode}
        else:
            dae = {"x": self.x, "p": self.p, "t": self.t, "ode": self.rhs_expression}
        return ca.integrator("bondlift", "cvodes", dae, float(grid[0]), list(grid), options)


def compile_system(system: EquationSystem) -> CompiledModel:
    """Compile ``system`` once into a :class:`CompiledModel` (reusable for any parameters)."""
    return CompiledModel(system)
