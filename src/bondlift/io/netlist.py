"""The netlist file: a bond graph as YAML.

.. code-block:: yaml

    bondgraph: msd                      # model name
    parameters: {m: 2.0, k: "50 N/m", c: 1.5}
    elements:
      force:  {type: Se, effort: "10*step(0.5)"}
      j:      {type: "1"}
      mass:   {type: I, inertia: m}
      spring: {type: C, stiffness: k}
      damper: {type: R, resistance: c}
    bonds: [[force, j], [j, mass], [j, spring], [j, damper]]
    signals: {}
    integrators: {}
    initial: {mass: 0.0, spring: 0.0}
    outputs: [mass.f, spring.e, spring.q]
    simulate: {t_end: 5.0, dt_out: 0.01}

Reusable sub-graphs go under ``components:`` (each a netlist body with ``ports``
and optional ``inputs``); an element whose ``type`` names a component (or a
registered library component) is an instance, its other keys parameter
overrides, ``inputs:`` its input bindings. A bond may be ``{from, to, stroke}``.
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from bondlift.core.elements import (
    LAW_UNITS,
    LOCAL_VARIABLES,
    ElementType,
    article,
    law_units_text,
)
from bondlift.core.expressions import symbol
from bondlift.core.graph import BondGraph, element_type_of
from bondlift.core.printing import to_text
from bondlift.errors import BondliftError, NetlistError, UnitError, closest, did_you_mean
from bondlift.io.files import atomic_write
from bondlift.io.yamlfile import load_yaml, read_text
from bondlift.units import is_quantity_text, to_si

TOP_KEYS = ("bondgraph", "parameters", "components", "elements", "bonds", "signals",
            "integrators", "initial", "outputs", "simulate", "description")
COMPONENT_KEYS = ("parameters", "elements", "bonds", "signals", "integrators", "initial",
                  "ports", "inputs", "description")
SIMULATE_KEYS = ("t_end", "dt_out", "method", "rtol", "atol", "stop_when", "prefer_states",
                 "implicit_solve")
IMPLICIT_SOLVES = ("lu", "qr")

ComponentFactory = Callable[..., BondGraph]
METHODS = ("cvodes", "adams", "RK45", "DOP853", "Radau", "BDF", "LSODA")


@dataclass
class SimulationOptions:
    """The ``simulate:`` section: run length, output step, solver and stop events.

    Attributes
    ----------
    t_end
        Final time (s).
    dt_out
        Output interval (s); ``None`` for t_end / 500.
    method, rtol, atol
        Solver and tolerances.
    stop_when
        Stop events as ``(name, expression, direction)``.
    prefer_states
        States to keep independent when ideal constraints are partitioned (the driven
        body's momentum, say); see :func:`bondlift.numerics.compiled.compile_system`.
    implicit_solve
        ``"lu"`` (default: the symbolic LU in static pivots) or ``"qr"`` (the sparse QR,
        which needs no pivots) for the implicit systems:
        ``compile_system(pivoting=implicit_solve == "lu")``.
    """

    t_end: float = 1.0
    dt_out: float | None = None
    method: str = "cvodes"
    rtol: float = 1e-6
    atol: float = 1e-8
    stop_when: list[tuple[str, str, int]] = field(default_factory=list)
    prefer_states: list[str] = field(default_factory=list)
    implicit_solve: str = "lu"

    @property
    def pivoting(self) -> bool:
        """Whether the implicit systems are solved by the static-pivot LU."""
        return self.implicit_solve == "lu"

    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> SimulationOptions:
        for key in data:
            if key not in SIMULATE_KEYS:
                raise _unknown_key(key, SIMULATE_KEYS, "simulate")
        options = cls()
        for key in ("t_end", "dt_out"):
            if key in data:
                setattr(options, key, to_si(data[key], f"simulate.{key}", "s"))
        for key in ("rtol", "atol"):
            if key in data:
                value = to_si(data[key], f"simulate.{key}", "")
                if not value > 0:
                    raise NetlistError(f"must be positive, got {value}", f"simulate.{key}")
                setattr(options, key, value)
        if "method" in data:
            if data["method"] not in METHODS:
                raise NetlistError(f"unknown solver {_short(data['method'])} (choose from "
                                   f"{', '.join(METHODS)})", "simulate.method")
            options.method = data["method"]
        events = data.get("stop_when") or []
        events = [events] if isinstance(events, str | Mapping) else events
        for index, event in enumerate(events):
            options.stop_when.append(_stop_event(index, event))
        preferred = data.get("prefer_states") or []
        preferred = [preferred] if isinstance(preferred, str) else preferred
        if not isinstance(preferred, list) or not all(isinstance(p, str) for p in preferred):
            raise NetlistError("give a state name or a list of them, e.g. [crank.w.p]",
                               "simulate.prefer_states")
        options.prefer_states = list(preferred)
        if "implicit_solve" in data:
            if data["implicit_solve"] not in IMPLICIT_SOLVES:
                raise NetlistError(f"unknown implicit solve {_short(data['implicit_solve'])} "
                                   f"(choose from {', '.join(IMPLICIT_SOLVES)})",
                                   "simulate.implicit_solve")
            options.implicit_solve = data["implicit_solve"]
        return options

    def to_mapping(self) -> dict[str, Any]:
        data: dict[str, Any] = {"t_end": self.t_end}
        if self.dt_out is not None:
            data["dt_out"] = self.dt_out
        data.update(method=self.method, rtol=self.rtol, atol=self.atol)
        if self.stop_when:
            data["stop_when"] = [{"name": n, "when": e, "direction": d}
                                 for n, e, d in self.stop_when]
        if self.prefer_states:
            data["prefer_states"] = list(self.prefer_states)
        if self.implicit_solve != "lu":
            data["implicit_solve"] = self.implicit_solve
        return data


def _stop_event(index: int, event: Any) -> tuple[str, str, int]:
    where = f"simulate.stop_when[{index}]"
    if isinstance(event, str):
        return (f"event{index + 1}", event, 0)
    spec = _mapping(event, where)
    for key in spec:
        if key not in ("name", "when", "direction"):
            raise _unknown_key(key, ("name", "when", "direction"), where)
    if "when" not in spec:
        raise NetlistError("a stop event needs 'when: EXPRESSION' (stops where it crosses 0)",
                           where)
    direction = spec.get("direction", 0)
    if direction not in (-1, 0, 1):
        raise NetlistError("direction is -1 (falling), 0 (any) or 1 (rising)", where)
    return (str(spec.get("name", f"event{index + 1}")), str(spec["when"]), int(direction))


@dataclass
class Netlist:
    """A parsed netlist: the bond graph, the outputs to record and run options."""

    graph: BondGraph
    outputs: list[str] = field(default_factory=list)
    simulation: SimulationOptions = field(default_factory=SimulationOptions)
    source: str = ""


def _unknown_key(key: str, allowed, where: str) -> NetlistError:
    match = closest(key, allowed)
    hint = f"; did you mean {match!r}?" if match else f"; allowed: {', '.join(allowed)}"
    return NetlistError(f"unknown key {_short(key)}{hint}", where)


MAX_QUOTED = 60  # characters of a bad value or name quoted in a message
MAX_MESSAGE = 400  # characters of a message's text, and of its 'where', at the most
MAX_NAME = 200  # characters of a bond's end (an element or INSTANCE.PORT name)


def _short(value: Any) -> str:
    """``repr(value)``, cut to :data:`MAX_QUOTED` characters: messages quote an excerpt."""
    text = repr(value)
    return text if len(text) <= MAX_QUOTED else f"{text[:MAX_QUOTED]}... ({len(text)} characters)"


def _shortened(exc: BondliftError) -> BondliftError:
    """``exc`` with its message and place cut to :data:`MAX_MESSAGE` characters each."""
    if len(exc.message) <= MAX_MESSAGE and len(exc.where) <= MAX_MESSAGE:
        return exc
    clone = type(exc).__new__(type(exc))
    clone.__dict__.update(exc.__dict__)

    def cut(text: str) -> str:
        return text if len(text) <= MAX_MESSAGE else text[:MAX_MESSAGE] + "..."

    BondliftError.__init__(clone, cut(exc.message), cut(exc.where))
    return clone


def _mapping(value: Any, where: str) -> dict:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise NetlistError(f"expected a mapping (key: value), got {type(value).__name__}", where)
    return dict(value)


def load_netlist(path: str | Path,
                 library: Mapping[str, ComponentFactory] | None = None) -> Netlist:
    """Read a netlist file.

    Parameters
    ----------
    path
        The YAML file.
    library
        Component factories by type name (``RigidLink``, ...), for library instances.

    Raises
    ------
    BondliftError
        Any problem, located as ``FILE: element 'x': ...``.
    """
    path = Path(path)
    text = read_text(path)
    try:
        return parse_netlist(text, library, source=str(path))
    except BondliftError as exc:
        raise exc.located(str(path)) from None


def parse_netlist(text: str, library: Mapping[str, ComponentFactory] | None = None,
                  source: str = "") -> Netlist:
    """Parse netlist text (see :func:`load_netlist`).

    Parameters
    ----------
    text
        The YAML text of a netlist.
    library
        Component factories by ``type`` name (e.g. ``bondlift.library.COMPONENTS``).
    source
        Where the text came from (a file name), for messages.
    """
    try:
        return _parse(text, library, source)
    except BondliftError as exc:
        raise _shortened(exc) from None


def _parse(text: str, library: Mapping[str, ComponentFactory] | None, source: str) -> Netlist:
    try:
        data = load_yaml(text)
    except BondliftError as exc:
        raise NetlistError(exc.message) from None
    if not isinstance(data, Mapping) or "bondgraph" not in data:
        raise NetlistError("a netlist is a mapping that starts with 'bondgraph: NAME'")
    _check_finite(data, "")
    for key in data:
        if key not in TOP_KEYS:
            raise _unknown_key(key, TOP_KEYS, "top level")
    components: dict[str, BondGraph] = {}
    units: dict[str, dict[str, str]] = {}  # component -> parameter -> its quantity text
    for name, body in _mapping(data.get("components"), "components").items():
        components[name] = _build_graph(str(name), _mapping(body, f"component {name!r}"),
                                        components, library or {}, COMPONENT_KEYS, units)
    body = {k: v for k, v in data.items() if k in COMPONENT_KEYS}
    graph = _build_graph(str(data["bondgraph"]), body, components, library or {},
                         COMPONENT_KEYS, units)
    outputs = data.get("outputs") or []
    if not isinstance(outputs, list) or not all(isinstance(o, str) for o in outputs):
        raise NetlistError("outputs must be a list of names such as mass.f", "outputs")
    simulation = SimulationOptions.from_mapping(_mapping(data.get("simulate"), "simulate"))
    return Netlist(graph, list(outputs), simulation, source)


def _build_graph(name: str, body: dict, components: Mapping[str, BondGraph],
                 library: Mapping[str, ComponentFactory], keys,
                 units: dict[str, dict[str, str]]) -> BondGraph:
    for key in body:
        if key not in keys:
            raise _unknown_key(key, keys, f"component {name!r}")
    graph = BondGraph(name)
    declared = units.setdefault(name, {})
    for key, value in _mapping(body.get("parameters"), "parameters").items():
        graph.parameter(str(key), value)
        if isinstance(value, str) and is_quantity_text(value):
            declared[str(key)] = value
    for key, value in _mapping(body.get("inputs"), "inputs").items():
        graph.declare_input(str(key), value)
    for key, value in _mapping(body.get("elements"), "elements").items():
        _add_element(graph, str(key), value, components, library, units, declared)
    for key, value in _mapping(body.get("signals"), "signals").items():
        graph.signal(str(key), value)
    for key, value in _mapping(body.get("integrators"), "integrators").items():
        spec = _mapping(value, f"integrator {key!r}")
        for sub in spec:
            if sub not in ("rate", "initial"):
                raise _unknown_key(sub, ("rate", "initial"), f"integrator {key!r}")
        if "rate" not in spec:
            raise NetlistError("an integrator needs 'rate'", f"integrator {key!r}")
        graph.integrator(str(key), spec["rate"], spec.get("initial", 0.0))
    bonds = body.get("bonds") or []
    if not isinstance(bonds, list):
        raise NetlistError("bonds must be a list of [from, to] pairs", "bonds")
    for index, bond in enumerate(bonds):
        _add_bond(graph, index, bond)
    for key, value in _mapping(body.get("initial"), "initial").items():
        graph.set_initial(str(key), value)
    for key, value in _mapping(body.get("ports"), "ports").items():
        graph.expose(str(key), str(value))
    return graph


def _add_element(graph: BondGraph, name: str, spec: Any, components, library,
                 units: Mapping[str, Mapping[str, str]], declared: Mapping[str, str]) -> None:
    where = f"element {name!r}"
    spec = _mapping(spec, where)
    if "type" not in spec:
        raise NetlistError("every element needs a 'type' (Se Sf MSe MSf C I R TF MTF GY MGY "
                           "0 1, or a component name)", where)
    kind = str(spec.pop("type"))
    description = str(spec.pop("description", ""))
    if kind in components or kind in library:
        inputs = _mapping(spec.pop("inputs", None), f"{where}, inputs")
        if kind in components:
            component = components[kind]
            for key, value in spec.items():
                _check_override_units(kind, str(key), value, units.get(kind, {}), where)
        else:
            component = build_component(kind, library[kind], spec, where)
        overrides = spec if kind in components else {}
        graph.instantiate(name, component, overrides, inputs)
        return
    if kind not in [t.value for t in ElementType]:
        known = [t.value for t in ElementType] + sorted(components) + sorted(library)
        match = closest(kind, known)
        hint = f" (did you mean {match!r}?)" if match else f" (valid: {', '.join(known)})"
        raise NetlistError(f"unknown element type {_short(kind)}{hint}", where)
    element_type = element_type_of(kind, where)
    graph.add(name, element_type, description, **spec)
    for key, value in spec.items():
        if key in LAW_UNITS and key != "description":
            _check_law(graph, name, element_type, str(key), value, declared)


def build_component(kind: str, factory: ComponentFactory, arguments: Mapping[str, Any],
                    where: str = "") -> BondGraph:
    """Call a library component's factory with ``arguments``, checked against its signature.

    An unknown or missing argument is a :class:`NetlistError` naming the component, the
    argument and the ones it accepts (not a ``TypeError``).

    Parameters
    ----------
    kind
        The component's type name (``PointMass``), for messages.
    factory
        The function that builds it.
    arguments
        Its arguments by name (numbers in SI or strings with units).
    where
        The element being built, for messages.

    Returns
    -------
    BondGraph
        The component.

    Raises
    ------
    NetlistError
        An argument the factory does not take, or a required one missing.
    """
    location = f"{where}, type {kind}" if where else f"component {kind}"
    try:
        signature = inspect.signature(factory)
    except (TypeError, ValueError):  # a builtin or an odd callable: call it as it is
        return factory(**arguments)
    parameters = signature.parameters
    accepts_any = any(p.kind is p.VAR_KEYWORD for p in parameters.values())
    named = [n for n, p in parameters.items()
             if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    accepted = ", ".join(named) or "none"
    for key in arguments:
        if not accepts_any and key not in named:
            raise NetlistError(f"{kind} has no argument {_short(key)}"
                               f"{did_you_mean(str(key), named)}; it takes: {accepted}",
                               location)
    missing = [n for n in named if parameters[n].default is inspect.Parameter.empty
               and n not in arguments]
    if missing:
        raise NetlistError(f"{kind} needs {', '.join(repr(m) for m in missing)} (it takes: "
                           f"{accepted})", location)
    try:
        return factory(**arguments)
    except BondliftError as exc:
        raise exc.located(location) from None
    except (TypeError, ValueError, AttributeError) as exc:
        # a value of the wrong kind (a number where a list goes) that the factory did not
        # check: say which component and what it said, in one line
        given = ", ".join(f"{key}={_short(value)}" for key, value in arguments.items())
        raise NetlistError(f"{kind} cannot be built from {given or 'no arguments'} "
                           f"({type(exc).__name__}: {' '.join(str(exc).split())[:120]}); "
                           "check the arguments' kinds and units", location) from None


def _check_finite(value: Any, path: str, seen: set[int] | None = None) -> None:
    """Refuse NaN and infinite numbers anywhere in the document, naming where they are.

    A YAML alias is the same object as its anchor: each container is visited once, or a
    few aliases of aliases would be walked millions of times.
    """
    if isinstance(value, float) and not math.isfinite(value):
        raise NetlistError(f"{value} is not a finite number; give a finite value",
                           path or "top level")
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 1e300:
        raise NetlistError("the number is too large for double precision", path or "top level")
    if not isinstance(value, Mapping | list):
        return
    seen = set() if seen is None else seen
    if id(value) in seen:
        return
    seen.add(id(value))
    if isinstance(value, Mapping):
        for key, item in value.items():
            _check_finite(item, f"{path}.{str(key)[:40]}" if path else str(key)[:40], seen)
    else:
        for index, item in enumerate(value):
            _check_finite(item, f"{path}[{index}]", seen)


def _dimension_matches(text: str, units: tuple[str, ...], where: str) -> bool:
    for unit in units:
        try:
            to_si(text, where, unit)
        except UnitError:
            continue
        return True
    return False


def _check_override_units(kind: str, key: str, value: Any, declared: Mapping[str, str],
                          where: str) -> None:
    """An override given with units must have the units its component declared."""
    if not (isinstance(value, str) and is_quantity_text(value)) or key not in declared:
        return
    unit = declared[key].split(None, 1)[1]
    if not _dimension_matches(value, (unit,), where):
        raise UnitError(f"{_short(value)} is not in the units of {kind}'s parameter {key!r} "
                        f"({declared[key]!r}); give it in {unit} or compatible units",
                        f"{where}, {key}")


def _check_law(graph: BondGraph, name: str, kind: ElementType, key: str, value: Any,
               declared: Mapping[str, str]) -> None:
    """Units of a law against the element's law, and constant laws' signs.

    A quantity text (``"5 kg"``) or a parameter declared with units (``k: "5 kg"``,
    ``stiffness: k``) must have the units of the law in one of the energy domains; a law
    that is a constant, or depends on parameters only, must be physical
    (:data:`~bondlift.core.elements.LAW_BOUNDS`): :meth:`BondGraph.add` checks that, and
    bounds a parameter that is a whole law, so a run-time override
    (``simulate(..., parameters=...)``) is checked too.
    """
    where = f"element {name!r}, {key}"
    parameter = value.strip() if isinstance(value, str) else ""
    text = value if isinstance(value, str) and is_quantity_text(value) else \
        declared.get(parameter)
    if text is not None and not _dimension_matches(text, LAW_UNITS[key], where):
        source = f"parameter {parameter!r} is {_short(text)}" if parameter in declared \
            else _short(text)
        raise UnitError(f"{source}, not in the units of {article(kind)} {kind.value}'s {key}: "
                        f"{law_units_text(key)}", where)
    # the law's value and sign: BondGraph.add (core.graph) checked them


def _add_bond(graph: BondGraph, index: int, bond: Any) -> None:
    where = f"bond {index + 1}"
    if isinstance(bond, list | tuple):
        if len(bond) != 2:
            raise NetlistError(f"a bond is [from, to], got {_short(bond)}", where)
        graph.connect(_endpoint(bond[0], where), _endpoint(bond[1], where))
        return
    spec = _mapping(bond, where)
    for key in spec:
        if key not in ("from", "to", "stroke"):
            raise _unknown_key(key, ("from", "to", "stroke"), where)
    if "from" not in spec or "to" not in spec:
        raise NetlistError("a bond needs 'from' and 'to'", where)
    graph.connect(_endpoint(spec["from"], where), _endpoint(spec["to"], where),
                  spec.get("stroke"))


_ENDPOINT = re.compile(r"[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*")


def _endpoint(value: Any, where: str) -> str:
    """A bond's end: an element name or ``instance.port``, checked before it is used."""
    text = str(value) if isinstance(value, str | int) and not isinstance(value, bool) else ""
    if len(text) > MAX_NAME or not _ENDPOINT.fullmatch(text):
        raise NetlistError(f"{_short(value)} is not an element name or INSTANCE.PORT", where)
    return text


# ---------------------------------------------------------------------- writing
def netlist_dict(graph: BondGraph, outputs: list[str] | None = None,
                 simulation: SimulationOptions | None = None) -> dict:
    """The netlist mapping of ``graph``, flattened (components expanded).

    Parameters
    ----------
    graph
        The bond graph to write.
    outputs
        Signal names for the ``outputs:`` list, if any.
    simulation
        Options for the ``simulate:`` section, if any.
    """
    flat = graph.flatten()
    data: dict[str, Any] = {"bondgraph": flat.name}
    data["parameters"] = {name: float(value) for name, value in flat.parameters.items()}
    elements = {}
    for element in flat.elements.values():
        entry: dict[str, Any] = {"type": element.kind.value}
        for key, law in element.laws.items():
            entry[key] = _law_text(element.name, element.kind, key, law)
        if element.description:
            entry["description"] = element.description
        if element.constraint:
            entry["constraint"] = True
        elements[element.name] = entry
    data["elements"] = elements
    data["bonds"] = [[b.tail, b.head] if b.stroke is None else
                     {"from": b.tail, "to": b.head, "stroke": b.stroke} for b in flat.bonds]
    data["signals"] = {name: to_text(expr) for name, expr in flat.signals.items()}
    data["integrators"] = {name: {"rate": to_text(i.rate), "initial": to_text(i.initial)}
                           for name, i in flat.integrators.items()}
    data["initial"] = {name: to_text(value) for name, value in flat.initial.items()}
    if outputs:
        data["outputs"] = list(outputs)
    if simulation is not None:
        data["simulate"] = simulation.to_mapping()
    return data


def _law_text(name: str, kind: ElementType, key: str, law) -> str:
    local = LOCAL_VARIABLES.get(kind, {}).get(key, ())
    return to_text(law.xreplace({symbol(f"{name}.{short}"): symbol(short) for short in local}))


def save_netlist(graph: BondGraph, path: str | Path, outputs: list[str] | None = None,
                 simulation: SimulationOptions | None = None) -> None:
    """Write ``graph`` (flattened) as a netlist file, atomically.

    Parameters
    ----------
    graph
        The bond graph to write.
    path
        The YAML file to write.
    outputs
        Signal names for the ``outputs:`` list, if any.
    simulation
        Options for the ``simulate:`` section, if any.
    """
    data = netlist_dict(graph, outputs, simulation)
    with atomic_write(path) as handle:
        yaml.safe_dump(data, handle, sort_keys=False, default_flow_style=None, width=100)
