"""The CasADi functions an FMU is compiled from, all of ``(t, x, p, u)``.

The right-hand side of a :class:`~bondlift.numerics.compiled.CompiledModel` already
holds the exact formulation's implicit part: the multipliers of the ideal constraints
and the dependent storage are the symbolic sparse-QR solution of ``A(t, x, p) z =
b(t, x, p)`` (:mod:`bondlift.numerics.implicit`), and the dependent momenta of a
coordinate partition are recovered inside it (:mod:`bondlift.numerics.partition`). The
FMU's functions call the compiled model's own functions, so their C is generated from
the same expressions bondlift integrates.

Inputs ``u`` enter as the linearisation defines them
(:class:`~bondlift.numerics.linear.LinearInput`): a parameter input moves its
parameters (``p + scale u``), a rate input adds ``scale u`` to one state's rate.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from bondlift.errors import ModelError
from bondlift.fmu.interface import ExportedModel


@dataclass(frozen=True)
class ModelFunctions:
    """The generated functions of one FMU and the sizes the wrapper needs.

    Attributes
    ----------
    functions
        ``bl_rhs`` (rates), ``bl_jac`` (their Jacobian in x, dense, and in t),
        ``bl_out`` (outputs), ``bl_x0`` (the model's initial state), ``bl_eq`` (balanced rates
        and their Jacobian in the free states) and ``bl_ind`` (event indicators: the
        switching functions of time alone, then the stop events) and ``bl_dir``
        (directional derivatives of the rates and outputs in the states and inputs).
    outputs
        Names of the outputs ``bl_out`` returns (those that are not states).
    switches
        Number of event indicators that are switching functions of time alone (the
        first ones); the stop events follow.
    stops
        Direction of each stop event's indicator (``-1`` falling, ``+1`` rising, ``0``
        both).
    free
        Indices of the equilibrium's free states.
    balanced
        Number of balanced rates.
    """

    functions: tuple[ca.Function, ...]
    outputs: tuple[str, ...]
    switches: int
    stops: tuple[int, ...]
    free: tuple[int, ...]
    balanced: int


def model_functions(exported: ExportedModel) -> ModelFunctions:
    """The functions of ``exported`` for code generation.

    Parameters
    ----------
    exported
        The model and what its FMU exposes.

    Raises
    ------
    ModelError
        The model solves its implicit part numerically at run time (more than
        :data:`~bondlift.numerics.compiled.SYMBOLIC_SOLVE_LIMIT` unknowns): CasADi
        generates no C for that.
    """
    model = exported.model
    if not isinstance(model.x, ca.SX):
        raise ModelError("the model's implicit part is solved numerically at run time (too "
                         "many constraints and dependent storage for a symbolic solve); an "
                         "FMU cannot be generated for it", f"FMU of {exported.name!r}")
    nx, n_p, nu = len(model.state_names), len(model.parameter_names), len(exported.inputs)
    t, x = ca.SX.sym("t"), ca.SX.sym("x", nx)
    p, u = ca.SX.sym("p", n_p), ca.SX.sym("u", nu)
    moves, adds = np.zeros((n_p, nu)), np.zeros((nx, nu))
    for column, record in enumerate(exported.inputs):
        for name in record.parameters:
            moves[model.parameter_names.index(name), column] += record.scale
        if record.state is not None:
            adds[model.state_names.index(record.state), column] += record.scale
    moved = p + ca.mtimes(ca.DM(moves), u)
    rates = model.rhs(t, x, moved) + ca.mtimes(ca.DM(adds), u)
    arguments, names = [t, x, p, u], ["t", "x", "p", "u"]

    def function(name: str, outputs: list) -> ca.Function:
        return ca.Function(name, arguments, [ca.densify(o) for o in outputs], names,
                           [f"o{k}" for k in range(len(outputs))])

    listed = tuple(o for o in exported.outputs if o not in model.state_names)
    values = model.output_function(t, x, moved)
    outputs = ca.vertcat(*[values[model.output_names.index(o)] for o in listed]) \
        if listed else ca.SX(0, 1)
    # inputs given at the start are part of it: the start is at rest for them too (a
    # payload held, a shifted reference where the lift starts)
    initial = model.initial_state_function(moved) \
        if model.initial_state_function is not None else ca.SX.zeros(nx)
    free, balanced, held = _equilibrium_rows(exported, moved)
    residual = model.rhs(t, x, held)[list(balanced)] + \
        ca.mtimes(ca.DM(adds[list(balanced), :]), u) if balanced else ca.SX(0, 1)
    jacobian = ca.jacobian(residual, x)[:, list(free)] if balanced and free else \
        ca.SX(len(balanced), len(free))
    switching = model.switching_function
    switches = switching(t, moved) if switching is not None else ca.SX(0, 1)
    stops = model.event_function(exported.stops)(t, x, moved) if exported.stops \
        else ca.SX(0, 1)
    indicators = ca.vertcat(switches, stops)
    functions = (
        function("bl_rhs", [rates]),
        function("bl_jac", [ca.jacobian(rates, x), ca.jacobian(rates, t)]),
        function("bl_out", [outputs]),
        function("bl_x0", [initial]),
        function("bl_eq", [residual, jacobian]),
        function("bl_ind", [indicators]),
        _directional(arguments, rates, outputs, nx, nu),
    )
    return ModelFunctions(functions, listed, int(switches.numel()),
                          tuple(e.direction for e in exported.stops), free, len(balanced))


def _directional(arguments: list, rates: ca.SX, outputs: ca.SX, nx: int,
                 nu: int) -> ca.Function:
    """``bl_dir(t, x, p, u, dx, du)``: the rates' and outputs' derivatives along ``(dx, du)``
    (forward mode, for ``fmi2GetDirectionalDerivative``)."""
    t, x, p, u = arguments
    seed_x, seed_u = ca.SX.sym("dx", nx), ca.SX.sym("du", nu)
    known, seed = ca.vertcat(x, u), ca.vertcat(seed_x, seed_u)
    return ca.Function("bl_dir", [t, x, p, u, seed_x, seed_u],
                       [ca.densify(ca.jtimes(rates, known, seed)),
                        ca.densify(ca.jtimes(outputs, known, seed))],
                       ["t", "x", "p", "u", "dx", "du"], ["o0", "o1"])


def _equilibrium_rows(exported: ExportedModel, moved: ca.SX,
                      ) -> tuple[tuple[int, ...], tuple[int, ...], ca.SX]:
    """Free and balanced state indices, and the parameters that hold for the equilibrium."""
    model, equilibrium = exported.model, exported.equilibrium
    if equilibrium is None or not equilibrium.free:
        return (), (), moved
    index = {name: i for i, name in enumerate(model.state_names)}
    held = ca.SX(moved)
    for name, value in equilibrium.parameters.items():
        held[model.parameter_names.index(name)] = float(value)
    return (tuple(index[n] for n in equilibrium.free),
            tuple(index[n] for n in equilibrium.balanced), held)
