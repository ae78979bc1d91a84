"""The explorer's controls, made from the lift file's own field metadata.

Each control is one override key of :func:`~bondlift.scissor.spec.with_overrides`
(``link.length``, ``controller.kp``, ``scenario.target_height``) with the unit of the
key's example in the lift-file schema (``screw_lead`` in mm because its example is
``10 mm``), its current value in that unit, a slider range and the key's description.
Nothing here validates: a value the page sends goes through ``with_overrides`` as a
study's would.
"""

from __future__ import annotations

import math
from typing import Any

from bondlift.io.liftfile import key_of, record_fields
from bondlift.scissor.spec import (
    FORMULATIONS,
    MAX_STAGES,
    ROOT,
    LiftSpec,
    ScenarioSpec,
    lift_to_dict,
)
from bondlift.units import registry

HIDDEN = ("name", "description", "sources", "gravity", "drive.type", "drive.from", "drive.to",
          "drive.force", "drive.cylinder.acting")
"""Keys without a control (text, or fixed by the lift file's structure)."""
MOTOR_LEAVES = ("gear_ratio", "screw_lead", "current_limit", "gear_efficiency",
                "screw_efficiency", "screw_back_efficiency")
"""Keys directly under ``drive`` that only a motor drive has."""
STAGE_CHOICES = 6
"""Stage counts offered by the page's menu (the lift file allows up to ``MAX_STAGES``)."""

GROUPS = (("link", "Mechanism"), ("platform", "Mechanism"), ("slider", "Mechanism"),
          ("stages", "Mechanism"), ("application", "Mechanism"), ("joints", "Pins"),
          ("drive.motor", "Motor"), ("drive.from", "Actuator placement"),
          ("drive.to", "Actuator placement"), ("drive", "Drive"), ("controller", "Controller"),
          ("scenario.rtol", "Solver"), ("scenario.atol", "Solver"),
          ("scenario.output_step", "Solver"), ("scenario", "Scenario"))
"""Key prefix -> the group the page shows its control in (first match)."""


def _group(key: str) -> str:
    for prefix, group in GROUPS:
        if key == prefix or key.startswith(prefix + "."):
            return group
    return "Other"


def _value_at(data: dict, path: str) -> tuple[bool, Any]:
    node: Any = data
    for part in path.split("."):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def _display_unit(unit: str | None, example: str) -> str:
    """The unit the schema's example is written in (``"10 mm"`` -> ``"mm"``)."""
    if not unit or unit == "dimensionless":
        return ""
    number, _, written = str(example).partition(" ")
    return written.strip() or unit


def _in_unit(value: float, unit: str | None, display: str) -> float:
    if not display or display == unit:
        return float(value)
    quantity = registry().Quantity(float(value), unit)
    return float(quantity.to(display).magnitude)


def _example_value(example: str, unit: str | None, display: str) -> float | None:
    number = str(example).partition(" ")[0]
    try:
        return float(number)
    except ValueError:
        return None


def _range(value: float | None, example: float | None, minimum: float | None,
           maximum: float | None) -> tuple[float, float]:
    """A slider range around the current value (half to twice it), within the bounds."""
    reference = value if value not in (None, 0.0) else example
    if reference in (None, 0.0) or not math.isfinite(reference):
        reference = 1.0
    assert reference is not None
    low, high = sorted((reference * 0.5, reference * 2.0))
    if value == 0.0 or (minimum is not None and minimum >= 0 and reference > 0):
        low = max(0.0, low) if value != 0.0 else 0.0
    if minimum is not None:
        low = max(low, minimum)
    if maximum is not None:
        high = min(high, maximum)
    if maximum is not None and minimum is not None and math.isfinite(maximum - minimum):
        low, high = minimum, maximum
    return low, high


def _applies(key: str, data: dict) -> bool:
    parts = key.split(".")
    if key in HIDDEN or key.split(".")[0] in ("name", "description", "sources"):
        return False
    drive = data[ROOT].get("drive", {})
    if parts[0] == "drive" and len(parts) == 2:
        return drive.get("type") == "motor" and parts[1] in MOTOR_LEAVES
    if parts[0] == "controller":
        return "controller" in data[ROOT]
    if len(parts) >= 3 and parts[0] == "drive":  # a drive sub-section the lift has
        return isinstance(drive.get(parts[1]), dict) and parts[1] not in ("from", "to")
    if parts[0] == "joints":
        return "joints" in data[ROOT]
    return True


def _quantity_control(key: str, item: Any, present: bool, value: Any) -> dict[str, Any]:
    meta = key_of(item)
    display = _display_unit(meta.unit, meta.example)
    shown = _in_unit(value, meta.unit, display) if present and value is not None else None
    example = _example_value(meta.example, meta.unit, display)

    def to_display(bound: float | None) -> float | None:
        if bound is None or not math.isfinite(bound):
            return None
        return _in_unit(bound, meta.unit, display)

    low, high = _range(shown, example, to_display(meta.minimum), to_display(meta.maximum))
    return {"key": key, "kind": "quantity", "unit": display, "value": shown,
            "example": meta.example, "min": low, "max": high, "doc": meta.doc,
            "optional": shown is None}


LOG_KEYS = ("joints.stiffness", "joints.damping", "scenario.rtol", "scenario.atol")
"""Keys whose slider moves in decades (a value 100 times smaller to 100 times larger)."""


def _adjust_range(control: dict[str, Any], spec: LiftSpec) -> None:
    """Heights between the base and the top the links reach; tolerances in decades."""
    if control["key"] in ("scenario.initial_height", "scenario.target_height"):
        control["min"], control["max"] = 0.02 * spec.max_height, 0.98 * spec.max_height
    elif control["key"] in LOG_KEYS and control["value"]:
        control["min"], control["max"] = control["value"] / 100, control["value"] * 100
        control["log"] = True
    for name in ("value", "min", "max"):
        if isinstance(control.get(name), float):
            control[name] = float(f"{control[name]:.12g}")


def _attachment_controls(spec: LiftSpec) -> list[dict[str, Any]]:
    placement = spec.drive.placement
    if placement is None:
        return []
    controls = []
    for end, point in (("from", placement.start), ("to", placement.end)):
        if point.kind == "link":
            leaves = (("at", point.at, "", 0.0, 1.0, f"fraction along link {point.link} "
                       "from its lower end (-)"),
                      ("offset", point.offset, "m", -0.5, 0.5, "distance off the link's "
                       "axis, to its left (m)"))
        else:
            leaves = (("x", point.x, "m", point.x - 1.0, point.x + 1.0,
                       f"first coordinate of the {point.kind} point (m)"),
                      ("z", point.z, "m", point.z - 0.5, point.z + 0.5,
                       f"second coordinate of the {point.kind} point (m)"))
        for leaf, value, unit, low, high, doc in leaves:
            controls.append({"key": f"drive.{end}.{leaf}", "kind": "quantity", "unit": unit,
                             "value": float(value), "example": f"{value:g} {unit}".strip(),
                             "min": min(low, value), "max": max(high, value), "doc": doc,
                             "optional": False, "group": "Actuator placement"})
    return controls


def controls(spec: LiftSpec) -> list[dict[str, Any]]:
    """The page's controls for ``spec``, in lift-file order.

    Parameters
    ----------
    spec
        The lift (its drive decides which keys apply: a motor drive's motor, gearbox,
        screw and controller; a hydraulic drive's cylinder, pump and valves).

    Returns
    -------
    list of dict
        Per control: ``key`` (for ``with_overrides``), ``group``, ``kind``
        (``"quantity"``, ``"choice"`` or ``"integer"``), ``unit`` (the displayed unit;
        ``""`` for a pure number), ``value`` (in that unit; ``None`` for an optional key
        not given), ``min`` and ``max`` of the slider (display unit), ``choices`` of a
        choice, ``example`` and ``doc`` (the key's description, SI unit in brackets).
    """
    data = lift_to_dict(spec)
    found: list[dict[str, Any]] = []
    leaves = dict([*record_fields(LiftSpec, ROOT), *record_fields(ScenarioSpec, "scenario")])
    for path, item in leaves.items():
        key = path.removeprefix(f"{ROOT}.")
        if not _applies(key, data):
            continue
        meta = key_of(item)
        present, value = _value_at(data, path)
        if key == "stages":
            control = {"key": key, "kind": "integer", "unit": "", "value": spec.stages,
                       "choices": [str(n) for n in range(1, min(STAGE_CHOICES,
                                                                MAX_STAGES) + 1)],
                       "doc": meta.doc}
        elif meta.kind == "choice":
            choices = list(meta.choices) if key != "scenario.formulation" else \
                list(FORMULATIONS)
            shown = "false" if value in (None, False) and "false" in choices else value
            control = {"key": key, "kind": "choice", "unit": "", "value": shown,
                       "choices": choices, "doc": meta.doc}
        elif meta.kind == "quantity":
            control = _quantity_control(key, item, present, value)
            _adjust_range(control, spec)
        else:
            continue
        control["group"] = _group(key)
        found.append(control)
    found += _attachment_controls(spec)
    return found
