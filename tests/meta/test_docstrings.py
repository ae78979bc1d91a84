"""Meta-test: the docstring conventions of CONTRIBUTING.md, checked on every public name.

- every public function and public class of ``src/bondlift`` (defined in a module whose
  path has no ``_``-prefixed part, under a name without a leading ``_``) has a numpydoc
  docstring: a one-line summary, then a blank line before any further text, and
  sections underlined with dashes;
- a public function (or a public class's ``__init__``) whose signature has parameters
  has a ``Parameters`` section naming every one of them (``x0, y0`` names two;
  ``*args`` and ``**kwargs``, passed on, need not be named);
- every library component factory (``bondlift.library.registry.COMPONENTS``) gives the
  unit of each numeric parameter in its description: ``(kg)``, ``(m/s^2)``, ``(N m s)``,
  ``(-)``/``dimensionless`` for a pure number, or ``(output units)`` for a signal
  component whose unit is that of its signal.

Modules are imported (not parsed), so names re-exported from another module are checked
once, where they are defined.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
import typing

import pint
import pytest

import bondlift
from bondlift.library.registry import COMPONENTS

SECTION = re.compile(r"^(?P<title>[A-Z][A-Za-z ]+)\n(?P<rule>-{3,})$", re.MULTILINE)


def public_modules() -> list[str]:
    names = ["bondlift"]
    for info in pkgutil.walk_packages(bondlift.__path__, "bondlift."):
        if not any(part.startswith("_") for part in info.name.split(".")):
            names.append(info.name)
    return sorted(names)


def public_objects() -> list[tuple[str, object]]:
    found = []
    for module_name in public_modules():
        module = importlib.import_module(module_name)
        for name, value in vars(module).items():
            if name.startswith("_") or not (inspect.isfunction(value) or inspect.isclass(value)):
                continue
            if getattr(value, "__module__", None) != module_name:
                continue  # imported from elsewhere: checked where it is defined
            found.append((f"{module_name}.{name}", value))
    return found


def sections(docstring: str) -> dict[str, str]:
    """Section title to body of a cleaned numpydoc docstring."""
    matches = list(SECTION.finditer(docstring))
    bodies = {}
    for index, match in enumerate(matches):
        end = matches[index + 1].start() if index + 1 < len(matches) else len(docstring)
        bodies[match["title"]] = docstring[match.end():end].strip("\n")
    return bodies


def documented_parameters(body: str) -> dict[str, str]:
    """Names in a Parameters section to their descriptions.

    An entry is an unindented line ``name``, ``name : type`` or ``a, b : type``;
    the indented lines below it are its description.
    """
    entries: dict[str, str] = {}
    current: list[str] = []
    for line in body.splitlines():
        if line and not line[0].isspace():
            names = line.split(" : ", 1)[0].split(":", 1)[0]
            current = [n.strip().lstrip("*") for n in names.split(",") if n.strip()]
            for name in current:
                entries[name] = ""
        else:
            for name in current:
                entries[name] += line.strip() + " "
    return entries


def signature_parameters(function: typing.Any) -> list[inspect.Parameter]:
    try:
        signature = inspect.signature(function)
    except (TypeError, ValueError):
        return []
    passed_on = (inspect.Parameter.VAR_POSITIONAL, inspect.Parameter.VAR_KEYWORD)
    return [p for p in signature.parameters.values()
            if p.name not in ("self", "cls") and p.kind not in passed_on]


def problems_of(qualified: str, value: object) -> list[str]:
    docstring = inspect.getdoc(value) if value.__doc__ else None
    if not docstring or not docstring.strip():
        return [f"{qualified}: no docstring"]
    lines = docstring.splitlines()
    problems = []
    if len(lines) > 1 and lines[1].strip():
        problems.append(f"{qualified}: the summary is one line, followed by a blank line")
    function: typing.Any = value
    if inspect.isclass(value):
        if "__init__" not in vars(value) or getattr(value, "__dataclass_fields__", None):
            return problems  # dataclass fields are documented as Attributes, if at all
        function = vars(value)["__init__"]
    parameters = signature_parameters(function)
    if parameters:
        body = sections(docstring).get("Parameters")
        if body is None and inspect.isclass(value) and function.__doc__:
            body = sections(inspect.getdoc(function) or "").get("Parameters")
        if body is None:
            return [*problems, f"{qualified}: no Parameters section "
                    f"(parameters {', '.join(p.name for p in parameters)})"]
        named = documented_parameters(body)
        missing = [p.name for p in parameters if p.name not in named]
        if missing:
            problems.append(f"{qualified}: Parameters does not name {', '.join(missing)}")
    return problems


OBJECTS = public_objects()

# Packages whose code is being rewritten (issue 11, items 1-2: the lift data model and the
# pipeline out of the command line) and whose docstrings are fixed with it: their
# problems are reported as expected failures. Take a package out once it passes.
PENDING: dict[str, str] = {}


def pending(module_name: str) -> str | None:
    for package, reason in PENDING.items():
        if module_name == package or module_name.startswith(package + "."):
            return reason
    return None


def test_public_names_were_found():
    names = {qualified for qualified, _ in OBJECTS}
    assert "bondlift.core.graph.BondGraph" in names
    assert "bondlift.core.causality.assign_causality" in names
    assert len(names) > 100


@pytest.mark.parametrize("module_name", public_modules())
def test_public_functions_and_classes_have_numpydoc_docstrings(module_name):
    problems = [problem for qualified, value in OBJECTS
                if qualified.rsplit(".", 1)[0] == module_name
                for problem in problems_of(qualified, value)]
    reason = pending(module_name)
    if problems and reason:
        pytest.xfail(f"{reason}: {len(problems)} left, e.g. {problems[0]}")
    assert not problems, "\n".join(problems)


def test_the_checker_finds_what_it_should():
    def undocumented(a):
        pass

    def partly(a, b):
        """Summary.

        Parameters
        ----------
        a : float
            The a.
        """

    def complete(x0, y0, *, name="n"):
        """Summary.

        Parameters
        ----------
        x0, y0
            Start (m).
        name : str
            Name.

        Returns
        -------
        None
        """

    assert problems_of("undocumented", undocumented) == ["undocumented: no docstring"]
    assert problems_of("partly", partly) == ["partly: Parameters does not name b"]
    assert problems_of("complete", complete) == []


# --- units of library component parameters -------------------------------------------

UNITS = pint.UnitRegistry()
PURE_NUMBER = ("(-)", "dimensionless", "(1)")
PARENTHESISED = re.compile(r"\(([^()]+)\)")


def is_numeric(parameter: inspect.Parameter) -> bool:
    annotation = str(parameter.annotation)
    return "float" in annotation or "Quantity" in annotation or "int" in annotation


def names_a_unit(text: str) -> bool:
    """Whether a parameter description gives a unit: a parenthesised pint unit."""
    if any(marker in text for marker in PURE_NUMBER):
        return True
    for group in PARENTHESISED.findall(text):
        if re.search(r"\bunits?\b", group):
            return True  # a signal's own unit: "(output units)", "(value units/s)"
        for candidate in re.split(r",|;| or | per ", group):
            candidate = candidate.strip().replace("^", "**")
            if not candidate:
                continue
            try:
                UNITS.parse_units(candidate.replace(" ", "*"))
            except Exception:  # noqa: BLE001 - pint raises several types for non-units
                continue
            return True
    return False


def test_the_unit_checker_reads_units():
    assert names_a_unit("Mass m (kg), positive.")
    assert names_a_unit("Initial angle (rad) of the link axis to +x.")
    assert names_a_unit("Rotational inertia (kg m^2).")
    assert names_a_unit("Gain ratio (-).")
    assert names_a_unit("Speed limit V (value units/s), positive.")
    assert not names_a_unit("Mass of the body.")
    assert not names_a_unit("Time constant (see Notes).")


@pytest.mark.parametrize("type_name", sorted(COMPONENTS))
def test_component_factories_give_parameter_units(type_name):
    factory = COMPONENTS[type_name]
    docstring = inspect.getdoc(factory) or ""
    body = sections(docstring).get("Parameters", "")
    described = documented_parameters(body)
    problems = []
    for parameter in signature_parameters(factory):
        if parameter.name not in described:
            problems.append(f"{parameter.name}: not in Parameters")
        elif is_numeric(parameter) and not names_a_unit(described[parameter.name]):
            problems.append(f"{parameter.name}: no unit in {described[parameter.name]!r}")
    assert not problems, f"{factory.__module__}.{factory.__name__}: " + "; ".join(problems)
