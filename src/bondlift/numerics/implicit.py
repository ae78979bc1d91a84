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
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from bondlift.errors import ModelError
from bondlift.numerics.partition import Partition, choose_partition
from bondlift.numerics.pivoting import lu_solve
from bondlift.numerics.symbolic import Symbolic

if TYPE_CHECKING:  # sympy loads where a model is compiled, not where a stored one runs
    from bondlift.core.equations import EquationSystem
    from bondlift.numerics.codegen import CasadiTranslator


def linear_solve(matrix: Symbolic, right: Symbolic, symbolic: bool,
                 order: Sequence[int] | None = None) -> tuple[Symbolic, Symbolic]:
    """``matrix^-1 right``: a symbolic LU in static pivots, else a sparse QR.

    With ``order`` (:func:`~bondlift.numerics.pivoting.choose_pivots`) the solve is a
    symbolic Gaussian elimination, about half the instructions of the QR; without, the
    symbolic sparse Householder QR, stable without pivoting, its cost set by the
    sparsity; for MX the numeric sparse QR runs at run time.

    Parameters
    ----------
    matrix, right
        ``A`` (square) and ``b`` of ``A z = b``, SX when ``symbolic``, else MX.
    symbolic
        Factorise symbolically (SX) rather than at run time (MX).
    order
        The LU's pivot rows, or ``None`` for the QR.

    Returns
    -------
    solution
        ``z``.
    growth
        The LU's largest multiplier, raw and counted where precision was lost (two
        numbers, :func:`~bondlift.numerics.pivoting.lu_solve`); zeros for the QR, which
        needs no pivots.
    """
    if not symbolic:
        return ca.solve(matrix, right, "qr"), ca.MX.zeros(2)
    if order is not None:
        return lu_solve(matrix, right, order)
    # (the sparse Householder QR's values are accurate, but CasADi differentiates it
    # wrongly where a subdiagonal entry is exactly zero: 0 instead of 0.1875 for
    # [[1, .5], [s, 2]] at s = 0, so a linearisation exactly at a crank's dead centre is
    # 3.5e-2 off; casadi.solve differentiates right there but its Gram-Schmidt QR lost
    # 1e-8 relative on the 3-stage lift: the values matter more, and the LU is the default)
    return ca.qr_solve(right, *ca.qr_sparse(matrix)), ca.SX.zeros(2)


def constraint_errors(system: EquationSystem, translator: CasadiTranslator) -> ca.SX:
    """``c(x, t) - r(t)`` of every ideal constraint (SX in the full state).

    Parameters
    ----------
    system
        The equations whose constraints are evaluated.
    translator
        Sympy to CasADi translation, holding the symbols of ``t``, ``x`` and ``p``.
    """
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

    Parameters
    ----------
    system
        The equations: dependent storage, constraints and Baumgarte rate.
    translator
        Sympy to CasADi translation, holding the symbols of ``t``, ``x`` and ``p``.
    t, x
        Symbols of time (s) and the full state.
    unknowns
        Symbols ``z`` of the unknown efforts and flows.
    rates
        ``x' = F(t, x, p, z)``.
    errors, jacobian
        Constraint errors ``c - r`` (:func:`constraint_errors`) and their Jacobian in ``x``.

    Raises
    ------
    ModelError
        The rates are nonlinear in the unknowns, or the energy variables or constraint
        flows depend on them: they cannot be eliminated.
    """
    if unknowns.numel() == 0:
        return ca.SX(0, 0), ca.SX(0, 1)
    where = f"model {system.name!r}"
    names = ", ".join([*(s.element for s in system.dependent),
                       *(c.element for c in system.constraints)])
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
    """The states the constraint errors are affine in, jointly (the momenta).

    Parameters
    ----------
    jacobian
        Jacobian of the constraint errors in the full state.
    x
        Symbols of the full state.
    """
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
    """The partition chosen at the configuration ``start``, recorded in it.

    Parameters
    ----------
    jacobian_at
        The constraint Jacobian at ``start`` (a row per constraint, a column per state).
    start
        The full state (SI) the partition is chosen at.
    candidates
        Indices of the momenta the constraints are affine in (:func:`affine_momenta`).
    parameters
        Parameter values (SI) the partition is chosen for.
    prefer
        Indices to keep independent where possible.

    Returns
    -------
    Partition or None
        ``None`` where nothing would be left to integrate.
    """
    # momenta given a non-zero initial value stay independent where possible: a recovered
    # one would silently lose it
    moving = [j for j in candidates if start[j] != 0.0]
    partition = choose_partition(jacobian_at, candidates, len(start), [*prefer, *moving])
    if partition is None or not partition.independent:
        return None  # nothing left to integrate: keep the multipliers instead
    return partition.chosen_at(start, parameters)


def recovered_state(t: ca.SX, x: ca.SX, p: ca.SX, errors: ca.SX, jacobian: ca.SX,
                    partition: Partition, reduced: tuple, symbolic: bool,
                    order: Sequence[int] | None = None) -> tuple[Symbolic, Symbolic]:
    """The full state in the integrated one: dependent momenta recovered exactly.

    The constraint errors are affine in the dependent states, ``e = C_D x_D + e(x_I, 0)``,
    so ``x_D = -C_D^{-1} e(x_I, 0)`` holds every constraint to round-off.

    Parameters
    ----------
    t, x, p
        Symbols of time (s), the full state and the parameters.
    errors, jacobian
        Constraint errors and their Jacobian in ``x``.
    partition
        Which momenta are integrated and which recovered.
    reduced
        ``(t, x_I, p)``, the symbols of the integrated system.
    symbolic
        Solve for the dependent momenta symbolically (SX) or at run time (MX).
    order
        Pivot rows of ``C_D`` for a symbolic LU (:func:`linear_solve`), or ``None``.

    Returns
    -------
    full_state
        The full state in ``reduced``.
    growth
        The solve's largest LU multiplier, as :func:`linear_solve` gives it.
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
    recovered, growth = linear_solve(block, -offset, symbolic, order)
    return embedded + ca.mtimes(selection(dependent), recovered), growth
