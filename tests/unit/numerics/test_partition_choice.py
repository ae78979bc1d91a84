"""The partition of constrained momenta as the compiler uses it (numerics/implicit.py:
``affine_momenta``, ``partition_at``; numerics/partition.py: ``Partition``).

References: hand-made constraint errors and Jacobians whose affine states, rank and
conditioning are known by construction; exact equality of index sets.
"""

import casadi as ca
import numpy as np
import pytest

from bondlift.numerics.implicit import affine_momenta, partition_at
from bondlift.numerics.partition import choose_partition


def test_affine_momenta_are_those_the_errors_are_jointly_affine_in():
    x = ca.SX.sym("x", 3)
    errors = ca.vertcat(x[0] * ca.cos(x[2]) - x[1])  # affine in x0 and x1, not in x2
    assert affine_momenta(ca.jacobian(errors, x), x) == [0, 1]


def test_bilinear_errors_have_no_affine_momenta():
    x = ca.SX.sym("x", 2)
    errors = ca.vertcat(x[0] * x[1])  # affine in each alone, not in both together
    assert affine_momenta(ca.jacobian(errors, x), x) == []


def test_a_momentum_given_a_start_value_stays_integrated():
    # p0 = p1 (one constraint): either may be recovered; the one that starts moving is
    # kept, or its initial value would be overwritten by the recovery
    jacobian = np.array([[1.0, -1.0, 0.0]])
    for moving, recovered in ((1, 0), (0, 1)):
        start = np.zeros(3)
        start[moving] = 0.5
        partition = partition_at(jacobian, start, [0, 1], np.array([2.0]), prefer=[])
        assert partition.dependent == (recovered,)
        assert moving in partition.independent


def test_the_partition_records_where_and_for_which_parameters_it_was_chosen():
    start, parameters = np.array([0.0, 0.25, 3.0]), np.array([1.5, -2.0])
    partition = partition_at(np.array([[1.0, -1.0, 0.0]]), start, [0, 1], parameters, [])
    assert partition.configuration == (0.0, 0.25, 3.0)
    assert partition.parameters == (1.5, -2.0)


def test_nothing_left_to_integrate_keeps_the_multipliers():
    # two independent constraints on two momenta: recovering both would leave no state
    assert partition_at(np.eye(2), np.zeros(2), [0, 1], np.zeros(0), []) is None


def test_condition_at_another_configuration():
    partition = choose_partition(np.array([[1.0, 0.0, 1.0]]), [0, 1], 3)
    assert partition.dependent == (0,)
    assert partition.condition_at(np.array([[3.0, 0.0, 1.0]])) == pytest.approx(1.0)
    singular = partition.condition_at(np.array([[0.0, 1.0, 1.0]]))
    assert singular > 1e15  # C_D lost its rank there
    assert partition.condition_at(np.array([[np.nan, 1.0, 1.0]])) == np.inf
