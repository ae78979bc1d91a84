"""Compile an equation system once; simulate it for any parameter set.

:func:`compile_system` turns an :class:`~bondlift.core.equations.EquationSystem`
into a :class:`CompiledModel`: CasADi functions for the right-hand side, its
exact Jacobian, the initial state and every output, with the parameters as a
run-time argument. Nothing is derived again when parameters change.
"""

from __future__ import annotations

import math
import pickle
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING, Any

import casadi as ca
import numpy as np

from bondlift.errors import ModelError, check_bound, did_you_mean
from bondlift.numerics.evaluation import at_points, over_points
from bondlift.numerics.implicit import (
    affine_momenta,
    constraint_errors,
    implicit_system,
    linear_solve,
    partition_at,
    recovered_state,
)
from bondlift.numerics.integrators import OdeFunctions, duration_integrator, grid_integrator
from bondlift.numerics.native import (
    NativeFunction,
    compiler,
    native_compiled,
    native_evaluation,
    native_function,
)
from bondlift.numerics.native_cvodes import GridSolver, grid_solver
from bondlift.numerics.partition import Partition
from bondlift.numerics.pivoting import GROWTH_CHECKS, GROWTH_LIMIT, choose_pivots
from bondlift.numerics.switching import Breakpoints, switching_function
from bondlift.numerics.symbolic import Symbolic
from bondlift.units import to_si

if TYPE_CHECKING:  # a stored model (pickled) runs without sympy: it loads to compile
    import sympy as sp

    from bondlift.core.equations import EquationSystem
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


SYMBOLIC_SOLVE_LIMIT = 80  # unknowns solved by a symbolic sparse QR; more: numeric, at run time


class CompiledModel:
    """A model compiled to CasADi functions, reusable across parameter sets.

    Parameters
    ----------
    system
        The equation system.
    reduce, prefer, jit, pivoting
        Coordinate partitioning of ideal constraints, native code and the implicit
        solves' LU, see :func:`compile_system`.

    Attributes
    ----------
    state_names, parameter_names, output_names
        Orders of the state vector (the integrated, independent states), the parameter
        vector and the output vector (which ends with the dependent states).
    full_state_names, dependent_state_names
        Every state of the equation system; those recovered from the constraints.
    partition
        The :class:`~bondlift.numerics.partition.Partition`, or ``None``.
    pivots
        The static pivot rows of the two implicit solves' LU, ``(recovery, implicit)``
        (:mod:`bondlift.numerics.pivoting`), each ``None`` where that solve is a QR (or
        absent).
    native
        The right-hand side compiled to native code, or ``None`` (virtual machine).
    native_library
        The shared library of :attr:`native` (with its Jacobian), or ``None``; a run
        integrates it by :mod:`bondlift.numerics.native_cvodes` where it can.
    native_expected
        Whether native code was asked for and applies (``jit`` and a symbolic solve):
        with ``native`` ``None``, the compiler failed.
    compile_time
        Wall time of the compilation (s).
    """

    def __init__(self, system: EquationSystem, reduce: bool = True,
                 prefer: Sequence[str] = (), jit: bool = False,
                 pivoting: bool = True) -> None:
        started = time.perf_counter()
        self._system: EquationSystem | None = system
        self._system_blob: bytes | None = None
        self._facts(system)
        self.full_state_names = system.state_names
        self.parameter_names = list(system.parameters)
        self._parameter_index = {name: i for i, name in enumerate(self.parameter_names)}
        self.defaults = np.array([system.parameters[n] for n in self.parameter_names], float)
        t = ca.SX.sym("t")
        x = ca.SX.sym("x", len(self.full_state_names))
        p = ca.SX.sym("p", len(self.parameter_names))
        self._sx = (t, x, p)
        implicit = [*(s.unknown for s in system.dependent),
                    *(c.unknown for c in system.constraints)]
        unknowns = ca.SX.sym("z", len(implicit))
        self._unknowns = unknowns
        self._translator: CasadiTranslator | None = None
        translator = self.translator
        rates = ca.vertcat(*[translator(r) for r in system.rates]) \
            if system.rates else ca.SX(0, 1)
        initial = ca.vertcat(*[self._parameter_expression(s.initial, f"initial value of {s.name}")
                               for s in system.states]) if system.states else ca.SX(0, 1)
        self._initial_expression = initial
        outputs: Symbolic = ca.vertcat(*[translator(expr)
                                         for expr in system.outputs.values()])
        self._constraint_errors = constraint_errors(system, translator) \
            if system.constraints else ca.SX(0, 1)
        self._constraint_jacobian = ca.jacobian(self._constraint_errors, x)
        matrix, right = implicit_system(system, translator, t, x, unknowns, rates,
                                        self._constraint_errors, self._constraint_jacobian)
        for name in prefer:
            if name not in self.full_state_names:
                raise ModelError(f"not a state (states: {', '.join(self.full_state_names)})",
                                 f"preferred state {name!r}")
        index = {name: i for i, name in enumerate(self.full_state_names)}
        self._prefer = [index[name] for name in prefer]
        self._candidates = affine_momenta(self._constraint_jacobian, x) \
            if system.constraints else []
        self.partition = self._partition() if reduce and system.constraints else None
        independent = list(self.partition.independent) if self.partition else \
            list(range(len(self.full_state_names)))
        dependent = list(self.partition.dependent) if self.partition else []
        self.state_names = [self.full_state_names[i] for i in independent]
        self.dependent_state_names = [self.full_state_names[i] for i in dependent]
        # implicit systems are solved symbolically (SX), by an LU in a pivot order chosen
        # at the initial configuration (else a sparse QR), the same expressions whether
        # run natively or in the virtual machine, so both give the same numbers; very
        # large ones by a numeric sparse QR inside the right-hand side (MX)
        size = max(unknowns.numel(), len(dependent))
        symbolic = size <= SYMBOLIC_SOLVE_LIMIT
        self._implicit = ca.Function("implicit", [t, x, p], [matrix, right]) \
            if unknowns.numel() else None
        self.pivots = self._pivots(self.defaults) if symbolic and pivoting else (None, None)
        kind: Symbolic = ca.SX if symbolic else ca.MX
        self.t: Symbolic = kind.sym("t")
        self.x: Symbolic = kind.sym("x", len(independent))
        self.p: Symbolic = kind.sym("p", len(self.parameter_names))
        growths: list[Symbolic] = []
        if self.partition:
            self.full_state, growth = recovered_state(
                t, x, p, self._constraint_errors, self._constraint_jacobian, self.partition,
                (self.t, self.x, self.p), symbolic, self.pivots[0])
            growths.append(growth)
        else:
            self.full_state = self.x
        if self._implicit is not None:
            matrix_value, right_value = self._implicit(self.t, self.full_state, self.p)
            self.dependent_values, growth = linear_solve(matrix_value, right_value, symbolic,
                                                         self.pivots[1])
            growths.append(growth)
        else:
            self.dependent_values = kind(0, 1)
        # the largest LU multiplier, raw and counted where precision was lost (each inf
        # where its solve is not finite)
        growth_pair: Symbolic = ca.fmax(*growths) if len(growths) == 2 else \
            growths[0] if growths else kind.zeros(2)
        self._pivot_growth: Symbolic = growth_pair[0]
        self._pivot_loss: Symbolic = growth_pair[1]
        with_unknowns = ca.Function("with_unknowns", [t, x, p, unknowns], [rates, outputs])
        full_rates, outputs = with_unknowns(self.t, self.full_state, self.p,
                                            self.dependent_values)
        rhs_expression = full_rates[independent] if dependent else full_rates
        # repeated subexpressions merged (a subexpression built twice is evaluated once):
        # -14 % instructions; the presets' runs are bit-identical but one, within 2e-11 m
        self.rhs_expression: Symbolic = _merged(rhs_expression)
        # the recovered momenta are outputs (an inertia's ``.p`` usually is already one)
        missing = [i for i in dependent if self.full_state_names[i] not in system.outputs]
        self.output_names = list(system.outputs) + [self.full_state_names[i] for i in missing]
        if missing:
            outputs = ca.vertcat(outputs, self.full_state[missing])
        self._outputs_expression = _merged(outputs)
        # (an MX model runs no native code; nor a machine without a C compiler)
        self.native_expected = bool(jit and symbolic and compiler() is not None)
        native = self._native(self.native_expected)
        self.native = native.function if native else None
        self.native_library = native.library if native else None
        self.switching_function = switching_function(
            [e for _, e in system.definitions] + list(system.rates), translator,
            t, x, p, unknowns)
        self._caches()
        self.compile_time = time.perf_counter() - started

    def _facts(self, system: EquationSystem) -> None:
        """What a run needs of the equation system, kept apart from its sympy expressions."""
        self.name = system.name
        self.parameter_units = dict(system.parameter_units)
        self.parameter_bounds = dict(system.parameter_bounds)
        self.state_kinds = {state.name: state.kind for state in system.states}

    def _caches(self) -> None:
        """Empty caches of the functions made on demand (kept when the model is pickled)."""
        self._subsets: dict[tuple, ca.Function] = {}
        self._rate_functions: dict[tuple, tuple[ca.Function, ca.Function]] = {}
        self._events: dict[tuple, ca.Function] = {}
        self._integrators: dict[tuple, ca.Function] = {}
        self.stored_functions = 0  # how many made on demand were pickled with the model

    # ------------------------------------------------------------------ made on demand
    @property
    def system(self) -> EquationSystem:
        """The equation system compiled (of a pickled model: unpickled, with sympy, when
        first asked for)."""
        if self._system is None:
            assert self._system_blob is not None
            self._system = pickle.loads(self._system_blob)
        return self._system

    @property
    def translator(self) -> CasadiTranslator:
        """Sympy to CasADi in the full-state symbols (the model's names, its definitions)."""
        if self._translator is None:
            from bondlift.core.expressions import TIME, symbol
            from bondlift.numerics.codegen import CasadiTranslator

            t, x, p = self._sx
            environment = {TIME: t}
            environment.update({symbol(n): x[i] for i, n in enumerate(self.full_state_names)})
            environment.update({symbol(n): p[i] for i, n in enumerate(self.parameter_names)})
            implicit = [*(s.unknown for s in self.system.dependent),
                        *(c.unknown for c in self.system.constraints)]
            environment.update({unknown: self._unknowns[i]
                                for i, unknown in enumerate(implicit)})
            translator = CasadiTranslator(environment)
            for variable, expression in self.system.definitions:
                translator.define(variable, expression)
            self._translator = translator
        return self._translator

    @cached_property
    def rhs(self) -> ca.Function:
        """``x' = F(t, x, p)`` of the integrated state."""
        return ca.Function("rhs", [self.t, self.x, self.p], [self.rhs_expression])

    @cached_property
    def jacobian(self) -> ca.Function:
        """``dF/dx (t, x, p)``."""
        return ca.Function("rhs_jacobian", [self.t, self.x, self.p],
                           [ca.jacobian(self.rhs_expression, self.x)])

    @cached_property
    def output_function(self) -> ca.Function:
        """Every output (:attr:`output_names`) of ``(t, x, p)``."""
        return ca.Function("outputs", [self.t, self.x, self.p], [self._outputs_expression])

    @cached_property
    def initial_state_function(self) -> ca.Function | None:
        """The initial integrated state of the parameters ``p``; ``None`` without states."""
        if not self.state_names:
            return None
        _, _, p = self._sx
        independent = list(self.partition.independent) if self.partition else \
            list(range(len(self.full_state_names)))
        return ca.Function("x0", [p], [self._initial_expression[independent]])

    @cached_property
    def _initial_full_state(self) -> ca.Function:
        _, _, p = self._sx
        return ca.Function("x0_full", [p], [self._initial_expression])

    @cached_property
    def _jacobian_function(self) -> ca.Function:
        t, x, p = self._sx
        return ca.Function("constraint_jacobian", [t, x, p], [self._constraint_jacobian])

    @cached_property
    def breakpoints(self) -> Breakpoints:
        """The switching times of the inputs of time alone, on any grid."""
        return Breakpoints(self.switching_function)

    # ------------------------------------------------------------------ pickling
    def __getstate__(self) -> dict[str, Any]:
        """The model as plain data: every expression in one CasADi serialization (their
        shared symbols stay shared), the equation system pickled apart (unpickled, with
        sympy, only when asked for), the functions made on demand that are worth keeping
        (native code, by file; single-point functions; not the mapped ones)."""
        serializer = ca.StringSerializer()
        expressions = [*self._sx, self._unknowns, self._initial_expression,
                       self._constraint_errors, self._constraint_jacobian, self.t, self.x,
                       self.p, self.full_state, self.dependent_values, self.rhs_expression,
                       self._outputs_expression, self._pivot_growth, self._pivot_loss]
        for expression in expressions:
            serializer.pack(expression)
        kept = {"subsets": {k: f for k, f in self._subsets.items() if _single_point(k)},
                "events": {k: f for k, f in self._events.items()
                           if k[0] == "monitor" or k[1] is None}}
        return {"expressions": serializer.encode(), "count": len(expressions),
                "system": self._system_blob if self._system is None else
                pickle.dumps(self._system, protocol=pickle.HIGHEST_PROTOCOL),
                "names": (self.full_state_names, self.parameter_names, self.state_names,
                          self.dependent_state_names, self.output_names),
                "facts": (self.name, self.parameter_units, self.parameter_bounds,
                          self.state_kinds),
                "defaults": self.defaults, "partition": self.partition,
                "pivots": self.pivots, "implicit": self._implicit,
                "prefer": self._prefer, "candidates": self._candidates,
                "native": self.native, "native_library": self.native_library,
                "native_expected": self.native_expected,
                "switching": self.switching_function,
                "kept": kept, "compile_time": self.compile_time}

    def __setstate__(self, state: dict[str, Any]) -> None:
        deserializer = ca.StringDeserializer(state["expressions"])
        (t, x, p, self._unknowns, self._initial_expression, self._constraint_errors,
         self._constraint_jacobian, self.t, self.x, self.p, self.full_state,
         self.dependent_values, self.rhs_expression, self._outputs_expression,
         self._pivot_growth, self._pivot_loss) = \
            [deserializer.unpack() for _ in range(state["count"])]
        self._sx = (t, x, p)
        self._system, self._system_blob, self._translator = None, state["system"], None
        (self.full_state_names, self.parameter_names, self.state_names,
         self.dependent_state_names, self.output_names) = state["names"]
        self.name, self.parameter_units, self.parameter_bounds, self.state_kinds = \
            state["facts"]
        self._parameter_index = {name: i for i, name in enumerate(self.parameter_names)}
        self.defaults, self.partition = state["defaults"], state["partition"]
        self.pivots, self._implicit = state["pivots"], state["implicit"]
        self._prefer, self._candidates = state["prefer"], state["candidates"]
        self.native, self.switching_function = state["native"], state["switching"]
        self.native_library = state["native_library"]
        self.native_expected = state["native_expected"]
        self.compile_time = state["compile_time"]
        self._caches()
        self._subsets.update(state["kept"]["subsets"])
        self._events.update(state["kept"]["events"])
        self.stored_functions = self.made_functions

    @property
    def made_functions(self) -> int:
        """How many functions made on demand would be pickled with the model (a stored
        model worth storing again has more than :attr:`stored_functions`)."""
        return sum(1 for key in self._subsets if _single_point(key)) + \
            sum(1 for key in self._events if key[0] == "monitor" or key[1] is None)

    def _native(self, requested: bool) -> NativeFunction | None:
        """The right-hand side as native code (:mod:`bondlift.numerics.native`), or None."""
        if not requested or compiler() is None:
            return None
        try:
            return native_function("bondlift_ode", self.x, [self.p, self.t],
                                   self.rhs_expression, ["x", "p", "t"])
        except (RuntimeError, OSError):  # no compiler, or no cache: the virtual machine works
            return None

    def _partition(self, parameters: np.ndarray | None = None) -> Partition | None:
        """Dependent momenta of the ideal constraints, chosen at the initial state of
        ``parameters`` (default: the compiled ones)."""
        parameters = self.defaults if parameters is None else parameters
        start = np.array(self._initial_full_state(parameters)).ravel()
        return partition_at(self._jacobian_at(start, parameters), start, self._candidates,
                            parameters, self._prefer)

    def _pivots(self, parameters: np.ndarray) -> tuple[tuple[int, ...] | None,
                                                       tuple[int, ...] | None]:
        """The LU pivot rows of the recovery and the implicit solve, chosen at the initial
        configuration of ``parameters`` (:func:`~bondlift.numerics.pivoting.choose_pivots`;
        ``None`` for a solve that is absent or singular there: a QR)."""
        if self._implicit is None and self.partition is None:
            return None, None
        start = np.array(self._initial_full_state(parameters)).ravel()
        recovery = choose_pivots(self._jacobian_at(start, parameters)[
            :, list(self.partition.dependent)]) if self.partition is not None else None
        implicit = choose_pivots(np.array(self._implicit(0.0, start, parameters)[0])) \
            if self._implicit is not None else None
        return recovery, implicit

    def choose_pivots(self, parameters: np.ndarray) -> tuple[tuple[int, ...] | None,
                                                             tuple[int, ...] | None]:
        """The implicit solves' pivot rows a compile for ``parameters`` would choose (with
        this model's partition): :attr:`pivots` where it would choose the same.

        Parameters
        ----------
        parameters
            A whole parameter vector (:meth:`parameter_vector`).
        """
        if self.pivots == (None, None):
            return None, None
        if self._implicit is None and self.partition is None:
            return None, None
        return self._pivots(parameters)

    def pivot_growth(self, times: np.ndarray, states: np.ndarray,
                     parameters: np.ndarray) -> np.ndarray:
        """The largest LU multiplier of the implicit solves at each of some states of a run.

        The pivot order is chosen once, at the initial configuration; the multipliers
        staying moderate (below :data:`~bondlift.numerics.pivoting.GROWTH_LIMIT`) is what
        makes it hold elsewhere. Where a raw multiplier is beyond that limit, the values
        are those counted only where the solve has lost precision
        (:func:`~bondlift.numerics.pivoting.lu_solve`). Zeros for a model
        solved without pivots (QR); ``inf`` where a solve is not finite (a zero pivot).

        Parameters
        ----------
        times, states
            :data:`~bondlift.numerics.pivoting.GROWTH_CHECKS` times (s) and integrated
            states there (shape (GROWTH_CHECKS, number of states)).
        parameters
            The parameter vector of the run.

        Returns
        -------
        numpy.ndarray
            Shape (GROWTH_CHECKS,).
        """
        if self.pivots == (None, None):
            return np.zeros(len(times))
        # the raw multipliers first (the elimination alone, cheap); where one is beyond
        # the limit, the count that asks the residual whether precision was lost
        growths = self._growth_at("pivot_growth", self._pivot_growth, times, states,
                                  parameters)
        if np.all(growths <= GROWTH_LIMIT):
            return growths
        return self._growth_at("pivot_loss", self._pivot_loss, times, states, parameters)

    def _growth_at(self, name: str, expression: Symbolic, times: np.ndarray,
                   states: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        key = (name, None)
        if key not in self._events:
            point = ca.Function(name, [self.t, self.x, self.p], [expression])
            # all the points in one call: through CasADi each call of native code costs
            # microseconds, more than the growth itself
            mapped = point.map(f"bondlift_{name}", "serial", GROWTH_CHECKS, [2], [])
            function = None
            if self.native is not None:
                try:
                    function = native_compiled(mapped)
                except (RuntimeError, OSError):  # the virtual machine works
                    function = None
            self._events[key] = function if function is not None else mapped
        values = at_points(self._events[key], times, parameters, states).ravel()
        return np.where(np.isnan(values), math.inf, values)  # (NaN: a zero pivot)

    def choose_partition(self, parameters: np.ndarray) -> Partition | None:
        """The coordinate partition a compile for ``parameters`` would choose.

        Parameters
        ----------
        parameters
            A whole parameter vector (:meth:`parameter_vector`).

        Returns
        -------
        Partition or None
            ``None`` without ideal constraints (or with nothing left to integrate).
        """
        if not self._candidates:
            return None
        return self._partition(parameters)

    def _jacobian_at(self, full_state: np.ndarray, parameters: np.ndarray) -> np.ndarray:
        """The constraint Jacobian ``dc/dx`` (full state) at t = 0 for a configuration."""
        return np.array(self._jacobian_function(0.0, full_state, parameters))

    def partition_condition(self, parameters: Mapping[str, float] | None = None) -> float:
        """Condition number of the partition's ``C_D`` at the initial configuration of
        ``parameters`` (another design of a study); 1.0 without a partition.

        The partition is chosen once, for the compiled defaults; a design far from them
        may make the recovered momenta ill-determined there.
        """
        if self.partition is None:
            return 1.0
        vector = self.parameter_vector(parameters)
        start = np.array(self._initial_full_state(vector)).ravel()
        return self.partition.condition_at(self._jacobian_at(start, vector))

    # ------------------------------------------------------------------ helpers
    def _parameter_expression(self, expression: sp.Expr, where: str) -> ca.SX:
        value = self.translator(expression)
        t, x, _ = self._sx
        if ca.depends_on(value, x) or ca.depends_on(value, t) or (
                self._unknowns.numel() and ca.depends_on(value, self._unknowns)):
            raise ModelError("must depend on parameters only", where)
        return value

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

    def states_of_kind(self, kind: str) -> list[str]:
        """The integrated (independent) states of one kind, in state-vector order.

        Parameters
        ----------
        kind
            ``"momentum"`` (of an I: N s, N m s, V s, ...), ``"displacement"`` (of a C:
            m, rad, m^3, ...) or ``"integrator"`` (a component's declared integrator).

        Returns
        -------
        list of str
            Their names, e.g. ``["j1.gap_x.q", "j1.gap_y.q"]`` for ``"displacement"``.
        """
        kinds = self.state_kinds
        if kind not in set(kinds.values()) | {"momentum", "displacement", "integrator"}:
            raise ModelError(f"unknown state kind {kind!r} (momentum, displacement or "
                             "integrator)", "kind")
        return [name for name in self.state_names if kinds[name] == kind]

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
            where = f"parameter {name!r}"
            if name not in self._parameter_index:
                raise ModelError(f"unknown parameter{did_you_mean(name, self.parameter_names)}",
                                 where)
            number = to_si(value, where, self.parameter_units.get(name)) \
                if isinstance(value, str) else value
            try:
                number = float(number)
            except (TypeError, ValueError):
                raise ModelError(f"must be a number (SI) or a quantity text such as "
                                 f"'80 N/m', got {str(value)[:40]!r}", where) from None
            if not math.isfinite(number):
                raise ModelError(f"must be finite, got {number!r}", where)
            if name in self.parameter_bounds:
                check_bound(number, *self.parameter_bounds[name], where)
            vector[self._parameter_index[name]] = number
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

    def _expressions(self, named: Sequence[tuple[str, str]], kind: str) -> Symbolic:
        """Expression texts in the model's names, in the integrated state ``(t, x, p)``."""
        from bondlift.core.expressions import TIME, parse_expression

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
            # the derivatives' repeated subexpressions merged: 15.6k -> 11.4k instructions
            # for the 2-stage exact lift's drive and pins (51k -> 38k for six stages), for
            # 0.1 s (0.5 s) once per compile, kept by the model store
            stacked: Symbolic = _merged(ca.vertcat(values, rates, curvatures))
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
        """A cached CVODES integrator over ``grid`` (relative to a start time if
        ``shifted``), see :func:`~bondlift.numerics.integrators.grid_integrator`."""
        key = (method, shifted, grid[0], grid[-1], len(grid), rtol, atol, max_steps, max_order)
        if key not in self._integrators:
            self._integrators[key] = grid_integrator(self._ode, method, grid, rtol, atol,
                                                     max_steps, shifted, max_order)
        return self._integrators[key]

    def step_integrator(self, method: str, rtol: float, atol: float,
                        max_steps: int, max_order: int | None = None,
                        fractions: tuple[float, ...] = (1.0,)) -> ca.Function:
        """A cached integrator from ``t0`` over a duration ``h`` (parameters
        ``[p, t0, h]``, states at ``fractions`` of ``h``), see
        :func:`~bondlift.numerics.integrators.duration_integrator`: locates events and
        resolves the motion between output points."""
        key = ("step", method, rtol, atol, max_steps, max_order, tuple(fractions))
        if key not in self._integrators:
            self._integrators[key] = duration_integrator(self._ode, method, rtol, atol,
                                                         max_steps, max_order,
                                                         tuple(fractions))
        return self._integrators[key]

    @cached_property
    def grid_solver(self) -> GridSolver | None:
        """CVODES driven directly over the native right-hand side
        (:mod:`bondlift.numerics.native_cvodes`), or ``None`` where runs use CasADi's."""
        return grid_solver(self.native_library, len(self.state_names), self._ode.sparse)

    @cached_property
    def _ode(self) -> OdeFunctions:
        sparse = len(self.state_names) > 60 and self.jacobian_sparsity < 0.2
        return OdeFunctions(self.t, self.x, self.p, self.rhs_expression, self.native, sparse)


def _merged(expression: Symbolic) -> Symbolic:
    """``expression`` with its repeated subexpressions merged (SX; MX as it is)."""
    return ca.cse(expression) if isinstance(expression, ca.SX) else expression


def _single_point(key: tuple) -> bool:
    # an output subset's key: the names alone (one point), or (names, count) (mapped)
    return not (len(key) == 2 and isinstance(key[0], tuple) and isinstance(key[1], int))


def compile_system(system: EquationSystem, reduce: bool = True,
                   prefer: Sequence[str] = (), jit: bool = False,
                   pivoting: bool = True) -> CompiledModel:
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
    pivoting
        Solve the implicit systems (the recovered momenta, the multipliers) by a symbolic
        LU in a pivot order chosen at the initial configuration, about twice as fast to
        evaluate as the QR (:mod:`bondlift.numerics.pivoting`); a run checks that the
        order still holds. ``False``: the sparse QR, which needs no pivots.
    """
    return CompiledModel(system, reduce, prefer, jit, pivoting)
