"""From a causal graph to one equation system: the contract numerics receive.

Each element, in its assigned causality, defines the variables it outputs
(efforts and flows of its bonds) from the variables it receives; signals are
further definitions. The definitions are sorted so that every variable is
computed after what it depends on; strongly connected groups (algebraic loops)
are solved symbolically when they are linear.

The contract (:class:`EquationSystem`)
--------------------------------------
::

    x' = F(t, x, p, z)            (rates, affine in z)
    A(t, x, p) z = b(t, x, p)     (z: the unknowns of the implicit part)

``z`` holds the effort or flow of each storage element in derivative causality
(``z_k = dP_k/dt`` of its energy variable ``P_k(t, x)``, see :class:`DependentStorage`)
and the multiplier of each ideal constraint (the effort that holds a flow
``c(t, x) = r(t)``, see :class:`Constraint`, stabilised at the Baumgarte rate
``stabilization``). Without either, ``z`` is empty and the system is the explicit ODE
``x' = F(t, x, p)``. The equations are an ordered list of definitions (no expression
swell), the state rates, and output expressions for every effort, flow and power;
:mod:`bondlift.numerics.implicit` writes and solves ``A z = b``. The system is frozen:
a stage never changes the one before it.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import sympy as sp

from bondlift.core.causality import CausalGraph, assign_causality
from bondlift.core.elements import Element, ElementType, exposed_variables
from bondlift.core.expressions import symbol
from bondlift.core.graph import BondGraph, check_bound
from bondlift.core.sorting import strongly_connected_components
from bondlift.errors import AlgebraicLoopError, ModelError


@dataclass(frozen=True)
class State:
    """One state variable.

    Attributes
    ----------
    name
        ``ELEMENT.p`` (momentum of an I), ``ELEMENT.q`` (displacement of a C) or the
        integrator's name.
    kind
        ``"momentum"``, ``"displacement"`` or ``"integrator"``.
    initial
        Initial value, an expression in the parameters.
    """

    name: str
    kind: str
    initial: sp.Expr

    @property
    def symbol(self) -> sp.Symbol:
        return symbol(self.name)


@dataclass(frozen=True)
class DependentStorage:
    """A storage element in derivative causality: ``unknown = d(integral)/dt``.

    For an I, ``unknown`` is its bond effort and ``integral`` its momentum
    ``inertia * flow``; for a C, ``unknown`` is its bond flow and ``integral`` its
    displacement (signed like the bond). ``integral`` is a function of the independent
    states, so the numerics differentiate it along the motion and solve the linear
    system this makes with the state rates (the implicit inertia of the constraint).
    """

    element: str
    unknown: sp.Symbol
    integral: sp.Expr


@dataclass(frozen=True)
class Constraint:
    """An ideal constraint (Sf/MSf with ``constraint``): ``flow = target`` held by ``unknown``.

    ``unknown`` is the element's effort, a Lagrange multiplier; ``flow`` is the flow the
    rest of the graph delivers to it, a function of the states. The numerics keep
    ``d(flow - target)/dt = -stabilization * (flow - target)`` (index reduction with
    Baumgarte stabilisation), which is linear in the multipliers.
    """

    element: str
    unknown: sp.Symbol
    flow: sp.Expr
    target: sp.Expr


@dataclass(frozen=True)
class AlgebraicLoop:
    """An algebraic loop solved symbolically: its unknowns and the elements involved."""

    variables: tuple[str, ...]
    elements: tuple[str, ...]


@dataclass(frozen=True)
class EquationSystem:
    """``x' = F(t, x, p, z)`` with ``A(t, x, p) z = b(t, x, p)`` and outputs.

    The only thing numerics see (the contract is written in this module's docstring).

    Attributes
    ----------
    name
        Model name.
    states
        State variables, in order.
    parameters
        Parameter names and default values (SI).
    definitions
        Ordered ``(variable, expression)`` pairs; each expression uses only time,
        states, parameters, the unknowns ``z`` and variables defined before it.
    rates
        ``d state / dt`` for each state, in terms of the same symbols.
    outputs
        Output name (``mass.f``, ``spring.power``, a signal, a state) to expression.
    inputs
        Source element name to its prescribed effort or flow expression.
    loops
        Algebraic loops that were solved.
    derivative_storage
        Storage elements in derivative causality.
    dependent
        How each of them is eliminated: ``unknown = d(integral)/dt`` (rows of ``A z = b``).
    constraints
        Ideal constraints (Lagrange multipliers), see :class:`Constraint` (the other rows).
    stabilization
        Baumgarte rate (1/s) pulling constraint flows back to their targets.
    parameter_bounds
        Parameter name to ``(minimum, strict)``: values a parameter may take.
    parameter_units
        Parameter name to the unit it was declared in (``"N/m"``), for those declared
        with units: a value given as quantity text must have that dimension.
    """

    name: str
    states: tuple[State, ...]
    parameters: dict[str, float]
    definitions: tuple[tuple[sp.Symbol, sp.Expr], ...]
    rates: tuple[sp.Expr, ...]
    outputs: dict[str, sp.Expr]
    inputs: dict[str, sp.Expr] = field(default_factory=dict)
    loops: tuple[AlgebraicLoop, ...] = ()
    derivative_storage: tuple[str, ...] = ()
    dependent: tuple[DependentStorage, ...] = ()
    constraints: tuple[Constraint, ...] = ()
    stabilization: float = 20.0
    parameter_bounds: dict[str, tuple[float, bool]] = field(default_factory=dict)
    parameter_units: dict[str, str] = field(default_factory=dict)

    @property
    def state_names(self) -> list[str]:
        return [s.name for s in self.states]

    def substitution(self) -> dict[sp.Symbol, sp.Expr]:
        substitution: dict[sp.Symbol, sp.Expr] = {}
        for variable, expression in self.definitions:
            substitution[variable] = expression.xreplace(substitution)
        return substitution

    def explicit(self) -> tuple[list[sp.Expr], dict[str, sp.Expr]]:
        """Rates and outputs with every definition substituted (for printing and checks).

        Unknowns of storage in derivative causality stay as symbols (see ``dependent``).
        """
        substitution = self.substitution()
        rates = [rate.xreplace(substitution) for rate in self.rates]
        outputs = {name: expr.xreplace(substitution) for name, expr in self.outputs.items()}
        return rates, outputs

    def check_parameter(self, name: str, value: float, where: str) -> None:
        """Raise ModelError if ``value`` is outside parameter ``name``'s declared bound."""
        if name in self.parameter_bounds:
            check_bound(float(value), *self.parameter_bounds[name], where)

    def to_text(self) -> str:
        """The state equations as text, one line per state (:mod:`bondlift.core.printing`)."""
        from bondlift.core.printing import system_text

        return system_text(self)

    def to_latex(self) -> str:
        """The state equations as a LaTeX ``align`` environment."""
        from bondlift.core.printing import system_latex

        return system_latex(self)


def derive_equations(model: BondGraph | CausalGraph) -> EquationSystem:
    """Derive the equation system of a bond graph.

    Parameters
    ----------
    model
        A bond graph (causality is assigned first) or a causal graph.

    Returns
    -------
    EquationSystem

    Raises
    ------
    ModelError
        Storage in derivative causality (not yet eliminated), or a constitutive law
        that cannot be used in the assigned causality.
    AlgebraicLoopError
        A nonlinear or singular algebraic loop.
    """
    causal = model if isinstance(model, CausalGraph) else assign_causality(model)
    return _Deriver(causal).run()


class _Deriver:
    def __init__(self, causal: CausalGraph) -> None:
        self.causal = causal
        self.graph = causal.graph
        self.definitions: dict[sp.Symbol, sp.Expr] = {}
        self.origin: dict[sp.Symbol, tuple[str, ...]] = {}
        self.states: list[State] = []
        self.rates: list[sp.Expr] = []
        self.aliases: dict[str, sp.Expr] = {}
        self.dependent: list[DependentStorage] = []
        self.constraints: list[Constraint] = []

    # symbols of bond variables
    @staticmethod
    def effort(index: int) -> sp.Symbol:
        return symbol(f"e_{index + 1}")

    @staticmethod
    def flow(index: int) -> sp.Symbol:
        return symbol(f"f_{index + 1}")

    def define(self, variable: sp.Symbol, expression: sp.Expr, *elements: str) -> None:
        value = sp.sympify(expression)
        if value.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
            names = ", ".join(repr(e) for e in elements) or repr(variable.name)
            raise ModelError(f"{variable.name} is infinite or undefined (a division by zero: "
                             "a zero inertia, stiffness, resistance or modulus?); give the "
                             "element a non-zero value", f"element {names}")
        self.definitions[variable] = value
        self.origin[variable] = elements

    def run(self) -> EquationSystem:
        for element in self.graph.elements.values():
            self.element_equations(element)
        for name, expression in self.graph.signals.items():
            self.define(symbol(name), expression, name)
        for name, integ in self.graph.integrators.items():
            self.states.append(State(name, "integrator", integ.initial))
            self.rates.append(integ.rate)
        for name, expression in self.aliases.items():
            self.define(symbol(name), expression, name.rpartition(".")[0])
        ordered, loops = self.sort()
        outputs = self.outputs()
        inputs = {n: next(iter(e.laws.values())) for n, e in self.graph.elements.items()
                  if e.kind.is_source}
        return EquationSystem(self.graph.name, tuple(self.states), dict(self.graph.parameters),
                              tuple(ordered), tuple(self.rates), outputs, inputs, tuple(loops),
                              tuple(self.causal.derivative_storage), tuple(self.dependent),
                              tuple(self.constraints),
                              parameter_bounds=dict(self.graph.bounds),
                              parameter_units=dict(self.graph.units))

    # ------------------------------------------------------------ element laws
    def orientation(self, element: Element, index: int) -> int:
        """+1 if the bond is drawn in the element's standard direction, else -1."""
        bond = self.graph.bonds[index]
        points_in = bond.head == element.name
        return 1 if points_in == element.kind.standard_direction_in else -1

    def element_equations(self, element: Element) -> None:
        kind = element.kind
        if kind.is_one_port:
            self.one_port(element)
        elif kind.is_junction:
            self.junction(element)
        elif kind.is_transformer:
            self.transformer(element)
        else:
            self.gyrator(element)

    def one_port(self, element: Element) -> None:
        name = element.name
        (index,) = self.graph.bonds_of(name)
        sign = self.orientation(element, index)
        e, f = self.effort(index), self.flow(index)
        element_flow = sign * f
        self.aliases[f"{name}.e"] = e
        self.aliases[f"{name}.f"] = element_flow
        self.aliases[f"{name}.power"] = e * element_flow
        if element.law is None:  # validation gives every one-port its law
            raise ModelError("a one-port needs a constitutive law", f"element {name!r}")
        key, law = element.law
        kind = element.kind
        if kind.is_storage and self.causal.storage_causality(name) == "derivative":
            self.dependent_storage(element, key, law, e, f, sign)
        elif element.constraint:  # the effort is a multiplier that holds the flow at the law
            self.constraints.append(Constraint(name, e, element_flow, law))
        elif kind.is_effort_source:
            self.define(e, law, name)
        elif kind.is_source:
            self.define(f, sign * law, name)
        elif kind is ElementType.C:
            q = symbol(f"{name}.q")
            law = {"stiffness": law * q, "compliance": q / law, "effort": law}[key]
            self.define(e, law, name)
            self.states.append(State(f"{name}.q", "displacement", self.initial(name)))
            self.rates.append(element_flow)
        elif kind is ElementType.I:
            p = symbol(f"{name}.p")
            law = {"inertia": p / law, "flow": law}[key]
            self.define(f, sign * law, name)
            self.states.append(State(f"{name}.p", "momentum", self.initial(name)))
            self.rates.append(e)
        else:
            self.resistor(element, index, sign, key, law)

    def dependent_storage(self, element: Element, key: str, law: sp.Expr, e: sp.Symbol,
                          f: sp.Symbol, sign: int) -> None:
        """Storage in derivative causality: its output is the rate of its energy variable."""
        name = element.name
        if key not in ("inertia", "stiffness", "compliance"):
            raise ModelError(f"a nonlinear {element.kind.value} law ({key!r}) cannot be used in "
                             "derivative causality; give a linear modulus or free the element",
                             f"element {name!r}")
        if element.kind is ElementType.I:  # receives the flow; effort = d(inertia * f)/dt
            momentum = law * sign * f
            self.aliases[f"{name}.p"] = momentum
            self.dependent.append(DependentStorage(name, e, momentum))
        else:  # receives the effort; flow = d(q)/dt with q = compliance * e
            displacement = e / law if key == "stiffness" else law * e
            self.aliases[f"{name}.q"] = displacement
            self.dependent.append(DependentStorage(name, f, sign * displacement))

    def resistor(self, element: Element, index: int, sign: int, key: str, law: sp.Expr) -> None:
        name = element.name
        e, f = self.effort(index), self.flow(index)
        own_e, own_f = symbol(f"{name}.e"), symbol(f"{name}.f")
        if self.causal.resistor_causality(name) == "resistance":  # flow in, effort out
            if key == "flow":
                raise ModelError("causality needs the effort as a function of the flow (R in "
                                 "resistance causality) but only a flow law is given; give "
                                 "'effort:' or 'resistance:', or fix the causal stroke",
                                 f"element {name!r}")
            effort = {"resistance": law * own_f, "conductance": own_f / law, "effort": law}[key]
            self.define(e, effort.xreplace({own_f: sign * f}), name)
        else:
            if key == "effort":
                raise ModelError("causality needs the flow as a function of the effort (R in "
                                 "conductance causality) but only an effort law is given; give "
                                 "'flow:' or 'resistance:', or fix the causal stroke",
                                 f"element {name!r}")
            flow = {"resistance": own_e / law, "conductance": law * own_e, "flow": law}[key]
            self.define(f, sign * flow.xreplace({own_e: e}), name)

    def initial(self, name: str) -> sp.Expr:
        return self.graph.initial.get(name, sp.Integer(0))

    def junction(self, element: Element) -> None:
        name = element.name
        bonds = self.graph.bonds_of(name)
        zero = element.kind is ElementType.ZERO
        if zero:  # the strong bond brings the effort in
            strong = next(i for i in bonds if not self.causal.sets_effort(name, i))
        else:  # the strong bond brings the flow in: the junction sets its effort
            strong = next(i for i in bonds if self.causal.sets_effort(name, i))
        into = {i: (1 if self.graph.bonds[i].head == name else -1) for i in bonds}
        common, summed = (self.effort, self.flow) if zero else (self.flow, self.effort)
        for i in bonds:
            if i != strong:
                self.define(common(i), common(strong), name)
        balance = -into[strong] * sp.Add(*[into[i] * summed(i) for i in bonds if i != strong])
        self.define(summed(strong), balance, name)
        self.aliases[f"{name}.{'e' if zero else 'f'}"] = common(strong)

    def two_port_bonds(self, element: Element) -> tuple[int, int]:
        bonds = self.graph.bonds_of(element.name)
        first = next(i for i in bonds if self.graph.bonds[i].head == element.name)
        second = next(i for i in bonds if self.graph.bonds[i].tail == element.name)
        return first, second

    def two_port_aliases(self, element: Element, first: int, second: int) -> None:
        name = element.name
        self.aliases[f"{name}.e1"] = self.effort(first)
        self.aliases[f"{name}.f1"] = self.flow(first)
        self.aliases[f"{name}.e2"] = self.effort(second)
        self.aliases[f"{name}.f2"] = self.flow(second)
        self.aliases[f"{name}.power"] = self.effort(first) * self.flow(first)

    def transformer(self, element: Element) -> None:
        # e1 = m e2, f2 = m f1
        first, second = self.two_port_bonds(element)
        m = element.laws["modulus"]
        e1, f1, e2, f2 = (self.effort(first), self.flow(first),
                          self.effort(second), self.flow(second))
        if self.causal.sets_effort(element.name, second):  # receives e1 and f2
            self.define(e2, e1 / m, element.name)
            self.define(f1, f2 / m, element.name)
        else:  # receives e2 and f1
            self.define(e1, m * e2, element.name)
            self.define(f2, m * f1, element.name)
        self.two_port_aliases(element, first, second)

    def gyrator(self, element: Element) -> None:
        # e1 = r f2, e2 = r f1
        first, second = self.two_port_bonds(element)
        r = element.laws["modulus"]
        e1, f1, e2, f2 = (self.effort(first), self.flow(first),
                          self.effort(second), self.flow(second))
        if self.causal.sets_effort(element.name, first):  # flows in, efforts out
            self.define(e1, r * f2, element.name)
            self.define(e2, r * f1, element.name)
        else:  # efforts in, flows out
            self.define(f2, e1 / r, element.name)
            self.define(f1, e2 / r, element.name)
        self.two_port_aliases(element, first, second)

    # ------------------------------------------------------------ sorting
    def sort(self) -> tuple[list[tuple[sp.Symbol, sp.Expr]], list[AlgebraicLoop]]:
        variables = list(self.definitions)
        known = set(variables)
        dependencies = {v: [s for s in self.definitions[v].free_symbols if s in known]
                        for v in variables}
        ordered: list[tuple[sp.Symbol, sp.Expr]] = []
        loops: list[AlgebraicLoop] = []
        for component in strongly_connected_components(variables, dependencies):
            if len(component) == 1 and component[0] not in dependencies[component[0]]:
                ordered.append((component[0], self.definitions[component[0]]))
                continue
            solution, loop = self.solve_loop(component)
            ordered.extend(solution)
            loops.append(loop)
        return ordered, loops

    def solve_loop(self, unknowns: list[sp.Symbol]):
        elements = tuple(dict.fromkeys(e for v in unknowns for e in self.origin[v]))
        equations = [v - self.definitions[v] for v in unknowns]
        where = f"model {self.graph.name!r}"
        try:
            matrix, rhs = sp.linear_eq_to_matrix(equations, unknowns)
        except (sp.polys.polyerrors.PolynomialError, ValueError):
            raise AlgebraicLoopError(
                f"nonlinear algebraic loop through {', '.join(elements)}; add a storage "
                "element to break it or linearise the laws involved", where) from None
        if len(unknowns) <= 8 and sp.simplify(matrix.det()) == 0:
            raise AlgebraicLoopError(
                f"singular algebraic loop through {', '.join(elements)}: the efforts and "
                "flows of this loop are not determined (check the junction structure)", where)
        values = matrix.LUsolve(rhs)
        solution = [(v, sp.cancel(values[i])) for i, v in enumerate(unknowns)]
        return solution, AlgebraicLoop(tuple(v.name for v in unknowns), elements)

    # ------------------------------------------------------------ outputs
    def outputs(self) -> dict[str, sp.Expr]:
        outputs: dict[str, sp.Expr] = {}
        for element in self.graph.elements.values():
            for variable in exposed_variables(element.kind):
                key = f"{element.name}.{variable}"
                if key in self.aliases:
                    outputs[key] = symbol(key)
        for state in self.states:
            outputs[state.name] = state.symbol
        for name in self.graph.signals:
            outputs[name] = symbol(name)
        return outputs
