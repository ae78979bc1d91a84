"""Function buffers kept per thread (:func:`bondlift.numerics.evaluation.function_buffer`).

Reference: numpy's own arithmetic on the same inputs (exact: ``2 x`` in floating point).
"""

import threading

import casadi as ca
import numpy as np

from bondlift.numerics.evaluation import BUFFERS_KEPT, at_points, function_buffer, over_points


def _doubling(count: int) -> ca.Function:
    t, x, p = ca.SX.sym("t"), ca.SX.sym("x", 2), ca.SX.sym("p")
    return over_points(ca.Function("double", [t, x, p], [2 * x + p * t]), count)


def test_one_thread_reuses_its_buffer_and_each_call_reads_its_own_arrays():
    function = _doubling(4)
    assert function_buffer(function)[0] is function_buffer(function)[0]
    times = np.arange(4.0)
    for shift in (0.0, 10.0, -3.5):  # new arrays each call, through the kept buffer
        states = np.arange(8.0).reshape(4, 2) + shift
        found = at_points(function, times, np.array([0.5]), states)
        assert np.array_equal(found, (2 * states + 0.5 * times[:, None]).T)


def test_each_thread_has_its_own_buffer():
    function = _doubling(3)
    mine = function_buffer(function)[0]
    theirs = []
    worker = threading.Thread(target=lambda: theirs.append(function_buffer(function)[0]))
    worker.start()
    worker.join()
    assert theirs and theirs[0] is not mine


def test_a_thread_keeps_a_bounded_number_of_buffers():
    functions = [_doubling(2) for _ in range(BUFFERS_KEPT + 5)]
    first = function_buffer(functions[0])[0]
    for function in functions[1:]:
        function_buffer(function)
    assert function_buffer(functions[0])[0] is not first  # the oldest went first
    states = np.ones((2, 2))
    assert np.array_equal(at_points(functions[0], np.zeros(2), np.zeros(1), states),
                          2 * states.T)
