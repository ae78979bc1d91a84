"""The symbolic type of an integrated system: CasADi SX or MX, chosen at compile time.

Small models are built in SX (scalar graphs, cheap to evaluate and to compile to C),
large implicit ones in MX (a numeric sparse QR inside the right-hand side); which one is
known only when a model is compiled. CasADi's type stubs type each operation for one
kind at a time (``vertcat(*SX) -> SX``, ``vertcat(*MX) -> MX``), so none of them accepts
the union ``SX | MX``. Code written for either kind is annotated :data:`Symbolic`, which
a type checker treats as dynamically typed; code for one kind names ``ca.SX`` or
``ca.MX`` itself.
"""

from __future__ import annotations

from typing import Any, TypeAlias

Symbolic: TypeAlias = Any
"""A CasADi ``SX`` or ``MX`` expression (see the module docstring)."""
