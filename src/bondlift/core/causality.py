"""Causality assignment: the sequential causality assignment procedure (SCAP).

Order (Karnopp, Margolis & Rosenberg): causal strokes fixed by the user, then
sources, then storage elements in preferred *integral* causality, then
resistors, then any bond still free; after each choice the implications are
propagated through the junction, transformer and gyrator rules.

Causality of bond ``b`` is stored as the name of the element that **sets its
effort** (the causal stroke sits at the other end). The results are a
:class:`CausalGraph`; what could not be made integral or needed an arbitrary
choice is reported as :class:`Diagnostic` records naming the elements.
Conflicts raise :class:`~bondlift.errors.CausalityError`; nothing is patched.
"""

from __future__ import annotations

from dataclasses import dataclass

from bondlift.core.elements import ElementType
from bondlift.core.graph import BondGraph
from bondlift.errors import CausalityError


@dataclass(frozen=True)
class Diagnostic:
    """One finding of the causality assignment.

    Attributes
    ----------
    kind
        ``"conflict"``, ``"derivative"`` (storage forced into derivative causality),
        ``"algebraic_loop"`` (resistors whose causality sources and storage do not
        fix) or ``"zero_order"`` (bonds between junctions left free).
    elements
        Names of the elements involved.
    message
        A sentence for the user.
    """

    kind: str
    elements: tuple[str, ...]
    message: str

    def __str__(self) -> str:
        return f"{self.kind}: {self.message}"


class _CausalConflictError(Exception):
    def __init__(self, diagnostic: Diagnostic) -> None:
        super().__init__(diagnostic.message)
        self.diagnostic = diagnostic


@dataclass(frozen=True)
class CausalGraph:
    """A flat bond graph with a causal stroke on every bond.

    Attributes
    ----------
    graph
        The flat, validated bond graph.
    effort_setter
        For each bond index, the name of the element that sets its effort.
    diagnostics
        Derivative causality, algebraic loops and zero-order paths found.
    """

    graph: BondGraph
    effort_setter: tuple[str, ...]
    diagnostics: tuple[Diagnostic, ...] = ()

    def sets_effort(self, element: str, bond: int) -> bool:
        """True if ``element`` sets the effort on ``bond`` (it outputs effort)."""
        return self.effort_setter[bond] == element

    def storage_causality(self, name: str) -> str:
        """``"integral"`` or ``"derivative"`` for the C or I element ``name``."""
        element = self.graph.elements[name]
        (bond,) = self.graph.bonds_of(name)
        sets_effort = self.sets_effort(name, bond)
        integral = sets_effort if element.kind is ElementType.C else not sets_effort
        return "integral" if integral else "derivative"

    def resistor_causality(self, name: str) -> str:
        """``"resistance"`` (flow in, effort out) or ``"conductance"`` for R ``name``."""
        (bond,) = self.graph.bonds_of(name)
        return "resistance" if self.sets_effort(name, bond) else "conductance"

    @property
    def derivative_storage(self) -> list[str]:
        """Storage elements in derivative causality (dependent energy variables)."""
        return [n for n, e in self.graph.elements.items()
                if e.kind.is_storage and self.storage_causality(n) == "derivative"]

    @property
    def algebraic_loops(self) -> list[Diagnostic]:
        return [d for d in self.diagnostics if d.kind == "algebraic_loop"]

    def describe(self) -> str:
        """A plain-text table of the assignment and the diagnostics."""
        lines = [f"causality of {self.graph.name!r}: {len(self.graph.bonds)} bonds"]
        for index, bond in enumerate(self.graph.bonds):
            setter = self.effort_setter[index]
            receiver = bond.other(setter)
            lines.append(f"  bond {index + 1:3d}  {bond.tail} -> {bond.head}: effort set by "
                         f"{setter}, flow set by {receiver}")
        storage = [n for n, e in self.graph.elements.items() if e.kind.is_storage]
        resistors = [n for n, e in self.graph.elements.items() if e.kind is ElementType.R]
        if storage:
            lines.append("storage:")
            lines += [f"  {n} ({self.graph.elements[n].kind.value}): {self.storage_causality(n)}"
                      for n in storage]
        if resistors:
            lines.append("resistors:")
            lines += [f"  {n}: {self.resistor_causality(n)}" for n in resistors]
        lines.append("diagnostics:" if self.diagnostics else "diagnostics: none")
        lines += [f"  {d}" for d in self.diagnostics]
        return "\n".join(lines)


class _Assignment:
    """Bond causalities under construction, with propagation."""

    def __init__(self, graph: BondGraph) -> None:
        self.graph = graph
        self.setter: list[str | None] = [None] * len(graph.bonds)
        self.reason: list[str] = [""] * len(graph.bonds)
        self.attached = {name: graph.bonds_of(name) for name in graph.elements}

    def copy(self) -> _Assignment:
        clone = _Assignment.__new__(_Assignment)
        clone.graph, clone.attached, clone.setter = self.graph, self.attached, list(self.setter)
        clone.reason = list(self.reason)
        return clone

    def adopt(self, other: _Assignment) -> None:
        """Take over the assignment of a successful trial."""
        self.setter, self.reason = other.setter, other.reason

    def assign(self, bond: int, setter: str, reason: str) -> None:
        """Set bond ``bond``'s effort setter and propagate; raise _Conflict on contradiction."""
        queue = [(bond, setter, reason)]
        while queue:
            index, who, why = queue.pop()
            current = self.setter[index]
            if current is not None:
                if current != who:
                    raise _CausalConflictError(self._contradiction(index, who, why))
                continue
            self.setter[index] = who
            self.reason[index] = why
            b = self.graph.bonds[index]
            for end in (b.tail, b.head):
                queue.extend(self._implications(end))

    def _contradiction(self, index: int, who: str, why: str) -> Diagnostic:
        b = self.graph.bonds[index]
        return Diagnostic("conflict", (b.tail, b.head),
                          f"bond {b.tail} -> {b.head}: {why} requires {who} to set the effort, "
                          f"but {self.setter[index]} already does because of "
                          f"{self.reason[index]}")

    def _implications(self, name: str) -> list[tuple[int, str, str]]:
        element = self.graph.elements[name]
        kind = element.kind
        bonds = self.attached[name]
        if kind.is_junction:
            return self._junction_rule(name, kind, bonds)
        if kind.is_two_port:
            return self._two_port_rule(name, kind, bonds)
        if kind.is_source:
            (bond,) = bonds
            b = self.graph.bonds[bond]
            sets_effort = kind.is_effort_source or element.constraint
            wanted = name if sets_effort else b.other(name)
            if self.setter[bond] not in (None, wanted):
                what = "effort" if sets_effort else "flow"
                raise _CausalConflictError(Diagnostic(
                    "conflict", (name, b.other(name)),
                    f"{kind.value} {name!r} must set the {what} on its bond, but "
                    f"{b.other(name)!r} already imposes it because of {self.reason[bond]} "
                    "(two sources, or a source against a fixed stroke, fight over one "
                    "variable)"))
        return []

    def _junction_rule(self, name: str, kind: ElementType,
                       bonds: list[int]) -> list[tuple[int, str, str]]:
        # 0-junction: exactly one bond brings the effort in (its other end sets it).
        # 1-junction: exactly one bond brings the flow in (the junction sets its effort).
        def is_strong(index: int) -> bool:
            setter = self.setter[index]
            return (setter != name) if kind is ElementType.ZERO else (setter == name)

        def strong_setter(index: int) -> str:
            other = self.graph.bonds[index].other(name)
            return other if kind is ElementType.ZERO else name

        def weak_setter(index: int) -> str:
            other = self.graph.bonds[index].other(name)
            return name if kind is ElementType.ZERO else other

        assigned = [i for i in bonds if self.setter[i] is not None]
        strong = [i for i in assigned if is_strong(i)]
        free = [i for i in bonds if self.setter[i] is None]
        variable = "effort" if kind is ElementType.ZERO else "flow"
        if len(strong) > 1:
            imposers = [self.graph.bonds[i].other(name) for i in strong]
            raise _CausalConflictError(Diagnostic(
                "conflict", (name, *imposers),
                f"{kind.value}-junction {name!r} has its {variable} imposed by more than one "
                f"element: {', '.join(imposers)}; only one may (a causal conflict: e.g. two "
                f"{'effort sources' if variable == 'effort' else 'flow sources'} or rigidly "
                "constrained sources on one junction)"))
        if len(strong) == 1:
            source = self.graph.bonds[strong[0]].other(name)
            why = f"{kind.value}-junction {name!r} ({variable} from {source})"
            return [(i, weak_setter(i), why) for i in free]
        if not free:
            members = [self.graph.bonds[i].other(name) for i in bonds]
            raise _CausalConflictError(Diagnostic(
                "conflict", (name, *members),
                f"{kind.value}-junction {name!r}: no attached element imposes the {variable} "
                f"(attached: {', '.join(members)}); every bond takes it from the junction"))
        if len(free) == 1:
            return [(free[0], strong_setter(free[0]),
                     f"{kind.value}-junction {name!r} (last free bond must supply the {variable})")]
        return []

    def _two_port_rule(self, name: str, kind: ElementType,
                       bonds: list[int]) -> list[tuple[int, str, str]]:
        first, second = bonds
        implications = []
        for known, unknown in ((first, second), (second, first)):
            if self.setter[known] is None or self.setter[unknown] is not None:
                continue
            sets_known = self.setter[known] == name
            # TF passes effort through (sets exactly one); GY sets both or neither.
            sets_unknown = (not sets_known) if kind.is_transformer else sets_known
            other = self.graph.bonds[unknown].other(name)
            implications.append((unknown, name if sets_unknown else other,
                                 f"{kind.value} {name!r}"))
        return implications


def assign_causality(graph: BondGraph) -> CausalGraph:
    """Assign causality to a bond graph (flattened and validated first).

    Parameters
    ----------
    graph
        A bond graph; components are expanded with :meth:`BondGraph.validate`.

    Returns
    -------
    CausalGraph
        The causal graph with its diagnostics.

    Raises
    ------
    CausalityError
        On a causal conflict; ``err.diagnostics`` lists the conflicts, each naming
        the elements involved.
    """
    flat = graph.validate()
    state = _Assignment(flat)
    diagnostics: list[Diagnostic] = []
    try:
        _fixed_strokes(state)
        _sources(state)
        _storage(state)
        _resistors(state, diagnostics)
        _remaining(state, diagnostics)
    except _CausalConflictError as conflict:
        error = CausalityError(f"causal conflict: {conflict.diagnostic.message}",
                               f"model {flat.name!r}")
        error.diagnostics = [conflict.diagnostic]
        raise error from None
    setter = tuple(s if s is not None else "" for s in state.setter)
    assigned = CausalGraph(flat, setter)
    for name in assigned.derivative_storage:
        if not any(d.kind == "derivative" and name in d.elements for d in diagnostics):
            diagnostics.append(_derivative_note(flat, name))
    return CausalGraph(flat, setter, tuple(diagnostics))


def _fixed_strokes(state: _Assignment) -> None:
    for index, bond in enumerate(state.graph.bonds):
        if bond.stroke is not None:
            setter = bond.tail if bond.stroke == "head" else bond.head
            state.assign(index, setter,
                         f"the causal stroke fixed on bond {bond.tail} -> {bond.head}")


def _sources(state: _Assignment) -> None:
    for name, element in state.graph.elements.items():
        if element.kind.is_source:
            (bond,) = state.attached[name]
            other = state.graph.bonds[bond].other(name)
            sets_effort = element.kind.is_effort_source or element.constraint
            state.assign(bond, name if sets_effort else other,
                         f"{element.kind.value} {name!r}")


def _storage(state: _Assignment) -> None:
    for name, element in state.graph.elements.items():
        if not element.kind.is_storage:
            continue
        (bond,) = state.attached[name]
        if state.setter[bond] is not None:
            continue
        other = state.graph.bonds[bond].other(name)
        integral = name if element.kind is ElementType.C else other
        derivative = other if element.kind is ElementType.C else name
        trial = state.copy()
        try:
            trial.assign(bond, integral, f"integral causality of {name!r}")
        except _CausalConflictError:
            state.assign(bond, derivative, f"derivative causality of {name!r}")
            continue
        state.adopt(trial)


def _resistors(state: _Assignment, diagnostics: list[Diagnostic]) -> None:
    for name, element in state.graph.elements.items():
        if element.kind is not ElementType.R:
            continue
        (bond,) = state.attached[name]
        if state.setter[bond] is not None:
            continue
        before = list(state.setter)
        other = state.graph.bonds[bond].other(name)
        preferred, fallback = (name, other) if _prefers_resistance(element) else (other, name)
        trial = state.copy()
        try:
            trial.assign(bond, preferred, f"arbitrary causality of resistor {name!r}")
        except _CausalConflictError:
            trial = state.copy()
            trial.assign(bond, fallback, f"arbitrary causality of resistor {name!r}")
        state.adopt(trial)
        fixed_now = _resistors_fixed_between(state, before)
        diagnostics.append(Diagnostic(
            "algebraic_loop", tuple(fixed_now),
            f"sources and storage do not fix the causality of resistor(s) "
            f"{', '.join(fixed_now)}: they form an algebraic loop (chose "
            f"{'resistance' if state.setter[bond] == name else 'conductance'} causality for "
            f"{name!r}); the equations solve it symbolically when it is linear"))


def _prefers_resistance(element) -> bool:
    law = element.law
    return law is None or law[0] in ("resistance", "effort")


def _resistors_fixed_between(state: _Assignment, before: list[str | None]) -> list[str]:
    names = []
    for index, (old, new) in enumerate(zip(before, state.setter, strict=True)):
        if old is None and new is not None:
            bond = state.graph.bonds[index]
            for end in (bond.tail, bond.head):
                if state.graph.elements[end].kind is ElementType.R and end not in names:
                    names.append(end)
    return names


def _remaining(state: _Assignment, diagnostics: list[Diagnostic]) -> None:
    for index, bond in enumerate(state.graph.bonds):
        if state.setter[index] is not None:
            continue
        trial = state.copy()
        try:
            trial.assign(index, bond.tail, "arbitrary choice on a free bond")
        except _CausalConflictError:
            trial = state.copy()
            trial.assign(index, bond.head, "arbitrary choice on a free bond")
        state.adopt(trial)
        diagnostics.append(Diagnostic(
            "zero_order", (bond.tail, bond.head),
            f"bond {bond.tail} -> {bond.head} had no causality implied by any source, storage "
            "or resistor (a zero-order causal path between junctions); chose one arbitrarily"))


def _derivative_note(flat: BondGraph, name: str) -> Diagnostic:
    element = flat.elements[name]
    variable = "flow" if element.kind is ElementType.I else "effort"
    return Diagnostic(
        "derivative", (name,),
        f"{element.kind.value} {name!r} is forced into derivative causality: its {variable} is "
        "fixed by other elements (e.g. inertias rigidly coupled through a kinematic "
        "constraint), so its energy variable is not an independent state")
