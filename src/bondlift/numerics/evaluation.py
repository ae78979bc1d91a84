"""Evaluating compiled functions at many points at once (outputs, events, rates).

A function of one point ``f(t, x, p)`` is mapped over N points with the parameter
vector shared (:func:`over_points`) and fed numpy memory directly (:func:`at_points`).
"""

from __future__ import annotations

import threading
import weakref
from typing import Any

import casadi as ca
import numpy as np


def at_points(function: ca.Function, times: np.ndarray, parameters: np.ndarray,
              states: np.ndarray | None = None) -> np.ndarray:
    """Evaluate an :func:`over_points` function: shape (outputs, points).

    Numpy memory is handed to CasADi directly (its function buffers) where the output
    is dense, which saves converting every number through Python.

    Parameters
    ----------
    function
        A function made by :func:`over_points`.
    times
        Times (s), shape (N,).
    parameters
        The parameter vector (SI).
    states
        States, shape (N, number of states), for a function of the state too.
    """
    arguments = [np.ascontiguousarray(times, float).reshape(-1)]
    if states is not None:
        arguments.append(np.ascontiguousarray(states, float).reshape(-1))
    arguments.append(np.ascontiguousarray(parameters, float).reshape(-1))
    rows, points, dense = _layout(function)
    count = len(arguments[0])
    # (the buffer reads and writes exactly the function's sizes: only where they match)
    if dense and points == count and all(a.size for a in arguments) and rows:
        buffer, evaluate = function_buffer(function)
        values = np.empty((count, rows))
        for index, argument in enumerate(arguments):
            # the stub lists C++'s byte size, which the wrapper takes from the buffer itself
            buffer.set_arg(index, argument.data)
        buffer.set_res(0, values.data)
        evaluate()
        if buffer.ret() == 0:
            return values.T
    shaped = [arguments[0].reshape(1, -1)]
    if states is not None:
        shaped.append(np.asarray(states, float).reshape(count, -1).T)
    return np.array(function(*shaped, arguments[-1])).reshape(rows, count)


_LAYOUTS: weakref.WeakKeyDictionary[ca.Function, tuple[int, int, bool]] = \
    weakref.WeakKeyDictionary()
_BUFFERS = threading.local()  # per thread: id(function) -> (function, buffer, evaluate)
BUFFERS_KEPT = 64  # function buffers a thread keeps at the most (the oldest go first)


def function_buffer(function: ca.Function) -> tuple[Any, Any]:
    """``function.buffer()``, kept per thread and function.

    Making one costs about as much as evaluating a small function (3 of the 6 us a
    short call takes). The caller sets every argument and result it uses before each
    evaluation.

    Parameters
    ----------
    function
        The function to evaluate through numpy memory.
    """
    kept = getattr(_BUFFERS, "kept", None)
    if kept is None:
        kept = _BUFFERS.kept = {}
    entry = kept.get(id(function))
    if entry is None or entry[0] is not function:
        if len(kept) >= BUFFERS_KEPT:
            del kept[next(iter(kept))]
        entry = kept[id(function)] = (function, *function.buffer())
    return entry[1], entry[2]


def _layout(function: ca.Function) -> tuple[int, int, bool]:
    """``(output rows, points, dense output)`` of a mapped function, kept per function:
    asking CasADi costs microseconds a call, as much as evaluating a few points."""
    layout = _LAYOUTS.get(function)
    if layout is None:
        layout = (function.size1_out(0), function.size2_in(0),
                  function.sparsity_out(0).is_dense())
        _LAYOUTS[function] = layout
    return layout


def over_points(function: ca.Function, count: int) -> ca.Function:
    """``function(t, ..., p)`` evaluated at ``count`` points at once, ``p`` shared.

    The last input (the parameter vector) is passed once, not once per point.

    Parameters
    ----------
    function
        A CasADi function whose last input is the parameter vector.
    count
        Number of points.
    """
    return function.map(f"{function.name()}_over_points", "serial", count,
                        [function.n_in() - 1], [])
