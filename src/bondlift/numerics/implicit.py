"""The implicit part of the equation contract: multipliers, dependent storage, partition.

An :class:`~bondlift.core.equations.EquationSystem` gives ``x' = F(t, x, p, z)`` affine
in the unknowns ``z``: the efforts or flows of storage in derivative causality and the
multipliers of ideal constraints. This module writes the linear system
``A(t, x, p) z = b(t, x, p)`` that determines them, solves it symbolically, and
partitions the momenta of ideally constrained bodies into independent (integrated) and
dependent (recovered exactly from the constraints) ones.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from bondlift.core.equations import EquationSystem
from bondlift.errors import ModelError
from bondlift.numerics.codegen import CasadiTranslator
from bondlift.numerics.partition import Partition, choose_partition


def linear_solve(matrix: ca.SX | ca.MX, right: ca.SX | ca.MX, symbolic: bool) -> ca.SX | ca.MX:
    """``matrix^-1 right``: a symbolic sparse Householder QR (stable without pivoting, its
    cost set by the sparsity) or, for MX, a numeric sparse QR at run time."""
    if not symbolic:
        return ca.solve(matrix, right, "qr")
    return ca.qr_solve(right, *ca.qr_sparse(matrix))


def constraint_errors(system: EquationSystem, translator: CasadiTranslator) -> ca.SX:
    """``c(x, t) - r(t)`` of every ideal constraint (SX in the full state)."""
    return ca.vertcat(*[translator(c.flow) - translator(c.target) for c in system.constraints])


def implicit_system(system: EquationSystem, translator: CasadiTranslator, t: ca.SX, x: ca.SX,
                    unknowns: ca.SX, rates: ca.SX, errors: ca.SX,
                    jacobian: ca.SX) -> tuple[ca.SX, ca.SX]:
    """``A z = b`` for the unknown efforts/flows of dependent storage and ideal constraints.

    ``x' = F(x, z)`` is affine in the unknowns ``z``. A storage element in derivative
    causality gives ``z_k = dP_k/dt = J_P x' + P_t`` (its energy variable ``P_k(x, t)``);
    an ideal constraint with flow ``c(x, t)`` and target ``r(t)`` gives
    ``J_c x' + c_t - r_t = -a (c - r)`` (Baumgarte rate ``a``). Substituting
    ``x' = F(x, 0) + F_z z`` makes one linear system in ``z`` (the implicit inertia of the
    rigid couplings). Returns ``A`` and ``b``.

    Raises
    ------
    ModelError
        The rates are nonlinear in the unknowns, or the energy variables or constraint
        flows depend on them: they cannot be eliminated.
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
    for k, storage in enumerate(system.dependent):
        integral = translator(storage.integral)
        sensitivity = ca.jacobian(integral, x)
        unit = ca.SX.zeros(1, unknowns.numel())
        unit[k] = 1
        rows.append(unit - ca.mtimes(sensitivity, coupling))
        right.append(ca.mtimes(sensitivity, free_rates) + ca.jacobian(integral, t))
    for k in range(len(system.constraints)):
        sensitivity = jacobian[k, :]
        rows.append(ca.mtimes(sensitivity, coupling))
        right.append(-(ca.mtimes(sensitivity, free_rates) + ca.jacobian(errors[k], t)
                       + system.stabilization * errors[k]))
    dependencies = ca.vertcat(*[translator(s.integral) for s in system.dependent]) \
        if system.dependent else ca.SX(0, 1)
    if ca.depends_on(dependencies, unknowns) or ca.depends_on(ca.vertcat(*right), unknowns):
        raise ModelError(f"the energy variables or constraint flows of {names} depend on "
                         "the unknown efforts/flows themselves; this cannot be eliminated",
                         where)
    return ca.vertcat(*rows), ca.vertcat(*right)


def affine_momenta(jacobian: ca.SX, x: ca.SX) -> list[int]:
    """The states the constraint errors are affine in, jointly (the momenta)."""
    candidates = [j for j in range(x.numel()) if jacobian[:, j].nnz()
                  and not ca.depends_on(jacobian[:, j], x[j])]
    while True:
        block = jacobian[:, candidates]
        kept = [j for j in candidates if not ca.depends_on(block, x[j])]
        if kept == candidates:
            return candidates
        candidates = kept


def partition_at(jacobian_at: np.ndarray, start: np.ndarray, candidates: Sequence[int],
                 parameters: np.ndarray, prefer: Sequence[int]) -> Partition | None:
    """The partition chosen at the configuration ``start`` (full state, SI) for
    ``parameters``, recorded in it; ``None`` where nothing would be left to integrate."""
    # momenta given a non-zero initial value stay independent where possible: a recovered
    # one would silently lose it
    moving = [j for j in candidates if start[j] != 0.0]
    partition = choose_partition(jacobian_at, candidates, len(start), [*prefer, *moving])
    if partition is None or not partition.independent:
        return None  # nothing left to integrate: keep the multipliers instead
    return partition.chosen_at(start, parameters)


def recovered_state(t: ca.SX, x: ca.SX, p: ca.SX, errors: ca.SX, jacobian: ca.SX,
                    partition: Partition, reduced: tuple, symbolic: bool) -> ca.SX | ca.MX:
    """The full state in the integrated one: dependent momenta recovered exactly.

    The constraint errors are affine in the dependent states, ``e = C_D x_D + e(x_I, 0)``,
    so ``x_D = -C_D^{-1} e(x_I, 0)`` holds every constraint to round-off. ``reduced`` is
    ``(t, x_I, p)``, the symbols of the integrated system.
    """
    independent, dependent = list(partition.independent), list(partition.dependent)
    count = x.numel()

    def selection(columns: list[int]) -> ca.DM:
        pattern = ca.Sparsity.triplet(count, len(columns), columns, list(range(len(columns))))
        return ca.DM(pattern, 1.0)

    parts = ca.Function("partition", [t, x, p], [jacobian[:, dependent], errors])
    reduced_t, reduced_x, reduced_p = reduced
    embedded = ca.mtimes(selection(independent), reduced_x)
    block, offset = parts(reduced_t, embedded, reduced_p)
    recovered = linear_solve(block, -offset, symbolic)
    return embedded + ca.mtimes(selection(dependent), recovered)
