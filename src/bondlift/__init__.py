"""bondlift: bond-graph modelling and dynamic analysis of mechanisms.

The pipeline, each stage a separate object::

    BondGraph --assign_causality--> CausalGraph --derive_equations--> EquationSystem
      --compile_system--> CompiledModel --simulate--> Result

The names below are imported on first use (PEP 562), so ``import bondlift`` (and the
command line's start-up) loads neither sympy, pint, casadi nor matplotlib until a stage
needs them.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0.dev0"

_EXPORTS = {
    "BondGraph": "bondlift.core.graph",
    "BondliftError": "bondlift.errors",
    "CausalGraph": "bondlift.core.causality",
    "CompiledModel": "bondlift.numerics.compiled",
    "Diagnostic": "bondlift.core.causality",
    "EquationSystem": "bondlift.core.equations",
    "LinearInput": "bondlift.numerics.linear",
    "LinearSystem": "bondlift.numerics.linear",
    "Result": "bondlift.numerics.result",
    "StopEvent": "bondlift.numerics.compiled",
    "assign_causality": "bondlift.core.causality",
    "compile_system": "bondlift.numerics.compiled",
    "derive_equations": "bondlift.core.equations",
    "diagram": "bondlift.reporting.diagram",
    "linearize": "bondlift.numerics.linear",
    "load_netlist": "bondlift.io.netlist",
    "parse_netlist": "bondlift.io.netlist",
    "save_netlist": "bondlift.io.netlist",
    "simulate": "bondlift.numerics.simulate",
}
"""Public name -> the module that defines it."""

__all__ = [
    "BondGraph", "BondliftError", "CausalGraph", "CompiledModel", "Diagnostic",
    "EquationSystem", "LinearInput", "LinearSystem", "Result", "StopEvent", "assign_causality",
    "compile_system", "derive_equations", "diagram", "linearize", "load_netlist",
    "parse_netlist", "save_netlist", "simulate",
]

if TYPE_CHECKING:  # the static view of the lazy names
    from bondlift.core.causality import CausalGraph, Diagnostic, assign_causality
    from bondlift.core.equations import EquationSystem, derive_equations
    from bondlift.core.graph import BondGraph
    from bondlift.errors import BondliftError
    from bondlift.io.netlist import load_netlist, parse_netlist, save_netlist
    from bondlift.numerics.compiled import CompiledModel, StopEvent, compile_system
    from bondlift.numerics.linear import LinearInput, LinearSystem, linearize
    from bondlift.numerics.result import Result
    from bondlift.numerics.simulate import simulate
    from bondlift.reporting.diagram import diagram


def __getattr__(name: str) -> Any:
    """Import a public name from its module on first use (PEP 562).

    Parameters
    ----------
    name
        One of :data:`__all__`.
    """
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'bondlift' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])
