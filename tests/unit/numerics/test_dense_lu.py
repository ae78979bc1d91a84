"""The dense LU in C shared by the native CVODES driver and the FMU (``numerics/dense_lu.c``).

Compiled with a small harness and called through ctypes. Reference: numpy's
``linalg.solve`` (LAPACK), and the solve's backward error ``|A x - b| / (|A| |x| + |b|)``,
which partial pivoting keeps at round-off for any non-singular matrix.
"""

from __future__ import annotations

import ctypes
import subprocess

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from bondlift.fmu.c_solver import SOLVER_SOURCE
from bondlift.numerics.native import compiler
from bondlift.numerics.native_cvodes import c_source

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")

HARNESS = r"""
int lu_solve(int n, double *a, double *b, int *pivot) {
    int singular = bl_lu(n, a, pivot);
    if (!singular) bl_lu_solve(n, a, pivot, b);
    return singular;
}
"""
_D = ctypes.POINTER(ctypes.c_double)


@pytest.fixture(scope="module")
def solve(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dense_lu")
    source, library = folder / "lu.c", folder / "lu.so"
    source.write_text(c_source("dense_lu.c") + HARNESS)
    subprocess.run([compiler(), "-O1", "-fPIC", "-shared", str(source), "-o", str(library),
                    "-lm"], check=True, capture_output=True)
    entry = ctypes.CDLL(str(library)).lu_solve

    def solved(matrix: np.ndarray, right: np.ndarray) -> tuple[int, np.ndarray, np.ndarray]:
        n = len(right)
        factors = np.asfortranarray(matrix, float).ravel(order="F").copy()
        x = np.array(right, float)
        pivot = (ctypes.c_int * n)()
        flag = entry(n, factors.ctypes.data_as(_D), x.ctypes.data_as(_D), pivot)
        return flag, x, np.array(pivot)

    return solved


def test_a_later_pivot_that_moves_a_row_is_solved_right(solve):
    # pivots 7 (row 2) then a second interchange: the order the old substitution got
    # wrong ([-1.19, 6.24, -3.86] for the solution [-1/3, 2/3, 0])
    matrix = np.array([[1.0, 2, 3], [4, 5, 6], [7, 8, 10]])
    right = np.array([1.0, 2, 3])
    flag, x, pivot = solve(matrix, right)
    assert flag == 0 and pivot[0] == 2 and pivot[1] != 1
    np.testing.assert_allclose(x, np.linalg.solve(matrix, right), atol=1e-14)


def test_the_fmu_embeds_the_same_lu():
    assert c_source("dense_lu.c") in SOLVER_SOURCE


def test_a_zero_or_non_finite_pivot_is_named_by_its_step(solve):
    assert solve(np.array([[1.0, 2], [2, 4]]), np.ones(2))[0] == 2
    assert solve(np.array([[np.nan, 1.0], [1, 1]]), np.ones(2))[0] == 1


@settings(max_examples=200, deadline=None)
@given(st.integers(1, 8).flatmap(lambda n: st.tuples(
    arrays(float, (n, n), elements=st.floats(-10, 10, allow_subnormal=False)),
    arrays(float, n, elements=st.floats(-10, 10, allow_subnormal=False)))))
def test_any_regular_matrix_is_solved_to_round_off(solve, system):
    matrix, right = system
    if not np.isfinite(np.linalg.cond(matrix)) or np.linalg.cond(matrix) > 1e12:
        return  # singular in floating point: no solution to compare
    flag, x, _ = solve(matrix, right)
    assert flag == 0
    scale = np.abs(matrix).max() * np.abs(x).max() + np.abs(right).max()
    assert np.abs(matrix @ x - right).max() <= 1e-12 * scale * len(right)
