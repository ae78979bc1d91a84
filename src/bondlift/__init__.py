"""bondlift: bond-graph modelling and dynamic analysis of mechanisms.

The pipeline, each stage a separate object::

    BondGraph --assign_causality--> CausalGraph --derive_equations--> EquationSystem
      --compile_system--> CompiledModel --simulate--> Result
"""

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

__version__ = "0.1.0.dev0"

__all__ = [
    "BondGraph", "BondliftError", "CausalGraph", "CompiledModel", "Diagnostic",
    "EquationSystem", "LinearInput", "LinearSystem", "Result", "StopEvent", "assign_causality",
    "compile_system", "derive_equations", "diagram", "linearize", "load_netlist",
    "parse_netlist", "save_netlist", "simulate",
]
