"""Native code for the right-hand side: CasADi's just-in-time C compilation.

CasADi evaluates SX functions in a virtual machine; for a small model that is cheap to
build but several times slower than compiled C. With a C compiler on the ``PATH``
(``gcc``/``cc``, present on most Linux machines), :func:`native_function` generates C,
compiles it (about a second for a lift, Jacobian included) and loads it.

``BONDLIFT_JIT=0`` in the environment turns native code off everywhere; ``1`` asks for
it wherever the caller leaves the choice to the environment.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from functools import cache

import casadi as ca

ENVIRONMENT = "BONDLIFT_JIT"
FLAGS = ("-O1",)
JACOBIAN_FLAGS = ("-O0",)


@cache
def compiler() -> str | None:
    """The C compiler CasADi's shell compiler will call, or ``None``."""
    return shutil.which("gcc") or shutil.which("cc")


def wanted(default: bool) -> bool:
    """Whether to compile natively: the environment's choice, else ``default``.

    Never where no compiler is found.
    """
    setting = os.environ.get(ENVIRONMENT, "").strip().lower()
    choice = {"0": False, "false": False, "no": False, "off": False,
              "1": True, "true": True, "yes": True, "on": True}.get(setting, default)
    return choice and compiler() is not None


@contextmanager
def _workspace() -> Iterator[str]:
    """A folder for one compilation, removed once the library is loaded.

    A loaded library needs no file on disk, so nothing is left behind even by a worker
    process that is killed rather than left to exit.
    """
    directory = tempfile.mkdtemp(prefix="bondlift-jit-")
    try:
        yield directory
    finally:
        shutil.rmtree(directory, ignore_errors=True)


def native_function(name: str, state: ca.SX, inputs: Sequence[ca.SX], output: ca.SX,
                    input_names: Sequence[str]) -> ca.Function:
    """``output`` of ``(state, *inputs)`` compiled to native code, for an ODE solver.

    Its Jacobian, compiled too (without optimisation: it is called a few times per
    hundred steps and compiles in a fraction of the time), covers ``state`` only: the
    blocks for the other inputs (parameters, time) are NaN. No solver here needs them;
    sensitivities through an integrator would (even with respect to the initial state),
    and fail at once with a NaN error instead of using wrong zeros: compile without
    native code for those.

    Raises
    ------
    RuntimeError
        The compiler failed (the caller falls back to the virtual machine).
    """
    seed = ca.SX.sym("out_ode", output.shape)
    blocks = [ca.jacobian(output, state),
              *[ca.SX(output.numel(), i.numel()) + float("nan") for i in inputs]]
    with _workspace() as directory:
        jacobian = ca.Function(f"jac_{name}", [state, *inputs, seed], blocks,
                               _options(JACOBIAN_FLAGS, directory))
        options = {**_options(FLAGS, directory), "custom_jacobian": jacobian,
                   "jac_penalty": 0}
        return ca.Function(name, [state, *inputs], [output], list(input_names), ["ode"],
                           options)


def _options(flags: Sequence[str], directory: str) -> dict:
    return {"jit": True, "compiler": "shell", "jit_cleanup": False,
            "jit_options": {"flags": list(flags), "directory": directory,
                            "cleanup": False, "compiler": compiler(), "linker": compiler()}}


def native_evaluation(name: str, inputs: Sequence[ca.SX], outputs: Sequence[ca.SX]) -> ca.Function:
    """A function compiled to native code for evaluation only (outputs on a grid).

    Raises
    ------
    RuntimeError
        The compiler failed.
    """
    with _workspace() as directory:
        return ca.Function(name, list(inputs), list(outputs), _options(FLAGS, directory))
