"""CVODES Adams' global error follows its tolerance (numerics/integrators.py).

Reference: the closed-form step response of a mass-spring-damper (test_simulate_overhead).
With CVODES' default corrector coefficient (0.1) the functional iteration's remainder,
of the same sign step after step, made the error 6.6 times rtol * F0/K at rtol 1e-7 and
11.5 times at 1e-8; iterated to 0.01 it is 2.2 to 3.9 times from 1e-5 to 1e-9.
"""

import numpy as np
import pytest
from test_simulate_overhead import F0, K, displacement, msd

from bondlift import simulate
from bondlift.numerics.integrators import ADAMS_CORRECTOR_COEFFICIENT, solver_options


def test_the_adams_corrector_is_iterated_below_the_cvodes_default():
    options = solver_options("adams", 1e-6, 1e-8, 1000, None, False)
    assert options["nonlin_conv_coeff"] == ADAMS_CORRECTOR_COEFFICIENT < 0.1
    assert "nonlin_conv_coeff" not in solver_options("cvodes", 1e-6, 1e-8, 1000, None, False)


@pytest.mark.parametrize("rtol", [1e-5, 1e-6, 1e-7, 1e-8, 1e-9])
def test_adams_error_is_a_few_times_the_tolerance(rtol):
    model = msd()
    result = simulate(model, 3.0, 0.01, method="adams", rtol=rtol, atol=rtol / 100)
    error = np.max(np.abs(result["spring.q"] - displacement(result.time)))
    assert error <= 5 * rtol * F0 / K
