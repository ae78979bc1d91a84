"""CVODES driven from C over a natively compiled right-hand side, without CasADi's layer.

A run's output grid is integrated by CVODES either way; here CVODES calls the generated
C of the right-hand side and its Jacobian directly (``native_cvodes.c``, compiled once
per machine like the model's own code, :func:`~bondlift.numerics.native.shared_library`)
instead of through CasADi's function layer, which reads a clock by a system call, takes
a mutex and evaluates a wrapper around the native call at every evaluation: on the
paper's lift that was as much again as the evaluations themselves. The CVODES is the one
CasADi's wheel ships (``libcasadi_integrator_cvodes``, SUNDIALS 2.6.1).

Newton iterations solve exactly, by a dense LU of ``I - gamma J`` (through GMRES, which
that factorisation makes converge in one iteration: the CVODES in CasADi's wheel has
only iterative linear solvers). Models of more than :data:`MAX_STATES` states stay on
CasADi's integrator, faster there.

Where the driver cannot be built (no compiler, a CasADi whose CVODES is not the
expected one) or ``BONDLIFT_NATIVE_CVODES=0`` is set, or a segment fails in it, runs use
CasADi's integrator, which then reports the failure in its own words.
"""

from __future__ import annotations

import ctypes
import os
from dataclasses import dataclass
from functools import cache
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from bondlift.errors import ModelError
from bondlift.numerics.native import compiler, shared_library

ENVIRONMENT = "BONDLIFT_NATIVE_CVODES"
MAX_STATES = 20
"""Models with more states go through CasADi's integrator: the driver's dense LU (and its
refactorisation at each new gamma) then costs more than CasADi's layer. Measured on
pendulum chains, 5 s at rtol 1e-6 (driver against CasADi, native code both): 6 states
1.7 against 4.4 ms, 12: 4.2 / 7.1, 18: 7.7 / 11.9, 24: 16.6 / 17.2, 30: 28 / 18; the
parasitic 2-stage lift (50 states) 96 against 45 ms."""
METHODS = {"adams": 1, "cvodes": 2}  # Adams with functional iteration, BDF with Newton
SUNDIALS_LIBRARIES = ("libcasadi_integrator_cvodes.so", "libcasadi_sundials_common.so")
REQUIRED_SYMBOLS = ("CVodeCreate", "CVodeInit", "CVSpgmr", "CVSpilsSetPreconditioner",
                    "CVSpilsSetJacTimesVecFn", "CVSpilsSetEpsLin", "CVodeSetStabLimDet",
                    "N_VNew_Serial")
MESSAGE_SIZE = 512
STATISTICS = ("steps", "rhs_evaluations", "linear_setups", "error_test_failures",
              "nonlinear_iterations", "nonlinear_failures")

_D = ctypes.POINTER(ctypes.c_double)
_ARGUMENTS: list[Any] = [ctypes.c_void_p] * 5 + [
    ctypes.c_int, _D, ctypes.c_double, _D, ctypes.c_int, _D, ctypes.c_int, ctypes.c_double,
    ctypes.c_double, ctypes.c_long, ctypes.c_int, ctypes.c_double, _D,
    ctypes.POINTER(ctypes.c_long), ctypes.POINTER(ctypes.c_int), ctypes.c_char_p,
    ctypes.c_int, ctypes.c_void_p]
# called by the driver between evaluations, so Ctrl+C stops a long run as it does in
# CasADi's integrator (the driver holds the GIL, as CasADi's calls do)
_CHECK_SIGNALS = ctypes.cast(ctypes.pythonapi.PyErr_CheckSignals, ctypes.c_void_p)
_LONG_MAX = 2 ** (8 * ctypes.sizeof(ctypes.c_long) - 1) - 1  # CVODES' step limit type


class NativeSolverError(RuntimeError):
    """CVODES stopped (its flag and message); the caller retries through CasADi."""


def enabled() -> bool:
    """Whether runs may use the driver (``BONDLIFT_NATIVE_CVODES`` is not a no)."""
    setting = os.environ.get(ENVIRONMENT, "").strip().lower()
    return setting not in {"0", "false", "no", "off"}


@cache
def driver() -> Any:
    """The compiled driver's entry point, or ``None`` where it cannot be built here."""
    if compiler() is None:
        return None
    import casadi

    directory = Path(casadi.__file__).parent
    libraries = [directory / name for name in SUNDIALS_LIBRARIES]
    if not all(path.exists() for path in libraries):
        return None
    try:
        for path in libraries:  # the C API the driver declares must be there
            loaded = ctypes.CDLL(str(path))
            if path.name == SUNDIALS_LIBRARIES[0] and \
                    not all(hasattr(loaded, symbol) for symbol in REQUIRED_SYMBOLS):
                return None
        source = c_source("dense_lu.c") + c_source("native_cvodes.c")
        link = [*map(str, libraries), f"-Wl,-rpath,{directory}"]
        version = getattr(casadi, "__version__", "")
        library = shared_library("bondlift_cvodes",
                                 [(source + f"\n/* CasADi {version} */\n", ("-O2",))], link)
        entry = ctypes.PyDLL(str(library)).bondlift_cvodes_grid
    except (OSError, RuntimeError, AttributeError):
        return None
    entry.restype = ctypes.c_int
    entry.argtypes = _ARGUMENTS
    return entry


def c_source(name: str) -> str:
    """The text of one of the package's C sources (``dense_lu.c``, ``native_cvodes.c``).

    Parameters
    ----------
    name
        The file's name in :mod:`bondlift.numerics`.
    """
    return resources.files("bondlift.numerics").joinpath(name).read_text()


@dataclass
class GridSolver:
    """CVODES over an output grid for one natively compiled right-hand side.

    Parameters
    ----------
    library
        The shared library of ``bondlift_ode`` and ``jac_bondlift_ode``
        (:class:`~bondlift.numerics.native.NativeFunction`).
    states
        The number of integrated states.
    name
        The function's name in the library.
    """

    library: Path
    states: int
    name: str = "bondlift_ode"

    def __post_init__(self) -> None:
        loaded = ctypes.CDLL(str(self.library))
        names = (self.name, f"{self.name}_work", f"jac_{self.name}", f"jac_{self.name}_work",
                 f"jac_{self.name}_sparsity_out")
        self._loaded = loaded  # keeps the library mapped while its pointers are used
        self._functions = [ctypes.cast(getattr(loaded, n), ctypes.c_void_p) for n in names]

    def _parameter_count(self) -> int:
        """The length of the function's parameter vector (its input 1), from the library."""
        count = self.__dict__.get("_parameters")
        if count is None:
            sparsity_in = getattr(self._loaded, f"{self.name}_sparsity_in")
            sparsity_in.restype = ctypes.POINTER(ctypes.c_longlong)
            shape = sparsity_in(1)  # [rows, columns, ...]
            count = self.__dict__["_parameters"] = int(shape[0] * shape[1])
        return count

    def solve(self, x0: np.ndarray, parameters: np.ndarray, t0: float, grid: np.ndarray,
              method: str, rtol: float, atol: float, max_steps: int,
              max_order: int | None, nonlinear_coefficient: float = 0.0
              ) -> tuple[np.ndarray, dict[str, int]]:
        """The states at ``t0 + grid`` from ``x0`` at ``t0 + grid[0]``, and the statistics.

        Parameters
        ----------
        x0
            The initial state.
        parameters
            The parameter vector.
        t0
            The time the grid is relative to (s).
        grid
            Output times relative to ``t0`` (s), increasing, the first the start.
        method
            ``"cvodes"`` (BDF, Newton) or ``"adams"`` (Adams, functional iteration).
        rtol, atol, max_steps, max_order
            As for CasADi's CVODES (:func:`~bondlift.numerics.integrators.solver_options`).
        nonlinear_coefficient
            CVODES' nonlinear convergence coefficient, 0 for its default.

        Raises
        ------
        NativeSolverError
            CVODES stopped before the end of the grid.
        ModelError
            ``x0``, ``parameters`` or ``grid`` is not of the model's sizes.
        """
        entry = driver()
        if entry is None:
            raise NativeSolverError("the native CVODES driver is not available")
        initial = np.ascontiguousarray(x0, float)
        values = np.ascontiguousarray(parameters, float)
        times = np.ascontiguousarray(grid, float)
        # the C reads as many numbers as the model has: a shorter vector was read past
        # its end (another array's numbers, or a crash)
        if initial.shape != (self.states,) or values.shape != (self._parameter_count(),) \
                or times.ndim != 1 or len(times) < 1:
            raise ModelError(f"the driver takes {self.states} initial states, "
                             f"{self._parameter_count()} parameters and at least one output "
                             f"time, got shapes {initial.shape}, {values.shape} and "
                             f"{times.shape}", "x0, parameters, grid")
        # ctypes wraps a larger number silently (2**64 + 1 steps read as 1)
        max_steps = min(int(max_steps), _LONG_MAX)
        states = np.empty((len(times), self.states))
        statistics = (ctypes.c_long * len(STATISTICS))()
        reached = ctypes.c_int()
        message = ctypes.create_string_buffer(MESSAGE_SIZE)
        try:
            flag = entry(*self._functions, self.states, values.ctypes.data_as(_D),
                         float(t0), times.ctypes.data_as(_D), len(times),
                         initial.ctypes.data_as(_D), METHODS[method], rtol, atol, max_steps,
                         max_order or 0, nonlinear_coefficient, states.ctypes.data_as(_D),
                         statistics, ctypes.byref(reached), message, MESSAGE_SIZE,
                         _CHECK_SIGNALS)
        except BaseException as interrupt:  # a signal handler raised (Ctrl+C) in the run
            interrupt.add_note(f"CVODES stopped after {reached.value} of {len(times)} output "
                               f"times (t = {t0 + times[max(reached.value, 1) - 1]:.6g} s)")
            raise
        if flag != 0:
            text = message.value.decode(errors="replace") or f"CVODES flag {flag}"
            raise NativeSolverError(f"{text} (after {reached.value} of {len(times)} "
                                      "output times)")
        return states, dict(zip(STATISTICS, map(int, statistics), strict=True))


def grid_solver(library: Path | None, states: int, sparse: bool) -> GridSolver | None:
    """The driver for a model's native right-hand side, or ``None`` to go through CasADi.

    ``None`` without native code, for a large sparse model, and where the driver is
    disabled or unavailable.

    Parameters
    ----------
    library
        The model's native library (:attr:`~bondlift.numerics.compiled.CompiledModel.
        native_library`), or ``None``.
    states
        The number of integrated states.
    sparse
        The model integrates with a sparse linear solver.
    """
    if library is None or sparse or states > MAX_STATES or not enabled() or \
            driver() is None:
        return None
    try:
        return GridSolver(library, states)
    except (OSError, AttributeError):
        return None
