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
from bondlift.numerics.native import compiler, native_evaluation, native_function
from bondlift.numerics.partition import Partition, choose_partition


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


SYMBOLIC_SOLVE_LIMIT = 80  # unknowns solved by a symbolic sparse QR; more: numeric, at run time


class CompiledModel:
    """A model compiled to CasADi functions, reusable across parameter sets.

    Parameters
    ----------
    system
        The equation system.
    reduce, prefer, jit
        Coordinate partitioning of ideal constraints and native code, see
        :func:`compile_system`.

    Attributes
    ----------
    state_names, parameter_names, output_names
        Orders of the state vector (the integrated, independent states), the parameter
        vector and the output vector (which ends with the dependent states).
    full_state_names, dependent_state_names
        Every state of the equation system; those recovered from the constraints.
    partition
        The :class:`~bondlift.numerics.partition.Partition`, or ``None``.
    native
        The right-hand side compiled to native code, or ``None`` (virtual machine).
    compile_time
        Wall time of the compilation (s).
    """

    def __init__(self, system: EquationSystem, reduce: bool = True,
                 prefer: Sequence[str] = (), jit: bool = False) -> None:
        started = time.perf_counter()
        self.system = system
        self.full_state_names = system.state_names
        self.parameter_names = list(system.parameters)
        self.defaults = np.array([system.parameters[n] for n in self.parameter_names], float)
        t = ca.SX.sym("t")
        x = ca.SX.sym("x", len(self.full_state_names))
        p = ca.SX.sym("p", len(self.parameter_names))
        self._sx = (t, x, p)
        environment = {TIME: t}
        environment.update({symbol(n): x[i] for i, n in enumerate(self.full_state_names)})
        environment.update({symbol(n): p[i] for i, n in enumerate(self.parameter_names)})
        implicit = [*system.dependent, *system.constraints]
        unknowns = ca.SX.sym("z", len(implicit))
        self._unknowns = unknowns
        environment.update({item.unknown: unknowns[i] for i, item in enumerate(implicit)})
        self.translator = CasadiTranslator(environment)
        for variable, expression in system.definitions:
            self.translator.define(variable, expression)
        rates = ca.vertcat(*[self.translator(r) for r in system.rates]) \
            if system.rates else ca.SX(0, 1)
        initial = ca.vertcat(*[self._parameter_expression(s.initial, f"initial value of {s.name}")
                               for s in system.states]) if system.states else ca.SX(0, 1)
        outputs = ca.vertcat(*[self.translator(expr) for expr in system.outputs.values()])
        matrix, right = self._implicit_system(system, unknowns, rates)
        for name in prefer:
            if name not in self.full_state_names:
                raise ModelError(f"not a state (states: {', '.join(self.full_state_names)})",
                                 f"preferred state {name!r}")
        self.partition = self._partition(system, initial, prefer) if reduce else None
        independent = list(self.partition.independent) if self.partition else \
            list(range(len(self.full_state_names)))
        dependent = list(self.partition.dependent) if self.partition else []
        self.state_names = [self.full_state_names[i] for i in independent]
        self.dependent_state_names = [self.full_state_names[i] for i in dependent]
        # implicit systems are solved by a symbolic sparse QR (SX), the same expressions
        # whether run natively or in the virtual machine, so both give the same numbers;
        # very large ones by a numeric sparse QR inside the right-hand side (MX)
        size = max(unknowns.numel(), len(dependent))
        symbolic = size <= SYMBOLIC_SOLVE_LIMIT
        kind = ca.SX if symbolic else ca.MX
        self.t, self.x = kind.sym("t"), kind.sym("x", len(independent))
        self.p = kind.sym("p", len(self.parameter_names))
        self.full_state = self._full_state(independent, dependent, symbolic)
        if unknowns.numel():
            parts = ca.Function("implicit", [t, x, p], [matrix, right])
            matrix_value, right_value = parts(self.t, self.full_state, self.p)
            self.dependent_values = linear_solve(matrix_value, right_value, symbolic)
        else:
            self.dependent_values = kind(0, 1)
        with_unknowns = ca.Function("with_unknowns", [t, x, p, unknowns], [rates, outputs])
        full_rates, outputs = with_unknowns(self.t, self.full_state, self.p,
                                            self.dependent_values)
        self.rhs_expression = full_rates[independent] if dependent else full_rates
        # the recovered momenta are outputs (an inertia's ``.p`` usually is already one)
        missing = [i for i in dependent if self.full_state_names[i] not in system.outputs]
        self.output_names = list(system.outputs) + [self.full_state_names[i] for i in missing]
        if missing:
            outputs = ca.vertcat(outputs, self.full_state[missing])
        self.rhs = ca.Function("rhs", [self.t, self.x, self.p], [self.rhs_expression])
        self.native = self._native(jit and symbolic)
        self.jacobian = ca.Function("rhs_jacobian", [self.t, self.x, self.p],
                                    [ca.jacobian(self.rhs_expression, self.x)])
        self.initial_state_function = ca.Function("x0", [p], [initial[independent]]) \
            if independent else None
        self.output_function = ca.Function("outputs", [self.t, self.x, self.p], [outputs])
        self._outputs_expression = outputs
        self._subsets: dict[tuple, ca.Function] = {}
        self._rate_functions: dict[tuple, tuple[ca.Function, ca.Function]] = {}
        self.switching_function = self._switching(system)
        self._switching_maps: dict[int, ca.Function] = {}
        self._events: dict[tuple, ca.Function] = {}
        self._integrators: dict[tuple, ca.Function] = {}
        self.compile_time = time.perf_counter() - started

    def _native(self, requested: bool) -> ca.Function | None:
        """The right-hand side as native code (:mod:`bondlift.numerics.native`), or None."""
        if not requested or compiler() is None:
            return None
        try:
            return native_function("bondlift_ode", self.x, [self.p, self.t],
                                   self.rhs_expression, ["x", "p", "t"])
        except (RuntimeError, OSError):  # no compiler, or no cache: the virtual machine works
            return None

    @cached_property
    def _constraint_errors(self) -> ca.SX:
        """``c(x, t) - r(t)`` of every ideal constraint (SX in the full state)."""
        return ca.vertcat(*[self.translator(c.flow) - self.translator(c.target)
                            for c in self.system.constraints])

    @cached_property
    def _constraint_jacobian(self) -> ca.SX:
        """``d(c - r)/dx`` in the full state: the velocity-level constraint Jacobian."""
        return ca.jacobian(self._constraint_errors, self._sx[1])

    def _partition(self, system: EquationSystem, initial: ca.SX,
                   prefer: Sequence[str]) -> Partition | None:
        """Dependent momenta of the ideal constraints, chosen at the initial state."""
        if not system.constraints:
            return None
        t, x, p = self._sx
        jacobian = self._constraint_jacobian
        # the states the constraint errors are affine in, jointly (the momenta)
        candidates = [j for j in range(x.numel()) if jacobian[:, j].nnz()
                      and not ca.depends_on(jacobian[:, j], x[j])]
        while True:
            block = jacobian[:, candidates]
            kept = [j for j in candidates if not ca.depends_on(block, x[j])]
            if kept == candidates:
                break
            candidates = kept
        x0 = np.array(ca.Function("x0_full", [p], [initial])(self.defaults)).ravel()
        at_start = np.array(ca.Function("constraint_jacobian", [t, x, p], [jacobian])(
            0.0, x0, self.defaults))
        index = {name: i for i, name in enumerate(self.full_state_names)}
        # momenta given a non-zero initial value stay independent where possible: a
        # recovered one would silently lose it
        moving = [j for j in candidates if x0[j] != 0.0]
        partition = choose_partition(at_start, candidates, x.numel(),
                                     [index[n] for n in prefer] + moving)
        if partition is not None and not partition.independent:
            return None  # nothing left to integrate: keep the multipliers instead
        return partition

    def _full_state(self, independent: list[int], dependent: list[int],
                    symbolic: bool) -> ca.SX | ca.MX:
        """The full state in the integrated one: dependent momenta recovered exactly.

        The constraint errors are affine in the dependent states, ``e = C_D x_D + e(x_I, 0)``,
        so ``x_D = -C_D^{-1} e(x_I, 0)`` holds every constraint to round-off.
        """
        if not dependent:
            return self.x
        t, x, p = self._sx
        count = x.numel()

        def selection(columns: list[int]) -> ca.DM:
            pattern = ca.Sparsity.triplet(count, len(columns), columns, list(range(len(columns))))
            return ca.DM(pattern, 1.0)

        parts = ca.Function("partition", [t, x, p],
                            [self._constraint_jacobian[:, dependent], self._constraint_errors])
        embedded = ca.mtimes(selection(independent), self.x)
        block, offset = parts(self.t, embedded, self.p)
        recovered = linear_solve(block, -offset, symbolic)
        return embedded + ca.mtimes(selection(dependent), recovered)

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
        t, x, _ = self._sx
        coupling = ca.jacobian(rates, unknowns)
        if ca.depends_on(coupling, unknowns):
            raise ModelError(f"the state rates are nonlinear in the unknown efforts/flows of "
                             f"{names}; only linear coupling is eliminated", where)
        free_rates = ca.substitute(rates, unknowns, ca.SX.zeros(unknowns.shape))
        rows, right = [], []
        count = len(system.dependent)
        for k, storage in enumerate(system.dependent):
            integral = self.translator(storage.integral)
            sensitivity = ca.jacobian(integral, x)
            explicit_time = ca.jacobian(integral, t)
            unit = ca.SX.zeros(1, unknowns.numel())
            unit[k] = 1
            rows.append(unit - ca.mtimes(sensitivity, coupling))
            right.append(ca.mtimes(sensitivity, free_rates) + explicit_time)
        rate = system.stabilization
        for k in range(len(system.constraints)):
            error = self._constraint_errors[k]
            sensitivity, explicit_time = self._constraint_jacobian[k, :], ca.jacobian(error, t)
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
        t, x, _ = self._sx
        if ca.depends_on(value, x) or ca.depends_on(value, t) or (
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
            self._switching_maps[key] = over_points(self.switching_function, key)
        values = at_points(self._switching_maps[key], grid, parameters)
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
        """A cached function returning the outputs ``names`` at ``count`` points at once.

        The function of one point is compiled once per set of names (natively where the
        model is), then mapped over any number of points.
        """
        key = (names, count)
        if key not in self._subsets:
            if names not in self._subsets:
                self._subsets[names] = self._output_point_function(names)
            self._subsets[key] = over_points(self._subsets[names], count)
        return self._subsets[key]

    def _output_point_function(self, names: tuple[str, ...]) -> ca.Function:
        index = [self.output_names.index(name) for name in names]
        inputs, values = [self.t, self.x, self.p], [self._outputs_expression[index]]
        if self.native is not None:
            try:
                return native_evaluation("bondlift_outputs", inputs, values)
            except (RuntimeError, OSError):  # no compiler, or no cache: the virtual machine works
                pass
        return ca.Function("output_subset", inputs, values)

    def rate_functions(self, rows: tuple[int, ...]) -> tuple[ca.Function, ca.Function]:
        """Cached functions of ``(t, x, p)``: the rates ``rows`` and their Jacobian in x."""
        if rows not in self._rate_functions:
            rates = self.rhs_expression[list(rows)]
            self._rate_functions[rows] = (
                ca.Function("rates", [self.t, self.x, self.p], [rates]),
                ca.Function("rates_jacobian", [self.t, self.x, self.p],
                            [ca.jacobian(rates, self.x)]))
        return self._rate_functions[rows]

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
            if name in self.dependent_state_names:
                raise ModelError("this momentum is recovered from the ideal constraints; set "
                                 f"an independent state instead ({', '.join(self.state_names)})",
                                 f"initial {name!r}")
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
            self._events[key] = function if count is None else over_points(function, count)
        return self._events[key]

    def _event_function(self, events: Sequence[StopEvent]) -> ca.Function:
        values = self._expressions([(e.name, e.expression) for e in events], "stop event")
        return ca.Function("events", [self.t, self.x, self.p], [values])

    def _expressions(self, named: Sequence[tuple[str, str]], kind: str) -> ca.SX | ca.MX:
        """Expression texts in the model's names, in the integrated state ``(t, x, p)``."""
        values = []
        for name, text in named:
            expression = parse_expression(text, f"{kind} {name!r}")
            for sym in expression.free_symbols:
                if sym != TIME and sym not in self.translator.environment:
                    raise ModelError(f"unknown name {sym.name!r} in {text!r}",
                                     f"{kind} {name!r}")
            values.append(self.translator(expression))
        stacked = ca.vertcat(*values)
        sx_t, sx_x, sx_p = self._sx
        unknowns = self._unknowns
        function = ca.Function("expressions_sx", [sx_t, sx_x, sx_p, unknowns], [stacked])
        # an expression of positions needs no multiplier solve: feed zeros instead
        needed = unknowns.numel() and ca.depends_on(stacked, unknowns)
        solved = self.dependent_values if needed else type(self.x).zeros(unknowns.shape)
        return function(self.t, self.full_state, self.p, solved)

    def monitor_function(self, named: Sequence[tuple[str, str]]) -> ca.Function:
        """Quantities with their first and second time derivatives along the solution.

        ``y = g(t, x, p)``, ``y' = g_t + g_x F`` and ``y'' = (y')_t + (y')_x F``, exact
        (symbolic), for each ``(name, expression text)``: the function of ``(t, x, p)``
        returns the three stacked, each of length ``len(named)``. Cached; compiled to
        native code where the model is.
        """
        key = ("monitor", tuple(named))
        if key not in self._events:
            values = self._expressions(named, "monitored quantity")
            rates = ca.jacobian(values, self.t) + ca.jtimes(values, self.x, self.rhs_expression)
            curvatures = ca.jacobian(rates, self.t) + ca.jtimes(rates, self.x,
                                                                 self.rhs_expression)
            stacked = ca.vertcat(values, rates, curvatures)
            inputs = [self.t, self.x, self.p]
            function = None
            if self.native is not None:
                try:
                    function = native_evaluation("bondlift_monitor", inputs, [stacked])
                except (RuntimeError, OSError):  # the virtual machine works
                    function = None
            self._events[key] = function if function is not None else \
                ca.Function("monitor", inputs, [stacked])
        return self._events[key]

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
            if self.native is not None:
                x, p = ca.MX.sym("x", self.x.shape), ca.MX.sym("p", self.p.shape)
                t0, h, tau = ca.MX.sym("t0"), ca.MX.sym("h"), ca.MX.sym("tau")
                ode = h * self.native(x, p, t0 + h * tau)
                dae = {"x": x, "p": ca.vertcat(p, t0, h), "t": tau, "ode": ode}
            else:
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
        if self.native is not None:
            x, p, t = ca.MX.sym("x", self.x.shape), ca.MX.sym("p", self.p.shape), ca.MX.sym("t")
            t0 = ca.MX.sym("t0")
            ode = self.native(x, p, t + t0 if shifted else t)
            dae = {"x": x, "p": ca.vertcat(p, t0) if shifted else p, "t": t, "ode": ode}
        elif shifted:  # time relative to a start time t0 carried as an extra parameter
            t0 = type(self.x).sym("t0")
            ode = ca.substitute(self.rhs_expression, self.t, self.t + t0)
            dae = {"x": self.x, "p": ca.vertcat(self.p, t0), "t": self.t, "ode": ode}
        else:
            dae = {"x": self.x, "p": self.p, "t": self.t, "ode": self.rhs_expression}
        return ca.integrator("bondlift", "cvodes", dae, float(grid[0]), list(grid), options)


def at_points(function: ca.Function, times: np.ndarray, parameters: np.ndarray,
              states: np.ndarray | None = None) -> np.ndarray:
    """Evaluate an :func:`over_points` function: shape (outputs, points).

    ``times`` has shape (N,), ``states`` (N, number of states) and ``parameters`` the
    parameter vector. Numpy memory is handed to CasADi directly (its function buffers)
    where the output is dense, which saves converting every number through Python.
    """
    arguments = [np.ascontiguousarray(times, float).reshape(-1)]
    if states is not None:
        arguments.append(np.ascontiguousarray(states, float).reshape(-1))
    arguments.append(np.ascontiguousarray(parameters, float).reshape(-1))
    rows, count = function.size1_out(0), len(arguments[0])
    if function.sparsity_out(0).is_dense() and all(a.size for a in arguments) and rows:
        buffer, evaluate = function.buffer()
        values = np.empty((count, rows))
        for index, argument in enumerate(arguments):
            buffer.set_arg(index, memoryview(argument))
        buffer.set_res(0, memoryview(values.reshape(-1)))
        evaluate()
        if buffer.ret() == 0:
            return values.T
    shaped = [arguments[0].reshape(1, -1)]
    if states is not None:
        shaped.append(np.asarray(states, float).reshape(count, -1).T)
    return np.array(function(*shaped, arguments[-1])).reshape(rows, count)


def over_points(function: ca.Function, count: int) -> ca.Function:
    """``function(t, ..., p)`` evaluated at ``count`` points at once, ``p`` shared.

    The last input (the parameter vector) is passed once, not once per point.
    """
    return function.map(f"{function.name()}_over_points", "serial", count,
                        [function.n_in() - 1], [])


def linear_solve(matrix: ca.SX | ca.MX, right: ca.SX | ca.MX, symbolic: bool) -> ca.SX | ca.MX:
    """``matrix^-1 right``: a symbolic sparse Householder QR (stable without pivoting, its
    cost set by the sparsity) or, for MX, a numeric sparse QR at run time."""
    if not symbolic:
        return ca.solve(matrix, right, "qr")
    return ca.qr_solve(right, *ca.qr_sparse(matrix))


def compile_system(system: EquationSystem, reduce: bool = True,
                   prefer: Sequence[str] = (), jit: bool = False) -> CompiledModel:
    """Compile ``system`` once into a :class:`CompiledModel` (reusable for any parameters).

    Parameters
    ----------
    system
        The equation system.
    reduce
        With ideal constraints, integrate only the independent momenta and recover the
        others from the constraints (coordinate partitioning, see
        :mod:`bondlift.numerics.partition`). ``False`` keeps every momentum and holds the
        constraints by stabilised multipliers alone.
    prefer
        State names to keep independent where possible (e.g. the driven body's momentum).
    jit
        Run the right-hand side, its Jacobian and the outputs as native code where a C
        compiler is found (:mod:`bondlift.numerics.native`): compiled once per machine
        (a second or more for a lift) and cached, several times faster to integrate,
        the same numbers. Falls back to the virtual machine if compiling fails.
    """
    return CompiledModel(system, reduce, prefer, jit)
