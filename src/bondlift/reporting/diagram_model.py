"""What a bond graph diagram shows, before it is laid out or drawn.

:func:`diagram_content` turns a :class:`~bondlift.core.graph.BondGraph` and its
assigned causality into :class:`DiagramContent`: the nodes (elements, component
instances, integrators and inputs that feed modulated elements), the power bonds with
the end each causal stroke sits at, and the signal (activated) bonds. Three views:

- component level (default): the graph's own elements and its component instances,
  each instance one box, joined by the graph's own bonds (the paper's Fig. 9);
- expanded: every element of the flat graph (the bonds of ``bondlift export``);
- one component's inside: the elements of instance ``component`` (the paper's Fig. 5).

Causality comes from :class:`~bondlift.core.causality.CausalGraph`, which stores for
each bond the element that *sets* its effort; the causal stroke sits at the other end,
where the effort acts (CONTRIBUTING.md, "Sign conventions").
"""

from __future__ import annotations

from bondlift.core.causality import CausalGraph, assign_causality
from bondlift.core.elements import LOCAL_VARIABLES, ElementType
from bondlift.core.expressions import names_in
from bondlift.core.graph import BondGraph
from bondlift.core.printing import to_text
from bondlift.errors import CausalityError, ModelError, did_you_mean
from bondlift.reporting.diagram_data import (
    CONSTRAINT,
    DERIVATIVE,
    DiagramContent,
    Node,
    PowerBond,
    SignalBond,
)

__all__ = ["CONSTRAINT", "DERIVATIVE", "DiagramContent", "Node", "PowerBond", "SignalBond",
           "diagram_content"]


def diagram_content(graph: BondGraph | CausalGraph, *, expand: bool = False,
                    component: str | None = None) -> DiagramContent:
    """The nodes, power bonds and signal bonds of one view of ``graph``.

    Parameters
    ----------
    graph
        A bond graph (components expanded for causality) or an assigned
        :class:`CausalGraph` (its flat graph has no components left: every view is the
        expanded one).
    expand
        Draw every element of the flat graph.
    component
        Draw the inside of this component instance (a dotted path such as ``A1`` or
        ``drive.motor``) instead.

    Raises
    ------
    ModelError
        ``component`` names no instance (with the closest name), or is given with
        ``expand``.
    """
    note = ""
    causal: CausalGraph | None
    if isinstance(graph, CausalGraph):
        causal, hierarchy = graph, graph.graph
        flat = graph.graph
    else:
        hierarchy = graph
        flat = graph.validate()
        try:
            causal = assign_causality(graph)
        except CausalityError as error:
            causal = None
            note = f"no causal strokes: {error.message}"
    setter = causal.effort_setter if causal is not None else ("",) * len(flat.bonds)
    derivative = set(causal.derivative_storage) if causal is not None else set()
    constraints = {n for n, e in flat.elements.items() if e.constraint}
    if component is not None and expand:
        raise ModelError("give --expand or --component, not both", "command line")
    if expand or not (hierarchy.instances or component):
        level, prefix, offset, view = flat, "", 0, "expanded"
        if not hierarchy.instances:
            view = "all elements"
    elif component is not None:
        level, prefix, offset = _locate(hierarchy, component)
        view = f"inside {component}" + (f" ({level.name})" if level.name != component else "")
    else:
        level, prefix, view = hierarchy, "", "components"
        offset = _own_offset(hierarchy)[0]
    content = DiagramContent(f"{hierarchy.name}: {view}")
    content.causality_note = note
    _add_nodes(content, level, prefix, derivative, constraints)
    _add_bonds(content, level, prefix, offset, flat, setter)
    _add_signals(content, level, prefix)
    return content


# ------------------------------------------------------------------ where a view sits
def _own_offset(graph: BondGraph) -> tuple[int, dict[str, int]]:
    """Flat index of ``graph``'s own first bond, and of each instance's first bond.

    :meth:`BondGraph.flatten` appends every instance's bonds (flattened, in instance
    order) before the graph's own.
    """
    offsets, count = {}, 0
    for name, instance in graph.instances.items():
        offsets[name] = count
        count += len(instance.component.flatten().bonds)
    return count, offsets


def _locate(graph: BondGraph, path: str) -> tuple[BondGraph, str, int]:
    """The component graph of instance ``path``, its name prefix and first flat bond."""
    level, prefix, offset = graph, "", 0
    for part in path.split("."):
        if part not in level.instances:
            known = [prefix + n for n in level.instances] if level.instances else []
            every = _instance_paths(graph)
            hint = did_you_mean(prefix + part, every) or (
                f" (components: {', '.join(known)})" if known else
                f" ({level.name!r} has no components)")
            raise ModelError(f"no component {prefix + part!r}{hint}", "--component")
        own, offsets = _own_offset(level)
        offset += offsets[part]
        level = level.instances[part].component
        prefix = f"{prefix}{part}."
    return level, prefix, offset + _own_offset(level)[0]


def _instance_paths(graph: BondGraph, prefix: str = "") -> list[str]:
    paths = []
    for name, instance in graph.instances.items():
        paths.append(prefix + name)
        paths += _instance_paths(instance.component, f"{prefix}{name}.")
    return paths


# ------------------------------------------------------------------ nodes
def _add_nodes(content: DiagramContent, level: BondGraph, prefix: str,
               derivative: set[str], constraints: set[str]) -> None:
    exposed: dict[str, list[str]] = {}
    if prefix:
        for port, target in level.ports.items():
            exposed.setdefault(target, []).append(port)
    for name, element in level.elements.items():
        full = prefix + name
        kind = element.kind
        label = kind.value if kind.is_junction else f"{kind.value}:{name}"
        detail = ""
        if kind.is_two_port and element.law is not None:
            detail = f"{'r' if kind.is_gyrator else 'm'} = {_short(to_text(element.law[1]))}"
        content.nodes[full] = Node(full, kind.value, label, detail,
                                   derivative=int(full in derivative),
                                   constraint=int(full in constraints),
                                   ports=tuple(exposed.get(name, ())))
    for name, instance in level.instances.items():
        full = prefix + name
        inside = f"{full}."
        content.nodes[full] = Node(
            full, "component", name, instance.component.name,
            derivative=sum(1 for n in derivative if n.startswith(inside)),
            constraint=sum(1 for n in constraints if n.startswith(inside)))


def _short(text: str, limit: int = 28) -> str:
    return text if len(text) <= limit else text[:limit - 1] + "\u2026"


# ------------------------------------------------------------------ power bonds
def _add_bonds(content: DiagramContent, level: BondGraph, prefix: str, offset: int,
               flat: BondGraph, setter: tuple[str, ...]) -> None:
    for j, bond in enumerate(level.bonds):
        index = offset + j
        tail, tail_port = _endpoint(level, prefix, bond.tail)
        head, head_port = _endpoint(level, prefix, bond.head)
        flat_bond = flat.bonds[index]
        effort_by = setter[index]
        # the stroke is at the end that does not set the effort ("" without causality)
        stroke = "" if not effort_by else head if effort_by == flat_bond.tail else tail
        content.bonds.append(PowerBond(tail, head, stroke, index, (tail_port, head_port)))


def _endpoint(level: BondGraph, prefix: str, end: str) -> tuple[str, str]:
    """The node a bond end is drawn at, and the port name if it is an instance's."""
    if end in level.elements:
        return prefix + end, ""
    instance, _, port = end.rpartition(".")
    while instance and instance not in level.instances:
        instance, _, more = instance.rpartition(".")
        port = f"{more}.{port}"
    if not instance:
        raise ModelError(f"bond end {end!r} is neither an element nor a component port",
                         f"model {level.name!r}")
    return prefix + instance, port


# ------------------------------------------------------------------ signal bonds
def _add_signals(content: DiagramContent, level: BondGraph, prefix: str) -> None:
    """Full arrows into elements whose laws vary (modulated elements, activated laws),
    into instances whose inputs are bound, and into the integrators that feed them."""
    targets: list[tuple[str, list[str]]] = []
    for name, element in level.elements.items():
        law = element.law
        if law is None:
            continue
        own = {f"{name}.{v}" for v in LOCAL_VARIABLES.get(element.kind, {}).get(law[0], ())}
        names = [n for n in sorted(names_in(law[1])) if n not in own]
        if names and element.kind is not ElementType.ZERO:
            targets.append((prefix + name, names))
    for name, instance in level.instances.items():
        names = sorted({n for value in instance.inputs.values() for n in names_in(value)})
        if names:
            targets.append((prefix + name, names))
    pending, done = list(targets), set()
    while pending:
        target, names = pending.pop(0)
        sources: dict[str, set[str]] = {}
        for name in names:
            for source in sorted(_sources_of(level, name, set())):
                sources.setdefault(source, set()).add(name)
        for source, carried in sources.items():
            node = prefix + source
            if node == target:
                continue
            if node not in content.nodes:
                _add_signal_node(content, level, prefix, source)
            if source in level.integrators and source not in done:
                done.add(source)
                pending.append((node, sorted(names_in(level.integrators[source].rate))))
            content.signals.append(SignalBond(node, target, tuple(sorted(carried))))


def _sources_of(level: BondGraph, name: str, seen: set[str]) -> set[str]:
    """Elements, instances, integrators or inputs of ``level`` that ``name`` comes from;
    algebraic signals are followed to what they are computed from."""
    if name in seen:
        return set()
    seen.add(name)
    if name in level.signals:
        found: set[str] = set()
        for inner in names_in(level.signals[name]):
            found |= _sources_of(level, inner, seen)
        return found
    if name in level.integrators or name in level.inputs:
        return {name}
    stem = name.rpartition(".")[0]
    if stem in level.elements:
        return {stem}
    while stem:
        if stem in level.instances:
            return {stem}
        stem = stem.rpartition(".")[0]
    return set()  # a parameter or time


def _add_signal_node(content: DiagramContent, level: BondGraph, prefix: str,
                     source: str) -> None:
    if source in level.integrators:
        content.nodes[prefix + source] = Node(prefix + source, "integrator",
                                              f"\u222b {source}")
    else:
        content.nodes[prefix + source] = Node(prefix + source, "input", f"in: {source}")
