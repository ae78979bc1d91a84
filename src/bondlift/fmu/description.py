"""``modelDescription.xml`` of an FMI 2.0 FMU (model exchange and co-simulation).

The variables, in value-reference order (:class:`~bondlift.fmu.csource.ValueReferences`):
every parameter of the compiled model (tunable, with its unit and start value), the
co-simulation integrator's tolerances, the inputs (start 0: the model as bondlift runs
it), the states (``initial="approx"``: computed at initialisation, the static
equilibrium for the start values given as their start), their derivatives
``der(NAME)`` and the outputs. Units are SI; each one used has a unit definition with
its base-unit exponents (``rad`` counted as a base unit, as FMI does).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from importlib import metadata
from typing import Any
from xml.etree import ElementTree

import pint

from bondlift.fmu.csource import ValueReferences
from bondlift.fmu.functions import ModelFunctions
from bondlift.fmu.interface import INPUT_PREFIX, ExportedModel
from bondlift.units import registry

BASE_UNITS = {"[mass]": "kg", "[length]": "m", "[time]": "s", "[current]": "A",
              "[temperature]": "K", "[substance]": "mol", "[luminosity]": "cd"}
ANGLES = ("radian",)


def bondlift_version() -> str:
    """The installed bondlift's version, or ``"unknown"``."""
    try:
        return metadata.version("bondlift")
    except metadata.PackageNotFoundError:
        return "unknown"


def model_description(exported: ExportedModel, functions: ModelFunctions, guid: str,
                      sources: tuple[str, ...] = ()) -> bytes:
    """The XML text (UTF-8) of ``modelDescription.xml``.

    Parameters
    ----------
    exported
        The model and what its FMU exposes.
    functions
        Its generated functions.
    guid
        The FMU's GUID.
    sources
        C files shipped under ``sources/`` (listed for importers that compile them).
    """
    model = exported.model
    references = ValueReferences.of(exported, functions)
    variables: list[tuple[str, dict[str, str], dict[str, str]]] = []

    def add(name: str, attributes: dict[str, str], real: dict[str, str]) -> int:
        unit = real.pop("unit_name", "")
        if unit and unit_exponents(unit) is not None:
            real = {"unit": unit, **real}
        variables.append((name, attributes, real))
        return len(variables)  # the 1-based index ModelStructure refers to

    units, meaning = exported.units, exported.descriptions
    for name, value in zip(model.parameter_names, exported.parameter_values, strict=True):
        add(name, _scalar(len(variables), meaning.get(name, "parameter"), causality="parameter",
                          variability="tunable", initial="exact"),
            {"unit_name": units.get(name, ""), "start": _number(value)})
    add("cosimulation.rtol", _scalar(references.rtol, "relative tolerance of the "
                                     "co-simulation integrator (RODAS4)",
                                     causality="parameter", variability="tunable",
                                     initial="exact"),
        {"start": _number(exported.experiment.rtol)})
    add("cosimulation.atol", _scalar(references.atol, "absolute tolerance of the "
                                     "co-simulation integrator (SI units of each state)",
                                     causality="parameter", variability="tunable",
                                     initial="exact"),
        {"start": _number(exported.experiment.atol)})
    for record in exported.inputs:
        add(INPUT_PREFIX + record.name,
            _scalar(len(variables), record.description or "input", causality="input",
                    variability="continuous"),
            {"unit_name": record.unit or units.get(record.name, ""), "start": "0.0"})
    state_index, outputs = {}, []
    starts = exported.state_values
    for k, name in enumerate(model.state_names):
        output = name in exported.outputs
        index = add(name, _scalar(len(variables), meaning.get(name, "state"),
                                  causality="output" if output else "local",
                                  variability="continuous", initial="approx"),
                    {"unit_name": units.get(name, ""), "start": _number(starts[k])})
        state_index[name] = index
        if output:
            outputs.append(index)
    derivatives = []
    for name in model.state_names:
        derivatives.append(add(f"der({name})", _scalar(len(variables), f"rate of {name}",
                                                        causality="local",
                                                        variability="continuous",
                                                        initial="calculated"),
                               {"derivative": str(state_index[name])}))
    for name in functions.outputs:
        outputs.append(add(name, _scalar(len(variables), meaning.get(name, "output"),
                                         causality="output", variability="continuous",
                                         initial="calculated"),
                           {"unit_name": units.get(name, "")}))
    root = _root(exported, guid, functions, sources)
    _unit_definitions(root, [r.get("unit", "") for _, _, r in variables])
    ElementTree.SubElement(root, "LogCategories").extend(
        [ElementTree.Element("Category", name=n, description=d) for n, d in
         (("logEvents", "initialisation and integrator statistics"),
          ("logStatusError", "errors"))])
    experiment = exported.experiment
    ElementTree.SubElement(root, "DefaultExperiment", startTime="0.0",
                           stopTime=_number(experiment.stop_time),
                           tolerance=_number(experiment.rtol),
                           stepSize=_number(experiment.step_size))
    listing = ElementTree.SubElement(root, "ModelVariables")
    for name, attributes, real in variables:
        element = ElementTree.SubElement(listing, "ScalarVariable", {"name": name, **attributes})
        ElementTree.SubElement(element, "Real", real)
    structure = ElementTree.SubElement(root, "ModelStructure")
    _unknowns(structure, "Outputs", sorted(outputs))
    _unknowns(structure, "Derivatives", derivatives)
    _unknowns(structure, "InitialUnknowns",
              sorted({*outputs, *state_index.values(), *derivatives}))
    ElementTree.indent(root)
    return ElementTree.tostring(root, encoding="UTF-8", xml_declaration=True)


def _root(exported: ExportedModel, guid: str, functions: ModelFunctions,
          sources: tuple[str, ...]) -> ElementTree.Element:
    version = bondlift_version()
    root = ElementTree.Element(
        "fmiModelDescription", fmiVersion="2.0", modelName=exported.name, guid=guid,
        description=exported.description or f"bondlift model {exported.name}",
        generationTool=f"bondlift {version}", version=version,
        variableNamingConvention="flat",
        numberOfEventIndicators=str(functions.switches + len(functions.stops)))
    common = {"modelIdentifier": exported.identifier, "canGetAndSetFMUstate": "true",
              "canSerializeFMUstate": "true", "providesDirectionalDerivative": "true"}
    exchange = ElementTree.SubElement(root, "ModelExchange", {
        **common, "completedIntegratorStepNotNeeded": "true"})
    cosimulation = ElementTree.SubElement(root, "CoSimulation", {
        **common, "canHandleVariableCommunicationStepSize": "true",
        "canInterpolateInputs": "false", "maxOutputDerivativeOrder": "0"})
    for element in (exchange, cosimulation):
        if sources:
            files = ElementTree.SubElement(element, "SourceFiles")
            for name in sources:
                if name.endswith(".c"):
                    ElementTree.SubElement(files, "File", name=name)
    return root


def _scalar(reference: int, description: str, **attributes: str) -> dict[str, str]:
    return {"valueReference": str(reference), "description": description, **attributes}


def _unknowns(structure: ElementTree.Element, tag: str, indices: list[int]) -> None:
    if indices:
        block = ElementTree.SubElement(structure, tag)
        for index in indices:
            ElementTree.SubElement(block, "Unknown", index=str(index))


def _unit_definitions(root: ElementTree.Element, names: list[str]) -> None:
    used = sorted({n for n in names if n})
    if not used:
        return
    block = ElementTree.SubElement(root, "UnitDefinitions")
    for name in used:
        exponents = unit_exponents(name) or {}
        unit = ElementTree.SubElement(block, "Unit", name=name)
        ElementTree.SubElement(unit, "BaseUnit", {k: str(v) for k, v in exponents.items()})


def unit_exponents(unit: str) -> Mapping[str, int] | None:
    """FMI base-unit exponents of an SI unit text such as ``"N*m/A"``.

    The base units are FMI's ``kg``, ``m``, ``s``, ``A``, ``K``, ``mol``, ``cd`` and
    ``rad``. ``None`` for a unit pint does not know, one that is not coherent SI (a
    factor other than 1), and for ``dimensionless``.

    Parameters
    ----------
    unit
        The unit (pint syntax).
    """
    if not unit or unit in ("dimensionless", "1", "-"):
        return None
    try:
        parsed: Any = registry().parse_units(unit)  # pint's stubs type units loosely
        base: Any = registry().Quantity(1.0, parsed).to_base_units()
    except (pint.errors.PintError, AttributeError, TypeError, ValueError):
        return None
    angle = sum(int(power) for name, power in parsed._units.items() if name in ANGLES)
    if not math.isclose(float(base.magnitude), 1.0, rel_tol=1e-12):
        return None
    exponents = {BASE_UNITS[d]: round(float(p)) for d, p in base.dimensionality.items()
                 if d in BASE_UNITS}
    if angle:
        exponents["rad"] = angle
    exponents = {k: v for k, v in exponents.items() if v}
    return exponents or None


def _number(value: float) -> str:
    return repr(float(value))
