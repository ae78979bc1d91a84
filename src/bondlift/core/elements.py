"""Bond graph element types and their attributes.

Sign convention (see CONTRIBUTING.md): a bond carries an effort ``e`` and a flow
``f``; its half-arrow points from *tail* to *head* and ``e * f`` is the power
flowing from tail to head. A one-port element's own variables are oriented in
its *standard direction*: power **into** storage (C, I) and dissipators (R),
power **out of** sources (Se, Sf, MSe, MSf). When a bond is drawn the other way,
the element's flow is the negated bond flow, so its law still reads the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum

import sympy as sp

from bondlift.errors import ModelError


class ElementType(StrEnum):
    """The thirteen bond graph element types."""

    SE = "Se"
    SF = "Sf"
    MSE = "MSe"
    MSF = "MSf"
    C = "C"
    I = "I"  # noqa: E741 - the field's name for an inertia
    R = "R"
    TF = "TF"
    MTF = "MTF"
    GY = "GY"
    MGY = "MGY"
    ZERO = "0"
    ONE = "1"

    @property
    def is_source(self) -> bool:
        return self in (ElementType.SE, ElementType.SF, ElementType.MSE, ElementType.MSF)

    @property
    def is_effort_source(self) -> bool:
        return self in (ElementType.SE, ElementType.MSE)

    @property
    def is_storage(self) -> bool:
        return self in (ElementType.C, ElementType.I)

    @property
    def is_one_port(self) -> bool:
        return self.is_source or self.is_storage or self is ElementType.R

    @property
    def is_two_port(self) -> bool:
        return self in (ElementType.TF, ElementType.MTF, ElementType.GY, ElementType.MGY)

    @property
    def is_transformer(self) -> bool:
        return self in (ElementType.TF, ElementType.MTF)

    @property
    def is_gyrator(self) -> bool:
        return self in (ElementType.GY, ElementType.MGY)

    @property
    def is_junction(self) -> bool:
        return self in (ElementType.ZERO, ElementType.ONE)

    @property
    def is_modulated(self) -> bool:
        return self in (ElementType.MSE, ElementType.MSF, ElementType.MTF, ElementType.MGY)

    @property
    def standard_direction_in(self) -> bool:
        """True where the element's own power is counted flowing *into* it."""
        return not self.is_source


# Attributes each type accepts. For C, I and R exactly one of the listed laws is given.
# Laws may use the element's own variables by their short names: q (C), p (I), e and f (R).
CONSTITUTIVE_LAWS: dict[ElementType, tuple[str, ...]] = {
    ElementType.SE: ("effort",),
    ElementType.MSE: ("effort",),
    ElementType.SF: ("flow",),
    ElementType.MSF: ("flow",),
    ElementType.C: ("stiffness", "compliance", "effort"),
    ElementType.I: ("inertia", "flow"),
    ElementType.R: ("resistance", "conductance", "effort", "flow"),
    ElementType.TF: ("modulus",),
    ElementType.MTF: ("modulus",),
    ElementType.GY: ("modulus",),
    ElementType.MGY: ("modulus",),
    ElementType.ZERO: (),
    ElementType.ONE: (),
}

OPTIONAL_ATTRIBUTES = ("description",)

# Short names a law may use for the element's own variables.
LOCAL_VARIABLES: dict[ElementType, dict[str, tuple[str, ...]]] = {
    ElementType.C: {"effort": ("q",)},
    ElementType.I: {"flow": ("p",)},
    ElementType.R: {"effort": ("f",), "flow": ("e",)},
}

# The units a constant law may have, one per energy domain (a C of a translational
# spring, a torsion spring, a capacitor, a hydraulic capacitance, ...): the element does
# not know its domain, so any of them is accepted, anything else refused.
DOMAINS = ("translational", "rotational", "electrical", "hydraulic")
LAW_UNITS: dict[str, tuple[str, ...]] = {
    "effort": ("N", "N*m", "V", "Pa"),
    "flow": ("m/s", "rad/s", "A", "m^3/s"),
    "stiffness": ("N/m", "N*m/rad", "V/C", "Pa/m^3"),
    "compliance": ("m/N", "rad/(N*m)", "F", "m^3/Pa"),
    "inertia": ("kg", "kg*m^2", "H", "kg/m^4"),
    "resistance": ("N*s/m", "N*m*s/rad", "ohm", "Pa*s/m^3"),
    "conductance": ("m/(N*s)", "rad/(N*m*s)", "S", "m^3/(Pa*s)"),
}
"""Law key -> its unit in each of :data:`DOMAINS` (``modulus`` is a ratio of any two)."""

# Constant laws that would make the model unphysical: (bound, bound excluded, why)
LAW_BOUNDS: dict[str, tuple[float, bool, str]] = {
    "inertia": (0.0, True, "a zero inertia has no motion to integrate, a negative one a "
                "negative kinetic energy (the run diverges)"),
    "compliance": (0.0, True, "a zero compliance is a rigid constraint, a negative one a "
                   "negative stored energy"),
    "stiffness": (0.0, False, "a negative stiffness stores negative energy (the model is "
                  "unstable)"),
    "resistance": (0.0, False, "a negative resistance generates power instead of "
                   "dissipating it"),
    "conductance": (0.0, False, "a negative conductance generates power instead of "
                    "dissipating it"),
}


def law_units_text(key: str) -> str:
    """``"N/m (translational), N*m/rad (rotational), ..."``: the units law ``key`` may have.

    Parameters
    ----------
    key
        A law key (``stiffness``, ``inertia``, ...).
    """
    units = LAW_UNITS.get(key, ())
    parts = [f"{unit} ({domain})" for unit, domain in zip(units, DOMAINS, strict=True)]
    return ", ".join(parts[:-1]) + f" or {parts[-1]}" if len(parts) > 1 else "".join(parts)


def article(kind: ElementType) -> str:
    """``"an"`` before the type's name as it is read out (an I, an R, an Se), else ``"a"``.

    Parameters
    ----------
    kind
        The element type.
    """
    return "an" if kind.value[0] in "IRSM" else "a"


def check_law_value(kind: ElementType, key: str, value: float, where: str) -> None:
    """Refuse a constant law value that is not finite or makes the model unphysical.

    Parameters
    ----------
    kind
        The element's type.
    key
        The law (``inertia``, ``compliance``, ``stiffness``, ``resistance``, ...).
    value
        The law's value (SI).
    where
        The element and key (and the parameter it comes from), for the message.

    Raises
    ------
    ModelError
        ``value`` is NaN or infinite, or outside :data:`LAW_BOUNDS`.
    """
    if not math.isfinite(value):
        raise ModelError(f"{key} must be a finite number, got {value}", where)
    if key not in LAW_BOUNDS or kind not in (ElementType.C, ElementType.I, ElementType.R):
        return
    bound, strict, why = LAW_BOUNDS[key]
    if value < bound or (strict and value == bound):
        relation = ">" if strict else ">="
        raise ModelError(f"{article(kind)} {kind.value}'s {key} must be {relation} {bound:g}, got "
                         f"{value:g}: {why}", where)


# Variables an element exposes to expressions and outputs as NAME.<variable>.
def exposed_variables(kind: ElementType) -> tuple[str, ...]:
    """Return the variable suffixes element ``kind`` exposes (``e``, ``f``, ``p``, ...).

    Parameters
    ----------
    kind
        The element type.
    """
    if kind is ElementType.I:
        return ("e", "f", "p", "power")
    if kind is ElementType.C:
        return ("e", "f", "q", "power")
    if kind.is_one_port:
        return ("e", "f", "power")
    if kind is ElementType.ZERO:
        return ("e",)
    if kind is ElementType.ONE:
        return ("f",)
    return ("e1", "f1", "e2", "f2", "power")


@dataclass(frozen=True)
class Element:
    """One bond graph element.

    Parameters
    ----------
    name
        Unique name (dotted when it comes from a component instance: ``link1.mass_x``).
    kind
        The element type.
    laws
        Constitutive attributes (``inertia``, ``modulus``, ...) as sympy expressions.
    description
        Free text shown in printouts.
    constraint
        Sf/MSf only: an *ideal constraint* (a residual sink): the flow is held at the
        prescribed value by an unknown effort, a Lagrange multiplier that the compiler
        solves for, instead of the element imposing the flow causally. Closed kinematic
        loops with ideal joints use it.
    """

    name: str
    kind: ElementType
    laws: dict[str, sp.Expr] = field(default_factory=dict)
    description: str = ""
    constraint: bool = False

    @property
    def law(self) -> tuple[str, sp.Expr] | None:
        """The single constitutive attribute ``(key, expression)``, if the type has one."""
        return next(iter(self.laws.items()), None)


@dataclass(frozen=True)
class Bond:
    """A power bond from ``tail`` to ``head`` (power positive in that direction).

    Parameters
    ----------
    tail, head
        Element names (or ``instance.port`` before flattening).
    stroke
        Fixed causal stroke: ``"head"`` puts it at the head (effort acts on the head
        element, i.e. the tail sets the effort), ``"tail"`` the opposite, ``None`` free.
    """

    tail: str
    head: str
    stroke: str | None = None

    def other(self, name: str) -> str:
        """The element at the other end from ``name``."""
        return self.head if name == self.tail else self.tail
