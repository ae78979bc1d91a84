"""Symbolic sparse LU with a static pivot order, for the implicit solves of a model.

The right-hand side of a model with ideal constraints solves two small linear systems at
every evaluation (:mod:`bondlift.numerics.implicit`): the dependent momenta from the
constraint block ``C_D`` and the multipliers from the implicit inertia ``A``. Written out
symbolically, Gaussian elimination costs about half the instructions of a Householder QR
(the 2-stage lift's right-hand side: 5051 -> 1922). It needs row exchanges to be stable;
they are chosen once, numerically, at a sample of the matrix (the initial configuration):
*threshold partial pivoting*, taking at each step the first remaining row (in the
matrix's own order) whose entry is at least :data:`PIVOT_THRESHOLD` of the largest in the
column, as sparse direct solvers do (UMFPACK's default threshold). At the sample every
multiplier is then at most ``1 / PIVOT_THRESHOLD`` in magnitude; elsewhere on the motion
the same order holds as long as the multipliers stay moderate, which
:func:`lu_solve` returns an expression for (the largest ``|l_ik|``), so a run can check
it (:data:`GROWTH_LIMIT`). Preferring the first acceptable row keeps the order the same
for nearby designs, where strict partial pivoting would flip it between rows of nearly
equal size (the symmetric stages of a lift).
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

PIVOT_THRESHOLD = 0.1  # a pivot is at least this fraction of its column's largest entry
SINGULAR_RATIO = 1e-12  # a pivot below this times the sample's largest entry: singular there
GROWTH_LIMIT = 1e8  # multipliers above this lose 8 digits or more: the order no longer holds
GROWTH_CHECKS = 9  # states of a run (spread over it, ends included) where it is checked
BACKWARD_LIMIT = 1e-10  # a solve's backward error above this: the order has lost precision


def choose_pivots(sample: np.ndarray) -> tuple[int, ...] | None:
    """The row order of a static-pivot LU of a matrix, chosen at a numeric sample of it.

    Parameters
    ----------
    sample
        The square matrix's values at one point (the initial configuration).

    Returns
    -------
    tuple of int or None
        Row ``order[k]`` of the matrix is the ``k``-th pivot row; ``None`` where the
        sample is singular or not finite (solve by QR instead).
    """
    work = np.array(sample, float)
    count = work.shape[0]
    if work.shape != (count, count) or not np.all(np.isfinite(work)):
        return None
    scale = float(np.abs(work).max()) if work.size else 0.0
    if scale == 0.0:
        return None if count else ()
    remaining, order = list(range(count)), []
    for k in range(count):
        column = np.abs(work[remaining, k])
        largest = float(column.max())
        if largest <= SINGULAR_RATIO * scale:
            return None
        position = int(np.argmax(column >= PIVOT_THRESHOLD * largest))
        pivot = remaining.pop(position)
        order.append(pivot)
        if remaining:
            factors = work[remaining, k] / work[pivot, k]
            work[remaining] -= np.outer(factors, work[pivot])
    return tuple(order)


def lu_solve(matrix: ca.SX, right: ca.SX, order: Sequence[int]) -> tuple[ca.SX, ca.SX]:
    """``matrix^-1 right`` by symbolic sparse Gaussian elimination in row order ``order``.

    Only structural non-zeros are eliminated, fill-in included, so the cost follows the
    sparsity. The pivots are those :func:`choose_pivots` chose.

    Parameters
    ----------
    matrix, right
        ``A`` (square, SX) and ``b`` (SX, any number of columns) of ``A z = b``.
    order
        The pivot rows in turn.

    Returns
    -------
    solution : casadi.SX
        ``z``, shaped like ``right``.
    growth : casadi.SX
        Two numbers. First the largest multiplier ``|l_ik|`` of the elimination (0 for a
        triangular system; ``inf`` where a multiplier or a pivot's inverse is not
        finite), cheap: the elimination without the right-hand side. Then the same
        counted only where the solve's backward error ``|A z - b| / (|A| |z| + |b|)``
        (largest entries) exceeds :data:`BACKWARD_LIMIT` (or the solution is not
        finite): else at most :data:`GROWTH_LIMIT`. Large multipliers lose precision only
        where the residual shows it (a pivot that vanishes with the entries it
        multiplies, as at a crank's dead centre, loses none); where the second is above
        :data:`GROWTH_LIMIT` the order has stopped being a safe one.
    """
    count = matrix.shape[0]
    rows: list[dict[int, ca.SX]] = [{} for _ in range(count)]
    column_starts, row_of = matrix.sparsity().get_ccs()
    for column in range(count):
        for k in range(column_starts[column], column_starts[column + 1]):
            entry = matrix.nz[k]
            if not entry.is_zero():
                rows[row_of[k]][column] = entry
    upper = [rows[i] for i in order]
    values = [right[i, :] for i in order]
    multipliers: list[ca.SX] = []
    for k in range(count):
        pivot_row = upper[k]
        pivot = pivot_row[k]
        for i in range(k + 1, count):
            if k not in upper[i]:
                continue
            factor = upper[i].pop(k) / pivot
            multipliers.append(factor)
            for column, value in pivot_row.items():
                if column != k:
                    upper[i][column] = upper[i][column] - factor * value \
                        if column in upper[i] else -factor * value
            values[i] = values[i] - factor * values[k]
    solution: list[ca.SX] = [ca.SX()] * count
    for i in reversed(range(count)):
        total = values[i]
        for column, value in upper[i].items():
            if column != i:
                total = total - value * solution[column]
        solution[i] = total / upper[i][i]
    solved = ca.vertcat(*solution)
    if not multipliers:
        return solved, ca.SX.zeros(2)
    factors = ca.vertcat(*multipliers)
    inverses = ca.vertcat(*[1 / upper[i][i] for i in range(count)])
    # finiteness by a sum of magnitudes (NaN or inf with any term) compared with inf:
    # fmax, which takes the largest entries, passes over a NaN, and CasADi simplifies
    # 0 * x to 0 (comparisons with NaN are false)
    eliminated = ca.sum1(ca.fabs(factors)) + ca.sum1(ca.fabs(inverses)) < ca.inf
    largest = ca.if_else(eliminated, ca.mmax(ca.fabs(factors)), ca.inf)
    finite = ca.logic_and(eliminated, ca.sum1(ca.fabs(ca.vec(solved))) < ca.inf)
    scale = ca.mmax(ca.fabs(matrix)) * ca.mmax(ca.fabs(solved)) + ca.mmax(ca.fabs(right))
    backward = ca.mmax(ca.fabs(ca.mtimes(matrix, solved) - right)) / scale
    precise = ca.logic_and(scale > 0, backward <= BACKWARD_LIMIT)  # (false for NaN)
    counted = ca.if_else(finite, ca.if_else(precise, ca.fmin(largest, GROWTH_LIMIT),
                                            largest), ca.inf)
    return solved, ca.vertcat(largest, counted)
