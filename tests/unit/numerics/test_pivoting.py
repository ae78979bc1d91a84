"""Unit tests of :mod:`bondlift.numerics.pivoting`: the static-pivot symbolic LU.

Notes
-----
References and tolerances, test by test:

- pivot choice: hand-made matrices whose threshold-pivoting order is known by
  construction (exact equality of the order); singular, non-finite and empty samples
  give ``None`` / ``()`` exactly.
- solution: against ``numpy.linalg.solve`` of the same numbers, relative 1e-12 (a
  well-conditioned random sparse matrix, condition below 1e3: both are backward stable,
  so they agree to a few hundred ulps).
- growth: at the sample every multiplier is at most ``1 / PIVOT_THRESHOLD`` (the
  threshold rule's bound, exact); where the chosen pivot shrinks to 1e-9 of the entry
  below it, the growth expression reads 1e9 (relative 1e-12), above ``GROWTH_LIMIT``,
  where the elimination's round-off shows in the residual, and at most the limit where
  the solution is exact (backward error 0); a zero pivot reads as not finite.
"""

import casadi as ca
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from bondlift.numerics.pivoting import (
    GROWTH_LIMIT,
    PIVOT_THRESHOLD,
    choose_pivots,
    lu_solve,
)


def test_identity_keeps_its_order():
    assert choose_pivots(np.eye(4)) == (0, 1, 2, 3)


def test_a_zero_pivot_is_exchanged():
    assert choose_pivots(np.array([[0.0, 1.0], [1.0, 0.0]])) == (1, 0)


def test_the_first_acceptable_row_is_kept_over_a_larger_one():
    # 0.2 >= 0.1 * 1.0: threshold pivoting keeps row 0 (strict partial pivoting would not)
    sample = np.array([[0.2, 1.0], [1.0, 3.0]])
    assert choose_pivots(sample) == (0, 1)
    # 0.05 < 0.1 * 1.0: too small, the rows are exchanged
    assert choose_pivots(np.array([[0.05, 1.0], [1.0, 3.0]])) == (1, 0)


@pytest.mark.parametrize("sample", [np.array([[1.0, 2.0], [2.0, 4.0]]), np.zeros((3, 3)),
                                    np.array([[1.0, np.nan], [0.0, 1.0]]),
                                    np.ones((2, 3))])
def test_singular_or_invalid_samples_choose_no_pivots(sample):
    assert choose_pivots(sample) is None


def test_an_empty_matrix_has_an_empty_order():
    assert choose_pivots(np.zeros((0, 0))) == ()


def _symbolic(values: np.ndarray) -> tuple[ca.SX, ca.SX, np.ndarray]:
    """A matrix of symbols with the sparsity of ``values``, and those symbols' values."""
    columns, rows = np.nonzero(values.T)  # column by column: CasADi's order of non-zeros
    symbols = ca.SX.sym("a", len(rows))
    matrix = ca.SX(ca.Sparsity.triplet(*values.shape, rows.tolist(), columns.tolist()),
                   symbols)
    return matrix, symbols, values[rows, columns]


@st.composite
def sparse_systems(draw) -> tuple[np.ndarray, np.ndarray]:
    """A sparse nonsingular ``A`` (a dominant entry in every row and column) and ``B``."""
    size = draw(st.integers(1, 8))
    entries = draw(hnp.arrays(float, (size, size), elements=st.floats(-2.0, 2.0)))
    kept = draw(hnp.arrays(bool, (size, size)))
    values = np.where(kept, entries, 0.0)
    placement = draw(st.permutations(range(size)))
    values[np.arange(size), placement] = draw(
        hnp.arrays(float, size, elements=st.floats(3.0, 4.0)))
    right = draw(hnp.arrays(float, (size, 2), elements=st.floats(-1.0, 1.0)))
    return values, right


@settings(max_examples=60, deadline=None)
@given(system=sparse_systems())
def test_the_solution_matches_numpy(system):
    values, right = system
    assume(np.linalg.cond(values) < 1e3)
    size = len(values)
    matrix, symbols, numbers = _symbolic(values)
    order = choose_pivots(values)
    assert order is not None and sorted(order) == list(range(size))
    solution, growth = lu_solve(matrix, ca.SX(right), order)
    evaluate = ca.Function("solve", [symbols], [solution, growth])
    found, largest = (np.array(v) for v in evaluate(numbers))
    expected = np.linalg.solve(values, right)
    assert np.allclose(found, expected, rtol=1e-12, atol=1e-12 * max(np.abs(expected).max(), 1))
    assert np.all(largest <= 1.0 / PIVOT_THRESHOLD)  # raw, and counted


def _growth_at(e_value: float, right: tuple[float, float]) -> tuple[np.ndarray, float]:
    """Solution and growth of [[e, 1], [1, 2]] z = right, pivots chosen at e = 1."""
    e = ca.SX.sym("e")
    matrix = ca.vertcat(ca.horzcat(e, 1.0), ca.horzcat(1.0, 2.0))
    order = choose_pivots(np.array([[1.0, 1.0], [1.0, 2.0]]))
    assert order == (0, 1)
    solution, growth = lu_solve(matrix, ca.SX(np.array([[right[0]], [right[1]]])), order)
    found, largest = (np.array(v) for v in ca.Function("solve", [e], [solution, growth])(
        e_value))
    return found, largest.ravel()[1]  # (counted where precision was lost)


def test_growth_shows_a_pivot_order_that_no_longer_holds():
    # multiplier 1/e = 1e9, and the elimination's round-off shows in the residual
    found, largest = _growth_at(1e-9, (1.0, 3.7))
    assert largest == pytest.approx(1e9, rel=1e-12)
    assert largest > GROWTH_LIMIT
    assert np.all(np.isfinite(found))


def test_large_multipliers_that_lose_nothing_are_not_counted():
    # the same multiplier, but z = (0, 1) is exact: the backward error is 0, so the
    # growth reads at most the limit (a crank's dead centre, where the vanishing pivot
    # multiplies momenta consistent with it)
    found, largest = _growth_at(1e-9, (1.0, 2.0))
    assert np.array_equal(found.ravel(), [0.0, 1.0])
    assert largest == GROWTH_LIMIT


def test_a_zero_pivot_reads_as_not_finite():
    found, largest = _growth_at(0.0, (1.0, 3.7))
    assert not np.isfinite(largest)


def test_a_solve_that_is_not_finite_reads_as_not_finite():
    # fmax passes over a NaN: the growth must not (a zero pivot met as 0/0, or NaN entries)
    a = ca.SX.sym("a")
    matrix = ca.vertcat(ca.horzcat(2.0, 1.0, 0.0), ca.horzcat(1.0, a, 1.0),
                        ca.horzcat(0.0, 1.0, 3.0))
    order = choose_pivots(np.array([[2.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 3.0]]))
    solution, growth = lu_solve(matrix, ca.SX(np.ones((3, 1))), order)
    evaluate = ca.Function("solve", [a], [solution, growth])
    for value in (np.nan, 0.5):  # NaN entry; a = 0.5 makes the second pivot exactly 0
        found, largest = (np.array(v) for v in evaluate(value))
        assert not np.all(np.isfinite(found)) and np.all(largest == np.inf)  # both
    found, largest = (np.array(v) for v in evaluate(3.0))
    assert np.all(np.isfinite(found)) and np.all(largest <= 1.0 / PIVOT_THRESHOLD)
