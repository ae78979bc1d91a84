"""Everything ``bondlift simulate`` writes for one lift run, as a library call.

:func:`write_outputs` writes the data files (:func:`bondlift.scissor.outputs.write_run_data`:
``timeseries.csv``, ``columns.json``, ``summary.json``), the figures of
:data:`FIGURES` and the animation, and returns the :class:`Artifacts` naming each file;
the report is built from those Artifacts (:mod:`bondlift.reporting.lift_report`), never
from the files that happen to be in the folder.

It lives here, above :mod:`bondlift.scissor` (cli/reporting import scissor, never the
reverse), because it draws with matplotlib.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from bondlift.errors import SimulationError
from bondlift.reporting import drive_plots, lift_plots
from bondlift.reporting.animation import animate_lift
from bondlift.reporting.diagram import diagram_figure
from bondlift.reporting.plots import save_figures
from bondlift.scissor.metrics import EN1570_SPEED, UL2344_LOWERING
from bondlift.scissor.model import joint_connections
from bondlift.scissor.outputs import Artifacts, write_partial_run, write_run_data
from bondlift.scissor.ratings import torque_speed_envelope
from bondlift.scissor.simulation import LiftRun, PreparedLift, prepare, run
from bondlift.scissor.spec import LiftSpec

Series = Mapping[str, np.ndarray]
FigureMaker = Callable[[Series, LiftSpec, Mapping], Figure | None]


def motor_limits(spec: LiftSpec) -> drive_plots.MotorLimits:
    """The motor constants, limits and ratings of ``spec`` (``None`` where absent).

    Parameters
    ----------
    spec
        The lift whose drive is drawn.
    """
    motor, drive, controller = spec.drive.motor, spec.drive, spec.controller
    if motor is None:
        return drive_plots.MotorLimits()
    return drive_plots.MotorLimits(
        torque_constant=motor.torque_constant, resistance=motor.resistance,
        voltage_limit=getattr(controller, "voltage_limit", None),
        current_limit=getattr(drive, "current_limit", None),
        rated_torque=getattr(motor, "rated_torque", None),
        rated_speed=getattr(motor, "rated_speed", None),
        max_speed=getattr(motor, "max_speed", None))


def _speed_limits(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    table = getattr(spec, "application", "lifting_table") == "lifting_table"
    lowering = spec.scenario.target_height < spec.scenario.initial_height
    speed, when = summary.get("peak_platform_speed"), summary.get("time_of_peak_platform_speed")
    if speed is not None and when is not None:
        # the summary's peak is of |velocity|: give it the sign of the move
        speed = -abs(speed) if lowering else abs(speed)
    return lift_plots.plot_speed_limits(
        series, speed_limit=EN1570_SPEED if table else None,
        lowering_limit=UL2344_LOWERING if lowering else None,
        max_speed=spec.scenario.max_speed, max_acceleration=spec.scenario.max_acceleration,
        peak=(when, speed) if speed is not None and when is not None else None)


def _envelope(spec: LiftSpec):
    motor = spec.drive.type == "motor" and spec.drive.motor is not None
    return torque_speed_envelope(spec) if motor and spec.controller is not None else None


def _schematic(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    load = spec.platform.load_position
    return lift_plots.plot_schematic(
        spec.stages, spec.link.length, spec.scenario.initial_height,
        joint_connections(spec.stages),
        load_position=load if load is not None else spec.link.length / 2,
        actuator=spec.drive.placement)


FIGURES: dict[str, tuple[str, FigureMaker]] = {
    "schematic": ("the lift at its initial height, each pin labelled as its "
                  "pin_force_<joint>_x/_y columns are", _schematic),
    "bond_graph": ("the bond graph at component level: links, joints, slider, platform, "
                   "motor, screw and PID joined by power bonds (half-arrows), causal strokes at "
                   "the end the effort acts on, signals as full arrows ('bondlift diagram')",
                   lambda series, spec, summary: diagram_figure(spec)),
    "paper": ("the paper's four plots of the move: platform height, driving-link "
              "(slider) displacement, velocity and acceleration",
              lambda series, spec, summary: lift_plots.plot_paper_figures(series)),
    "speed_limits": ("platform velocity and acceleration against the speed limits",
                     _speed_limits),
    "motor": ("motor torque, current, voltage and speed with their limits",
              lambda series, spec, summary: drive_plots.plot_motor(series,
                                                                   motor_limits(spec))),
    "hydraulics": ("cylinder pressure, pump and lowering-valve flows, cylinder force",
                   lambda series, spec, summary: drive_plots.plot_hydraulics(
                       series, spec.drive.pump.relief_pressure
                       if spec.drive.pump is not None else None)),
    "torque_speed": ("operating points on the motor's torque-speed plane",
                     lambda series, spec, summary: drive_plots.plot_torque_speed(
                         series, motor_limits(spec), envelope=_envelope(spec),
                         peak_torque=summary.get("peak_motor_torque"))),
    "energy": ("electrical and shaft power, energy drawn",
               lambda series, spec, summary: drive_plots.plot_energy(series)),
    "pin_envelope": ("largest resultant force of every pin over the move",
                     lambda series, spec, summary: lift_plots.plot_pin_force_envelope(
                         series, (summary.get("structure") or {}).get("pin_forces"))),
    "link_loads": ("axial force, shear force and bending moment along every link at the "
                   "instant of its largest bending moment",
                   lambda series, spec, summary: lift_plots.plot_link_loads(
                       (summary.get("structure") or {}).get("links") or {})),
    "pin_forces": ("pin forces over time (x, y, resultant)",
                   lambda series, spec, summary: lift_plots.plot_pin_forces(series)),
}
"""Role -> (caption, maker) of the figures of one run, in report order. A maker returns
``None`` where its figure does not apply (no motor, no pin forces)."""


def write_figures(series: Series, spec: LiftSpec, folder: str | Path, *,
                  summary: Mapping | None = None, name: str = "",
                  meanwhile: Callable[[], object] | None = None) -> dict[str, Path]:
    """Draw the figures of :data:`FIGURES` that apply; PNG and SVG each.

    ``summary``: the run's summary (peaks of the continuous solution drawn as lines).

    Parameters
    ----------
    series
        The run's time series (columns as in ``timeseries.csv``).
    spec
        The lift the run is of.
    folder
        Folder the PNG and SVG files are written to.
    summary
        The run's summary: peaks of the continuous solution are drawn as lines.
    name
        Prefix of the file names (``<name>_<role>.png``), or none.
    meanwhile
        Other work done by this process while helper processes start on the figures
        (:func:`~bondlift.reporting.plots.save_figures`).

    Returns
    -------
    dict
        Role -> PNG path (the SVG beside it), in :data:`FIGURES` order.
    """
    stem = f"{name}_" if name else ""
    makers = {f"{stem}{role}": functools.partial(make, series, spec, summary or {})
              for role, (_, make) in FIGURES.items()}
    files = save_figures(makers, folder, meanwhile=meanwhile)  # shared among processes
    return {role: files[f"{stem}{role}"][0] for role in FIGURES if f"{stem}{role}" in files}


def write_outputs(run: LiftRun, spec: LiftSpec, folder: str | Path, *, name: str = "",
                  animation: bool = True,
                  phase: Callable[[str], None] | None = None) -> Artifacts:
    """Write the data files, figures and animation of one lift run.

    Parameters
    ----------
    run
        The simulated run (:func:`bondlift.scissor.simulation.run`).
    spec
        The lift it is a run of.
    folder
        Output folder (created if missing).
    name
        Prefix of every file name (``"up"`` writes ``up_timeseries.csv``, ...).
    animation
        Also write the GIF of the mechanism (a few seconds), drawn by this process while
        helper processes draw the figures.
    phase
        Called with the name of each step as it starts (``"data and plots"``, then
        ``"plots and animation"``), for progress.

    Returns
    -------
    Artifacts
        Every file written, figures by role.
    """
    phase = phase or (lambda name: None)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{name}_" if name else ""
    done: dict[str, Any] = {}

    def data_and_animation() -> None:  # by this process while helpers draw the figures
        done["artifacts"] = write_run_data(run, spec, folder, name=name)
        if animation:
            phase("plots and animation")
            done["gif"] = animate_lift(run.series, spec.stages, spec.link.length,
                                       folder / f"{stem}animation.gif")

    phase("data and plots")
    figures = write_figures(run.plotted, spec, folder, summary=run.summary, name=name,
                            meanwhile=data_and_animation)
    return replace(done["artifacts"], figures=figures, animation=done.get("gif"))


def caption(role: str) -> str:
    """The caption of a figure role of :data:`FIGURES` (the role itself if unknown).

    Parameters
    ----------
    role
        A figure role, a key of :data:`FIGURES`.
    """
    return FIGURES[role][0] if role in FIGURES else role.replace("_", " ")


def simulate_and_write(spec: LiftSpec, folder: str | Path, *, name: str = "",
                       animation: bool = True, figures: bool = True,
                       prepared: PreparedLift | None = None,
                       progress: Callable[[float], None] | None = None,
                       phase: Callable[[str], None] | None = None,
                       ) -> tuple[LiftRun, Artifacts]:
    """Simulate ``spec`` and write its outputs; on failure write what was computed.

    Parameters
    ----------
    spec
        The lift and its scenario.
    folder, name, animation
        As for :func:`write_outputs`.
    figures
        Draw the figures (and the animation); ``False`` writes the data files only.
    prepared
        The compiled lift to run (e.g. :meth:`PreparedLift.for_design` of another
        design's); default :func:`~bondlift.scissor.simulation.prepare` of ``spec``.
    progress
        Called with the simulated time reached (s).
    phase
        Called with the name of each step as it starts (``"solve"``, then as for
        :func:`write_outputs`), for progress.

    Raises
    ------
    SimulationError
        The run failed; its partial files (:func:`~bondlift.scissor.outputs.write_partial_run`)
        are written first.
    """
    prepared = prepared if prepared is not None else prepare(spec)
    if phase is not None:
        phase("solve")
    try:
        lift_run = run(prepared, progress=progress)
    except SimulationError as error:
        write_partial_run(getattr(error, "partial_run", None), spec, folder, name=name)
        raise
    if not figures:
        if phase is not None:
            phase("data")
        return lift_run, write_run_data(lift_run, spec, folder, name=name)
    return lift_run, write_outputs(lift_run, spec, folder, name=name, animation=animation,
                                   phase=phase)
