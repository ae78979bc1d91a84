"""The data files of a lift run: ``timeseries.csv``, ``summary.json``, ``columns.json``.

:func:`write_run_data` writes a finished run, :func:`write_partial_run` what a failed run
computed (files marked partial, a stale complete ``timeseries.csv`` removed). Both return
:class:`Artifacts`, the paths they wrote; the figures and the animation are drawn above
this layer (:func:`bondlift.reporting.outputs.write_outputs` adds them to the same
:class:`Artifacts`), so the lift application itself never needs matplotlib.

Every file is written atomically (:func:`bondlift.io.files.atomic_write`) with ordinary
permissions.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np

from bondlift.io.files import atomic_write
from bondlift.scissor.joints import joint_connections
from bondlift.scissor.simulation import LiftRun, pin_force_columns, write_timeseries
from bondlift.scissor.spec import LiftSpec

FRAME = "global: x along the base away from the fixed pin, y up (docs/sign-conventions.md)"

COLUMNS: dict[str, tuple[str, str]] = {
    "time": ("s", "simulated time; t = 0 is when the reference leaves the initial height"),
    "platform_height": ("m", "platform height H of the pin line above the base pin line"),
    "platform_velocity": ("m/s", "vertical platform velocity dH/dt (positive up)"),
    "platform_acceleration": ("m/s^2", "vertical platform acceleration (positive up)"),
    "platform_tilt": ("rad", "platform rotation, counter-clockwise (0 with ideal pins)"),
    "link_angle": ("rad", "angle theta of every link to the horizontal"),
    "slider_position": ("m", "driving link (slider) position s = L cos(theta) from the "
                             "fixed pin"),
    "slider_velocity": ("m/s", "slider velocity ds/dt (positive away from the fixed pin)"),
    "slider_acceleration": ("m/s^2", "slider acceleration (positive away from the fixed "
                                     "pin)"),
    "motor_speed": ("rad/s", "motor shaft speed (positive raises the platform); empty for "
                             "a force drive"),
    "motor_current": ("A", "armature current (positive raises the platform); empty for a "
                           "force drive"),
    "motor_voltage": ("V", "armature voltage commanded by the controller after its "
                           "limiter; empty for a force drive"),
    "motor_torque": ("N*m", "electromagnetic motor torque K i (positive raises the "
                            "platform); empty for a force drive"),
    "reference_height": ("m", "desired platform height given to the controller; empty "
                              "for a force drive"),
    "slider_drive_force": ("N", "force of the drive on the base slider, along the base "
                                "(positive away from the fixed pin); 0 when the drive acts "
                                "along an actuator line not on the slider"),
    "guide_reaction": ("N", "vertical force of the slider's guide on the slider (positive "
                            "up), its weight included"),
    "actuator_length": ("m", "length of the actuator line between its attachment points "
                             "(drive.from to drive.to)"),
    "actuator_velocity": ("m/s", "extension rate of the actuator line (positive "
                                 "lengthening)"),
    "actuator_force": ("N", "force of the actuator along its line (positive pushing its "
                            "ends apart)"),
    "cylinder_pressure": ("Pa", "gauge pressure in the cylinder's cap chamber"),
    "cylinder_stroke": ("m", "piston position from fully retracted"),
    "pump_flow": ("m^3/s", "flow delivered by the pump (0 once the level switch stops it)"),
    "valve_flow": ("m^3/s", "flow through the lowering valve to the tank"),
    "pump_power": ("W", "hydraulic power delivered by the pump, p Q"),
}
"""Unit and meaning of the time-series columns other than the pin forces."""

UNDOCUMENTED = "undocumented column"


@dataclass(frozen=True)
class Artifacts:
    """The files written for one lift run.

    Attributes
    ----------
    folder
        The output folder.
    timeseries
        ``timeseries.csv`` (``timeseries.partial.csv`` for a failed run; ``None`` when a
        failed run had nothing to write).
    summary
        ``summary.json``: the metrics, warnings and solver statistics.
    columns
        ``columns.json``: unit and meaning of every column of the time series.
    figures
        Role (``"paper"``, ``"motor"``, ``"pin_forces"``, ...) to PNG file, in drawing
        order; an SVG of the same figure sits beside each PNG.
    animation
        The GIF of the mechanism, or ``None``.
    partial
        ``True`` for the files of a failed run.
    """

    folder: Path
    timeseries: Path | None
    summary: Path
    columns: Path
    figures: Mapping[str, Path] = field(default_factory=lambda: MappingProxyType({}))
    animation: Path | None = None
    partial: bool = False

    def __post_init__(self) -> None:
        object.__setattr__(self, "figures", MappingProxyType(dict(self.figures)))

    def read_summary(self) -> dict[str, Any]:
        """The summary as written to :attr:`summary`."""
        return json.loads(self.summary.read_text(encoding="utf-8"))

    @property
    def paths(self) -> list[Path]:
        """Every file written, data first."""
        files = [self.timeseries, self.summary, self.columns, *self.figures.values(),
                 self.animation]
        return [path for path in files if path is not None]


def _body(port: str) -> str:
    """Readable name of the body a joint port belongs to: ``"A1.B"`` -> link A1, top end."""
    ends = {"A": "bottom end", "B": "top end", "C": "centre"}
    if port == "base":
        return "ground (base)"
    if port == "slider":
        return "slider"
    body, _, point = port.partition(".")
    if body == "platform":
        return f"platform, at its {point.replace('_', ' ')}" if point else "platform"
    return f"link {body}, {ends.get(point, point)}" if point else f"link {body}"


def pin_column_descriptions(stages: int, formulation: str) -> dict[str, dict[str, str]]:
    """The entries of ``columns.json`` for the pin-force columns of a lift.

    A pin force is the force **on the joint's second body, by its first body**, in the
    global frame, in N (``build_mechanism`` in :mod:`bondlift.scissor.model`); the
    joints and their bodies come from the model, so a joint added there is documented
    here without a change.

    Parameters
    ----------
    stages
        Number of stages n.
    formulation
        ``"exact"`` or ``"parasitic"`` pins (which joints exist).
    """
    bodies = {name: (first, second) for name, first, second in joint_connections(stages)}
    entries = {}
    for column in pin_force_columns(stages, formulation):
        joint, _, axis = column.removeprefix("pin_force_").rpartition("_")
        first, second = bodies[joint]
        direction = "horizontal (x)" if axis == "x" else "vertical (y)"
        entries[column] = {
            "unit": "N",
            "meaning": f"{direction} component of the force of joint '{joint}' on "
                       f"{_body(second)}, by {_body(first)}; the first body feels the "
                       "opposite",
            "joint": joint, "axis": axis, "on": second, "by": first, "frame": FRAME}
    return entries


def column_descriptions(spec: LiftSpec, columns: Iterable[str]) -> dict[str, dict[str, str]]:
    """``{column: {"unit": ..., "meaning": ...}}`` for every column, in their order.

    A column bondlift does not know gets the meaning :data:`UNDOCUMENTED` (and no unit)
    rather than an error: the data files are written whatever the model adds.

    Parameters
    ----------
    spec
        The lift.
    columns
        The column names, in their order.
    """
    pins = pin_column_descriptions(spec.stages, spec.scenario.formulation)
    entries = {}
    for column in columns:
        if column in pins:
            entries[column] = pins[column]
        elif column in COLUMNS:
            unit, meaning = COLUMNS[column]
            entries[column] = {"unit": unit, "meaning": meaning}
        else:
            entries[column] = {"unit": "", "meaning": UNDOCUMENTED}
    return entries


def jsonable(value: Any) -> Any:
    """``value`` with numpy scalars as Python numbers and non-finite floats as ``None``.

    Parameters
    ----------
    value
        A value, mappings and sequences converted throughout.
    """
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def scenario_label(spec: LiftSpec) -> str:
    """``"step 5 m -> 6 m, exact"``: the move, its reference and the formulation.

    Parameters
    ----------
    spec
        The lift.
    """
    scenario = spec.scenario
    return (f"{scenario.reference} {scenario.initial_height:g} m -> "
            f"{scenario.target_height:g} m, {scenario.formulation}")


def summary_document(summary: Mapping[str, Any], spec: LiftSpec) -> dict[str, Any]:
    """The content of ``summary.json``: the lift, its scenario, then ``summary``.

    Parameters
    ----------
    summary
        The run's summary.
    spec
        The lift.
    """
    return jsonable({"lift": spec.name, "scenario": scenario_label(spec),
                     "formulation": spec.scenario.formulation,
                     "application": getattr(spec, "application", "lifting_table"),
                     **summary})


def _write_json(path: Path, document: Any) -> Path:
    with atomic_write(path) as handle:
        json.dump(document, handle, indent=2)
        handle.write("\n")
    return path


def _names(folder: Path, name: str) -> dict[str, Path]:
    stem = f"{name}_" if name else ""
    return {key: folder / f"{stem}{key}" for key in
            ("timeseries.csv", "timeseries.partial.csv", "summary.json", "columns.json")}


def write_run_data(run: LiftRun, spec: LiftSpec, folder: str | Path, *,
                   name: str = "") -> Artifacts:
    """Write the time series, its column descriptions and the summary of a finished run.

    Parameters
    ----------
    run
        The simulated run.
    spec
        The lift it is a run of.
    folder
        Output folder (created if missing).
    name
        Prefix of the file names (``"up"`` writes ``up_timeseries.csv``, ...), for several
        runs in one folder.

    Returns
    -------
    Artifacts
        Without figures or animation.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = _names(folder, name)
    files["timeseries.partial.csv"].unlink(missing_ok=True)
    write_timeseries(run.series, files["timeseries.csv"])
    _write_json(files["columns.json"], column_descriptions(spec, run.series))
    _write_json(files["summary.json"], summary_document(run.summary, spec))
    return Artifacts(folder, files["timeseries.csv"], files["summary.json"],
                     files["columns.json"])


def write_partial_run(partial: LiftRun | None, spec: LiftSpec, folder: str | Path, *,
                      name: str = "") -> Artifacts:
    """Write what a failed run computed, marked partial.

    ``timeseries.partial.csv`` (when there is a partial run) and a ``summary.json`` with
    ``"status": "failed"`` and ``"partial": true``; a ``timeseries.csv`` of an earlier
    run in the folder is removed, so no complete-looking file is left beside them.

    Parameters
    ----------
    partial
        What the failed run computed, or ``None``.
    spec
        The lift.
    folder
        The output folder (made if missing).
    name
        Prefix of the file names, or none.

    Returns
    -------
    Artifacts
        ``partial`` set; ``timeseries`` is ``None`` when nothing was computed.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    files = _names(folder, name)
    files["timeseries.csv"].unlink(missing_ok=True)
    timeseries = None
    summary: dict[str, Any] = {}
    if partial is not None:
        timeseries = files["timeseries.partial.csv"]
        write_timeseries(partial.series, timeseries)
        summary.update(partial.summary)
        _write_json(files["columns.json"], column_descriptions(spec, partial.series))
    else:
        files["timeseries.partial.csv"].unlink(missing_ok=True)
        _write_json(files["columns.json"], {})
    summary.update(status="failed", partial=True)
    _write_json(files["summary.json"], summary_document(summary, spec))
    return Artifacts(folder, timeseries, files["summary.json"], files["columns.json"],
                     partial=True)
