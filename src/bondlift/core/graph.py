"""The bond graph description: elements, bonds, parameters, signals, components.

A :class:`BondGraph` is a description only. It is built with small verbs
(:meth:`~BondGraph.add`, :meth:`~BondGraph.connect`, :meth:`~BondGraph.signal`,
:meth:`~BondGraph.integrator`, :meth:`~BondGraph.instantiate`), checked by
:meth:`~BondGraph.validate` and turned into one flat graph of named elements by
:meth:`~BondGraph.flatten`. Later stages (causality, equations, numerics) take
the flat graph and never change it.

A bond graph with :meth:`~BondGraph.expose`\\ d ports and declared inputs is a
*component*: instantiate it any number of times inside another graph; its names
are prefixed with the instance name (``link1.omega``).
"""

from __future__ import annotations

import keyword
import re
from dataclasses import dataclass, field

import sympy as sp

from bondlift.core.elements import (
    CONSTITUTIVE_LAWS,
    LAW_BOUNDS,
    LOCAL_VARIABLES,
    Bond,
    Element,
    ElementType,
    check_law_value,
    exposed_variables,
)
from bondlift.core.expressions import (
    FUNCTIONS,
    RESERVED,
    TIME,
    excerpt,
    names_in,
    parse_expression,
    symbol,
)
from bondlift.errors import ModelError, check_bound, did_you_mean
from bondlift.units import is_quantity_text, to_si, unit_of

# Dotted names are paths into component instances, as written by a flattened netlist.
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$")


def check_name(name: str, what: str) -> str:
    """Return ``name`` if it is a valid identifier for ``what``; else raise ModelError.

    Parameters
    ----------
    name
        The name to check: letters, digits and ``_``, parts joined by ``.``.
    what
        What is named (``"element"``, ``"parameter"``, ...), for the message.
    """
    if (not isinstance(name, str) or not _NAME.match(name)
            or any(keyword.iskeyword(part) for part in name.split("."))):
        raise ModelError(f"{name!r} is not a valid name (letters, digits and _, "
                         "not starting with a digit)", what)
    if name in RESERVED or name in FUNCTIONS:
        raise ModelError(f"{name!r} is reserved (time, pi or a function name); rename it", what)
    return name


@dataclass(frozen=True)
class Integrator:
    """An integrated signal: ``d(name)/dt = rate``, ``name(0) = initial``."""

    rate: sp.Expr
    initial: sp.Expr


@dataclass(frozen=True)
class Instance:
    """A component placed in a graph under ``name``."""

    name: str
    component: BondGraph
    parameters: dict[str, sp.Expr]
    inputs: dict[str, sp.Expr]


@dataclass
class BondGraph:
    """A bond graph model (or component) description.

    Parameters
    ----------
    name
        Model name.

    Examples
    --------
    >>> bg = BondGraph("msd")
    >>> bg.parameter("m", 2.0); bg.parameter("k", "50 N/m")
    >>> bg.add("force", "Se", effort="10*step(0.5)"); bg.add("j", "1")
    >>> bg.add("mass", "I", inertia="m"); bg.add("spring", "C", stiffness="k")
    >>> for element in ("force", "mass", "spring"):
    ...     bg.connect(element, "j") if element == "force" else bg.connect("j", element)
    """

    name: str
    parameters: dict[str, float] = field(default_factory=dict)
    elements: dict[str, Element] = field(default_factory=dict)
    bonds: list[Bond] = field(default_factory=list)
    signals: dict[str, sp.Expr] = field(default_factory=dict)
    integrators: dict[str, Integrator] = field(default_factory=dict)
    initial: dict[str, sp.Expr] = field(default_factory=dict)
    ports: dict[str, str] = field(default_factory=dict)
    inputs: dict[str, sp.Expr | None] = field(default_factory=dict)
    instances: dict[str, Instance] = field(default_factory=dict)
    bounds: dict[str, tuple[float, bool]] = field(default_factory=dict)
    units: dict[str, str] = field(default_factory=dict)

    # ------------------------------------------------------------------ building
    def _check_new(self, name: str, what: str) -> None:
        check_name(name, what)
        taken = (self.parameters, self.elements, self.signals, self.integrators,
                 self.inputs, self.instances)
        if any(name in names for names in taken):
            raise ModelError(f"the name {name!r} is already used in {self.name!r}; "
                             "names of parameters, elements, signals, integrators, inputs "
                             "and instances must be distinct", what)

    def parameter(self, name: str, value: float | str, minimum: float | None = None,
                  strict: bool = True) -> None:
        """Declare parameter ``name`` with a value in SI, or a string with units.

        Parameters
        ----------
        name, value
            Name and value (SI number, or a string with units).
        minimum
            Lower bound checked now and whenever the parameter is overridden at run time
            (``simulate(..., parameters=...)``); ``strict`` excludes the bound itself.
        """
        where = f"parameter {name!r}"
        self._check_new(name, where)
        self.parameters[name] = to_si(value, where)
        unit = unit_of(value) if isinstance(value, str) else None
        if unit is not None:  # declared with units: a value given later must have them too
            self.units[name] = unit
        if minimum is not None:
            self.bounds[name] = (float(minimum), strict)
            check_bound(self.parameters[name], float(minimum), strict, where)

    def add(self, name: str, kind: str | ElementType, description: str = "",
            constraint: bool = False, **laws: str | float) -> None:
        """Add element ``name`` of type ``kind`` with its constitutive attributes.

        Parameters
        ----------
        name
            Element name.
        kind
            ``Se Sf MSe MSf C I R TF MTF GY MGY 0 1``.
        description
            Free text.
        constraint
            Sf/MSf only: hold the flow by an unknown effort (a Lagrange multiplier)
            instead of imposing it causally; see :class:`~bondlift.core.elements.Element`.
        **laws
            ``effort``/``flow`` (sources), ``stiffness``/``compliance``/``effort`` (C),
            ``inertia``/``flow`` (I), ``resistance``/``conductance``/``effort``/``flow``
            (R), ``modulus`` (TF, MTF, GY, MGY): numbers or expressions.
        """
        where = f"element {name!r}"
        self._check_new(name, where)
        element_type = element_type_of(kind, where)
        allowed = CONSTITUTIVE_LAWS[element_type]
        for key in laws:
            if key not in allowed:
                hint = f"allowed: {', '.join(allowed)}" if allowed else "it takes no attributes"
                raise ModelError(f"{element_type.value} has no attribute {key!r} ({hint})", where)
        if allowed and len(laws) != 1:
            given = ", ".join(laws) or "none"
            raise ModelError(f"{element_type.value} needs exactly one of {', '.join(allowed)} "
                             f"(given: {given})", where)
        parsed = {key: self._localised(name, element_type, key, value, where)
                  for key, value in laws.items()}
        for key, law in parsed.items():
            self._check_constant_law(element_type, key, law, f"{where}, {key}")
        if constraint and element_type not in (ElementType.SF, ElementType.MSF):
            raise ModelError("only Sf and MSf can be ideal constraints", where)
        self.elements[name] = Element(name, element_type, parsed, description, bool(constraint))

    def _check_constant_law(self, kind: ElementType, key: str, law: sp.Expr,
                            where: str) -> None:
        """A law that is a number, or depends on declared parameters only, must be
        physical (:func:`~bondlift.core.elements.check_law_value`); a law that is one
        parameter bounds it, so a run-time override is checked too. A law of states,
        time or signals is left to the solver."""
        names = {str(s) for s in law.free_symbols}
        if not names <= set(self.parameters):
            return
        try:
            number = float(law.xreplace({symbol(n): self.parameters[n] for n in names}))
        except (TypeError, ValueError):  # not real (zoo, nan of 0/0): the compiler names it
            return
        shown = where if not names else f"{where} = {', '.join(sorted(names))}"
        check_law_value(kind, key, number, shown)
        if key in LAW_BOUNDS and law.is_Symbol and str(law) not in self.bounds:
            bound, strict, _ = LAW_BOUNDS[key]
            self.bounds[str(law)] = (bound, strict)

    @staticmethod
    def _localised(name: str, kind: ElementType, key: str, value: str | float,
                   where: str) -> sp.Expr:
        expression = parse_expression(_number_or_text(value, f"{where}, {key}"), f"{where}, {key}")
        local = LOCAL_VARIABLES.get(kind, {}).get(key, ())
        return expression.subs({symbol(short): symbol(f"{name}.{short}") for short in local})

    def connect(self, tail: str, head: str, stroke: str | None = None) -> None:
        """Add a bond with power positive from ``tail`` to ``head``.

        Parameters
        ----------
        tail, head
            Element names, or ``instance.port`` of a component instance.
        stroke
            Fix the causal stroke at ``"head"`` (tail sets the effort) or ``"tail"``.
        """
        if stroke not in (None, "head", "tail"):
            raise ModelError(f"stroke must be 'head', 'tail' or None, not {stroke!r}",
                             f"bond {tail} -> {head}")
        self.bonds.append(Bond(tail, head, stroke))

    def signal(self, name: str, expression: str | float) -> None:
        """Declare an algebraic signal ``name = expression``."""
        where = f"signal {name!r}"
        self._check_new(name, where)
        self.signals[name] = parse_expression(expression, where)

    def integrator(self, name: str, rate: str | float, initial: str | float = 0.0) -> None:
        """Declare an integrator state: ``d(name)/dt = rate``, ``name(0) = initial``."""
        where = f"integrator {name!r}"
        self._check_new(name, where)
        self.integrators[name] = Integrator(parse_expression(rate, f"{where}, rate"),
                                            parse_expression(_number_or_text(initial, where),
                                                             f"{where}, initial"))

    def set_initial(self, name: str, value: str | float) -> None:
        """Set the initial momentum (I) or displacement (C) of element ``name``."""
        self.initial[name] = parse_expression(_number_or_text(value, f"initial {name!r}"),
                                              f"initial {name!r}")

    def expose(self, port: str, element: str) -> None:
        """Make junction (or element) ``element`` reachable from outside as ``port``."""
        check_name(port, f"port {port!r}")
        if port in self.ports:
            raise ModelError(f"port {port!r} is already exposed", f"component {self.name!r}")
        self.ports[port] = element

    def declare_input(self, name: str, default: str | float | None = None) -> None:
        """Declare a signal input of a component, bound when it is instantiated."""
        where = f"input {name!r}"
        self._check_new(name, where)
        self.inputs[name] = None if default is None else parse_expression(default, where)

    def instantiate(self, name: str, component: BondGraph,
                    parameters: dict[str, str | float] | None = None,
                    inputs: dict[str, str | float] | None = None) -> None:
        """Place ``component`` in this graph as instance ``name``.

        Parameters
        ----------
        name
            Instance name; the component's names become ``name.<inner name>``.
        component
            A bond graph with exposed ports.
        parameters
            Overrides of the component's parameters: numbers (SI or with units) or
            expressions in this graph's names.
        inputs
            Bindings of the component's declared inputs: expressions in this graph's names.
        """
        where = f"instance {name!r} of {component.name!r}"
        self._check_new(name, where)
        overrides: dict[str, sp.Expr] = {}
        for key, value in (parameters or {}).items():
            if key not in component.parameters:
                raise ModelError(f"{component.name!r} has no parameter {key!r} (parameters: "
                                 f"{', '.join(sorted(component.parameters)) or 'none'})", where)
            overrides[key] = parse_expression(
                _number_or_text(value, f"{where}, {key}", component.units.get(key)),
                f"{where}, {key}")
            if key in component.bounds and not overrides[key].free_symbols:
                check_bound(float(overrides[key]), *component.bounds[key],
                            f"instance {name!r}, parameter {key!r}")
        bound: dict[str, sp.Expr] = {}
        for key, value in (inputs or {}).items():
            if key not in component.inputs:
                raise ModelError(f"{component.name!r} has no input {key!r} (inputs: "
                                 f"{', '.join(sorted(component.inputs)) or 'none'})", where)
            bound[key] = parse_expression(value, f"{where}, input {key}")
        for key, default in component.inputs.items():
            if key not in bound and default is None:
                raise ModelError(f"input {key!r} of {component.name!r} is not bound; pass "
                                 f"inputs={{{key!r}: ...}}", where)
        self.instances[name] = Instance(name, component, overrides, bound)

    # ---------------------------------------------------------------- flattening
    def flatten(self) -> BondGraph:
        """Return an equivalent graph with every component instance expanded in place.

        Raises
        ------
        ModelError
            Components nested more than :data:`MAX_COMPONENT_DEPTH` deep, or more than
            :data:`MAX_ELEMENTS` elements once expanded (counted before expanding).
        """
        if self.instances:
            _check_size(self)
        flat = BondGraph(self.name, dict(self.parameters), dict(self.elements),
                         [], dict(self.signals), dict(self.integrators), dict(self.initial),
                         dict(self.ports), dict(self.inputs), bounds=dict(self.bounds),
                         units=dict(self.units))
        port_map: dict[str, str] = {}
        for instance in self.instances.values():
            _merge_instance(flat, instance, port_map)
        for bond in self.bonds:
            flat.bonds.append(Bond(_resolve_port(bond.tail, port_map, self),
                                   _resolve_port(bond.head, port_map, self), bond.stroke))
        return flat

    # ---------------------------------------------------------------- validation
    def validate(self) -> BondGraph:
        """Check the whole description; return the flat graph.

        Raises
        ------
        ModelError, ExpressionError
            Naming the element, bond, parameter or name at fault and what to do.
        """
        flat = self.flatten()
        _validate_flat(flat)
        return flat

    # ---------------------------------------------------------------- queries
    def bonds_of(self, name: str) -> list[int]:
        """Indices of the bonds attached to element ``name``."""
        return [i for i, b in enumerate(self.bonds) if name in (b.tail, b.head)]

    def known_names(self) -> dict[str, str]:
        """Map every name usable in an expression to what it is."""
        names: dict[str, str] = {}
        names.update({n: "parameter" for n in self.parameters})
        names.update({n: "signal" for n in self.signals})
        names.update({n: "integrator" for n in self.integrators})
        names.update({n: "input" for n in self.inputs})
        for element in self.elements.values():
            for variable in exposed_variables(element.kind):
                names[f"{element.name}.{variable}"] = f"{element.kind.value} variable"
        return names


MAX_COMPONENT_DEPTH = 50  # components inside components, at the most
MAX_ELEMENTS = 200_000  # elements of one expanded model, at the most


def _check_size(graph: BondGraph) -> None:
    """Refuse a hierarchy too deep or too large to expand, before expanding it."""
    counts: dict[int, int] = {}

    def count(component: BondGraph, depth: int, where: str) -> int:
        if depth > MAX_COMPONENT_DEPTH:
            raise ModelError(f"components are nested more than {MAX_COMPONENT_DEPTH} levels "
                             "deep; flatten the hierarchy", where)
        key = id(component)
        if key not in counts:
            total = len(component.elements)
            for name, instance in component.instances.items():
                total += count(instance.component, depth + 1, f"{where}.{name}")
                if total > MAX_ELEMENTS:
                    raise ModelError(f"the model expands to more than {MAX_ELEMENTS} elements "
                                     "(components instantiated inside components multiply); "
                                     "give a smaller model", where)
            counts[key] = total
        return counts[key]

    count(graph, 0, f"model {graph.name!r}")


def element_type_of(kind: str | ElementType | int, where: str) -> ElementType:
    """Return the :class:`ElementType` for ``kind`` or raise a ModelError listing valid types.

    Parameters
    ----------
    kind
        An element type or its name (``"C"``, ``"MTF"``, ``"1"``, ...).
    where
        The element, for the message.
    """
    try:
        return ElementType(str(kind))
    except ValueError:
        valid = ", ".join(t.value for t in ElementType)
        raise ModelError(f"unknown element type {kind!r} (valid: {valid})", where) from None


def _number_or_text(value: str | float, where: str, unit: str | None = None) -> str | float:
    if isinstance(value, str) and is_quantity_text(value):
        return to_si(value, where, unit)
    return value


def _resolve_port(endpoint: str, port_map: dict[str, str], graph: BondGraph) -> str:
    if endpoint in port_map:
        return port_map[endpoint]
    head, _, port = endpoint.rpartition(".")
    if head in graph.instances:
        component = graph.instances[head].component
        ports = ", ".join(sorted(component.ports)) or "none"
        raise ModelError(f"component {component.name!r} has no port {port!r} (ports: {ports})",
                         f"bond to {endpoint!r}")
    return endpoint


def _merge_instance(flat: BondGraph, instance: Instance, port_map: dict[str, str]) -> None:
    """Expand ``instance`` into ``flat`` with prefixed names."""
    inner = instance.component.flatten()
    prefix = f"{instance.name}."
    local = set(inner.parameters) | set(inner.signals) | set(inner.integrators)
    local |= set(inner.elements)
    rename: dict[sp.Symbol, sp.Expr] = {}
    for name in local:
        rename[symbol(name)] = symbol(prefix + name)
    for element in inner.elements.values():
        for variable in exposed_variables(element.kind):
            inner_name = f"{element.name}.{variable}"
            rename[symbol(inner_name)] = symbol(prefix + inner_name)
    for key, default in inner.inputs.items():
        rename[symbol(key)] = instance.inputs.get(key, default)
    for key, value in instance.parameters.items():
        if value.free_symbols:  # an expression in the parent's names replaces the parameter
            rename[symbol(key)] = value

    def moved(expression: sp.Expr) -> sp.Expr:
        return expression.xreplace(rename)

    for key, value in inner.parameters.items():
        override = instance.parameters.get(key)
        if override is None:
            flat.parameters[prefix + key] = value
            if key in inner.bounds:
                flat.bounds[prefix + key] = inner.bounds[key]
            if key in inner.units:
                flat.units[prefix + key] = inner.units[key]
        elif not override.free_symbols:
            flat.parameters[prefix + key] = float(override)
            if key in inner.units:
                flat.units[prefix + key] = inner.units[key]
            if key in inner.bounds:
                check_bound(float(override), *inner.bounds[key],
                            f"instance {instance.name!r}, parameter {key!r}")
                flat.bounds[prefix + key] = inner.bounds[key]
    for element in inner.elements.values():
        laws = {key: moved(law) for key, law in element.laws.items()}
        flat.elements[prefix + element.name] = Element(prefix + element.name, element.kind,
                                                       laws, element.description,
                                                       element.constraint)
    for bond in inner.bonds:
        flat.bonds.append(Bond(prefix + bond.tail, prefix + bond.head, bond.stroke))
    for name, expression in inner.signals.items():
        flat.signals[prefix + name] = moved(expression)
    for name, integ in inner.integrators.items():
        flat.integrators[prefix + name] = Integrator(moved(integ.rate), moved(integ.initial))
    for name, value in inner.initial.items():
        flat.initial[prefix + name] = moved(value)
    for port, exposed in inner.ports.items():
        port_map[prefix + port] = prefix + exposed


def _validate_flat(flat: BondGraph) -> None:
    elements = flat.elements
    if not elements and not flat.integrators:
        raise ModelError("the model has no elements and no integrators", f"model {flat.name!r}")
    for index, bond in enumerate(flat.bonds):
        for end in (bond.tail, bond.head):
            if end not in elements:
                close = _closest(end, elements)
                # names cut for the message (a hostile port can expand to thousands)
                raise ModelError(f"bond {index + 1} ({excerpt(bond.tail)} -> "
                                 f"{excerpt(bond.head)}) refers to unknown element "
                                 f"{excerpt(end)}{close}",
                                 f"bond {bond.tail} -> {bond.head}")
        if bond.tail == bond.head:
            raise ModelError("a bond cannot connect an element to itself",
                             f"bond {bond.tail} -> {bond.head}")
    for element in elements.values():
        _validate_ports(flat, element)
    for port, exposed in flat.ports.items():
        if exposed not in elements:
            raise ModelError(f"port {excerpt(port)} exposes unknown element "
                             f"{excerpt(exposed)}", f"component {flat.name!r}")
    _validate_names(flat)


def _validate_ports(flat: BondGraph, element: Element) -> None:
    where = f"element {element.name!r} ({element.kind.value})"
    attached = flat.bonds_of(element.name)
    exposed = element.name in flat.ports.values()
    if element.kind.is_one_port and len(attached) != 1:
        raise ModelError(f"a {element.kind.value} has exactly one bond, found {len(attached)}",
                         where)
    if element.kind.is_two_port:
        inward = [i for i in attached if flat.bonds[i].head == element.name]
        outward = [i for i in attached if flat.bonds[i].tail == element.name]
        if len(inward) != 1 or len(outward) != 1:
            raise ModelError(f"a {element.kind.value} needs exactly two bonds, one pointing in "
                             f"(port 1) and one pointing out (port 2); found {len(inward)} in, "
                             f"{len(outward)} out", where)
    if element.kind.is_junction and not attached and not exposed:
        raise ModelError("junction has no bonds; connect it or remove it", where)


def _validate_names(flat: BondGraph) -> None:
    known = flat.known_names()
    unmodulated = {ElementType.SE, ElementType.SF, ElementType.TF, ElementType.GY}

    def check(expression: sp.Expr, where: str, constant: bool = False) -> None:
        for name in names_in(expression):
            if name not in known:
                raise ModelError(f"unknown name {name!r}{_closest(name, known)}; declare it as a "
                                 "parameter, signal or integrator, or use ELEMENT.e/.f/.p/.q",
                                 where)
            if constant and known[name] != "parameter":
                raise ModelError(f"uses {name!r}, which varies; only parameters and t are "
                                 "allowed here (use the modulated element MSe, MSf, MTF or "
                                 "MGY)", where)

    for element in flat.elements.values():
        for key, law in element.laws.items():
            own = {f"{element.name}.{v}" for vs in LOCAL_VARIABLES.get(element.kind, {}).values()
                   for v in vs}
            law_names = law.xreplace({symbol(n): sp.Integer(1) for n in own})
            check(law_names, f"element {element.name!r}, {key}",
                  constant=element.kind in unmodulated)
    for name, expression in flat.signals.items():
        check(expression, f"signal {name!r}")
    for name, integ in flat.integrators.items():
        check(integ.rate, f"integrator {name!r}, rate")
        check(integ.initial, f"integrator {name!r}, initial", constant=True)
    for name, value in flat.initial.items():
        target = flat.elements.get(name)
        if target is None or not target.kind.is_storage:
            raise ModelError("initial values are given for C (displacement) and I (momentum) "
                             "elements only; integrators take 'initial' themselves",
                             f"initial {name!r}")
        check(value, f"initial {name!r}", constant=True)
    for name, value in flat.inputs.items():
        if value is None:
            raise ModelError("component input is not bound", f"input {name!r}")
    if TIME in flat.parameters:
        raise ModelError("'t' is time and cannot be a parameter", "parameter 't'")


def _closest(name: str, candidates) -> str:
    return did_you_mean(name, candidates)
