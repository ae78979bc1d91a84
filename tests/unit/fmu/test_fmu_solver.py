"""The FMU's C numerics on their own: RODAS4's order and the least-squares step.

The C of :mod:`bondlift.fmu.c_solver` is compiled with a few exported test entry points
and called through ctypes. RODAS4 is checked on the Prothero-Robinson problem
``y' = lam (y - cos t) - sin t`` (solution ``cos t`` from ``y(0) = 1``), whose rates
depend on time (the ``f_t`` terms), against its closed form; the least-squares and
minimum-norm solutions against numpy's ``lstsq``.
"""

import ctypes
import math
import subprocess

import numpy as np
import pytest

from bondlift.fmu.c_solver import SOLVER_SOURCE
from bondlift.numerics.native import compiler

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler")

HARNESS = r"""
static int prothero(void *context, double t, const double *y, double *f) {
    double lam = *(const double *)context;
    f[0] = lam * (y[0] - cos(t)) - sin(t);
    return 0;
}

/* fixed steps of size h from y(0) = 1 up to steps * h; returns y and the last error */
double rodas_fixed(double lam, double h, int steps, double *error) {
    double y = 1.0, y1, f0, jac = lam, ft, work[16];
    int pivot[1];
    for (int k = 0; k < steps; ++k) {
        double t = k * h;
        prothero(&lam, t, &y, &f0);
        ft = lam * sin(t) - cos(t);
        bl_rodas4_step(1, prothero, &lam, t, h, &y, &f0, &jac, &ft, 1.0, 1.0, &y1, error,
                       work, pivot);
        y = y1;
    }
    return y;
}

int lstsq(int m, int n, double *a, double *b, double *x, double *work) {
    return bl_lstsq(m, n, a, b, x, work);
}
"""


@pytest.fixture(scope="module")
def solver(tmp_path_factory):
    folder = tmp_path_factory.mktemp("solver")
    source = folder / "solver.c"
    source.write_text(SOLVER_SOURCE + HARNESS)
    library = folder / "solver.so"
    subprocess.run([compiler(), "-O1", "-fPIC", "-shared", str(source), "-o", str(library),
                    "-lm"], check=True, capture_output=True)
    loaded = ctypes.CDLL(str(library))
    loaded.rodas_fixed.restype = ctypes.c_double
    loaded.rodas_fixed.argtypes = [ctypes.c_double, ctypes.c_double, ctypes.c_int,
                                   ctypes.POINTER(ctypes.c_double)]
    return loaded


def rodas_error(solver, lam, steps, end=1.0):
    estimate = ctypes.c_double()
    y = solver.rodas_fixed(lam, end / steps, steps, ctypes.byref(estimate))
    return abs(y - math.cos(end))


def test_rodas4_converges_with_order_four(solver):
    # non-stiff (lam = -1): halving the step divides the error by 2^4 = 16
    errors = [rodas_error(solver, -1.0, steps) for steps in (10, 20, 40)]
    orders = [math.log2(a / b) for a, b in zip(errors[:-1], errors[1:], strict=True)]
    assert all(3.8 < order < 4.3 for order in orders), (errors, orders)


def test_rodas4_is_accurate_on_a_stiff_time_dependent_problem(solver):
    # lam = -1e6: L-stable and stiffly accurate, the error stays tiny at h = 0.1
    assert rodas_error(solver, -1e6, 10) < 1e-9


def test_the_error_estimate_is_of_the_step_s_size(solver):
    estimate = ctypes.c_double()
    solver.rodas_fixed(-1.0, 0.1, 1, ctypes.byref(estimate))
    local = abs(solver.rodas_fixed(-1.0, 0.1, 1, ctypes.byref(ctypes.c_double()))
                - math.cos(0.1))
    # the embedded order-3 solution's difference bounds the order-4 local error
    assert local < estimate.value < 1e-4


@pytest.mark.parametrize("shape", [(5, 3), (3, 3), (2, 4)])
def test_least_squares_and_minimum_norm_solutions_match_numpy(solver, shape):
    m, n = shape
    # a fixed, well-conditioned matrix (Hilbert-like plus a diagonal), and a right side
    a = np.array([[1.0 / (i + j + 1) + (i == j) for j in range(n)] for i in range(m)])
    b = np.array([math.sin(i + 1.0) for i in range(m)])
    expected, *_ = np.linalg.lstsq(a, b, rcond=None)
    matrix = np.asfortranarray(a).ravel(order="F").copy()
    right, x = b.copy(), np.zeros(n)
    work = np.zeros(m * n + m + n)
    pointer = ctypes.POINTER(ctypes.c_double)
    status = solver.lstsq(m, n, matrix.ctypes.data_as(pointer), right.ctypes.data_as(pointer),
                          x.ctypes.data_as(pointer), work.ctypes.data_as(pointer))
    assert status == 0
    np.testing.assert_allclose(x, expected, rtol=1e-12, atol=1e-14)


def test_a_rank_deficient_matrix_is_refused(solver):
    a = np.array([[1.0, 2.0], [2.0, 4.0], [3.0, 6.0]]).ravel(order="F").copy()
    b, x, work = np.ones(3), np.zeros(2), np.zeros(11)
    pointer = ctypes.POINTER(ctypes.c_double)
    assert solver.lstsq(3, 2, a.ctypes.data_as(pointer), b.ctypes.data_as(pointer),
                        x.ctypes.data_as(pointer), work.ctypes.data_as(pointer)) == 1
