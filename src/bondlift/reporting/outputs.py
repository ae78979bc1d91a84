"""Everything ``bondlift simulate`` writes for one lift run, as a library call.

:func:`write_outputs` writes the data files (:func:`bondlift.scissor.outputs.write_run_data`:
``timeseries.csv``, ``columns.json``, ``summary.json``), the figures of
:data:`FIGURES` and the animation, and returns the :class:`Artifacts` naming each file;
the report is built from those Artifacts (:mod:`bondlift.reporting.lift_report`), never
from the files that happen to be in the folder.

It lives here, above :mod:`bondlift.scissor` (cli/reporting import scissor, never the
reverse), because it draws with matplotlib, in other processes
(:mod:`bondlift.reporting.figure_workers`): importing this module loads no matplotlib.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping, Sequence
from contextlib import nullcontext
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bondlift.errors import SimulationError
from bondlift.reporting.figure_workers import Drawings, FigureWorkers, warm_plotting
from bondlift.scissor.joints import joint_connections
from bondlift.scissor.metrics import EN1570_SPEED, UL2344_LOWERING
from bondlift.scissor.outputs import Artifacts, write_partial_run, write_run_data
from bondlift.scissor.ratings import torque_speed_envelope
from bondlift.scissor.simulation import LiftRun, PreparedLift, prepare, run
from bondlift.scissor.spec import LiftSpec

if TYPE_CHECKING:  # matplotlib loads in the processes that draw (figure_workers)
    from matplotlib.figure import Figure

    from bondlift.reporting import drive_plots

Series = Mapping[str, np.ndarray]
FigureMaker = Callable[[Series, LiftSpec, Mapping], "Figure | None"]


def motor_limits(spec: LiftSpec) -> drive_plots.MotorLimits:
    """The motor constants, limits and ratings of ``spec`` (``None`` where absent).

    Parameters
    ----------
    spec
        The lift whose drive is drawn.
    """
    from bondlift.reporting import drive_plots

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


# the figure makers import the plotting modules (and so matplotlib) when they draw: the
# process that simulates and writes the data files never needs them
def _schematic(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    from bondlift.reporting import lift_plots

    load = spec.platform.load_position
    return lift_plots.plot_schematic(
        spec.stages, spec.link.length, spec.scenario.initial_height,
        joint_connections(spec.stages),
        load_position=load if load is not None else spec.link.length / 2,
        actuator=spec.drive.placement)


def _bond_graph(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    from bondlift.reporting.diagram import diagram_figure
    from bondlift.reporting.lift_diagram import lift_diagram

    return diagram_figure(lift_diagram(spec))


def _paper(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    from bondlift.reporting import lift_plots

    return lift_plots.plot_paper_figures(series)


def _speed_limits(series: Series, spec: LiftSpec, summary: Mapping) -> Figure:
    from bondlift.reporting import lift_plots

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


def _motor(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import drive_plots

    return drive_plots.plot_motor(series, motor_limits(spec))


def _hydraulics(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import drive_plots

    pump = spec.drive.pump
    return drive_plots.plot_hydraulics(series, pump.relief_pressure if pump is not None
                                       else None)


def _envelope(spec: LiftSpec):
    motor = spec.drive.type == "motor" and spec.drive.motor is not None
    return torque_speed_envelope(spec) if motor and spec.controller is not None else None


def _torque_speed(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import drive_plots

    return drive_plots.plot_torque_speed(series, motor_limits(spec), envelope=_envelope(spec),
                                         peak_torque=summary.get("peak_motor_torque"))


def _energy(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import drive_plots

    return drive_plots.plot_energy(series)


def _pin_envelope(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import lift_plots

    return lift_plots.plot_pin_force_envelope(
        series, (summary.get("structure") or {}).get("pin_forces"))


def _link_loads(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import lift_plots

    return lift_plots.plot_link_loads((summary.get("structure") or {}).get("links") or {})


def _pin_forces(series: Series, spec: LiftSpec, summary: Mapping) -> Figure | None:
    from bondlift.reporting import lift_plots

    return lift_plots.plot_pin_forces(series)


FIGURES: dict[str, tuple[str, FigureMaker]] = {
    "schematic": ("the lift at its initial height, each pin labelled as its "
                  "pin_force_<joint>_x/_y columns are", _schematic),
    "bond_graph": ("the bond graph at component level: links, joints, slider, platform, "
                   "motor, screw and PID joined by power bonds (half-arrows), causal strokes at "
                   "the end the effort acts on, signals as full arrows ('bondlift diagram')",
                   _bond_graph),
    "paper": ("the paper's four plots of the move: platform height, driving-link "
              "(slider) displacement, velocity and acceleration", _paper),
    "speed_limits": ("platform velocity and acceleration against the speed limits",
                     _speed_limits),
    "motor": ("motor torque, current, voltage and speed with their limits", _motor),
    "hydraulics": ("cylinder pressure, pump and lowering-valve flows, cylinder force",
                   _hydraulics),
    "torque_speed": ("operating points on the motor's torque-speed plane", _torque_speed),
    "energy": ("electrical and shaft power, energy drawn", _energy),
    "pin_envelope": ("largest resultant force of every pin over the move", _pin_envelope),
    "link_loads": ("axial force, shear force and bending moment along every link at the "
                   "instant of its largest bending moment", _link_loads),
    "pin_forces": ("pin forces over time (x, y, resultant)", _pin_forces),
}
"""Role -> (caption, maker) of the figures of one run, in report order. A maker returns
``None`` where its figure does not apply (no motor, no pin forces)."""

LIFT_FIGURES = ("schematic", "bond_graph")
"""The roles of :data:`FIGURES` drawn from the lift alone (its makers are given no series
and no summary): they are drawn while the lift is compiled and simulated."""

FORMATS = ("png", "svg")
"""The file formats figures can be written in; PNG alone by default (``--svg`` adds SVG,
which takes a third as long again to write)."""

DRAWING_ORDER = ("paper", "pin_forces", "motor", "hydraulics", "link_loads", "torque_speed",
                 "pin_envelope", "speed_limits", "energy")
"""The run's figures (after the animation) in the order the workers take them: longest
first (0.1-0.2 s each), so that the two processors finish together (the report keeps
the order of :data:`FIGURES`)."""

ANIMATION_COLUMNS = ("time", "link_angle", "platform_height", "reference_height")
"""The columns of a run's series the animation draws."""


def start_figures(spec: LiftSpec, folder: str | Path, *, name: str = "",
                  animation: bool = True, formats: Sequence[str] = ("png",),
                  processes: int | None = None,
                  workers: FigureWorkers | None = None) -> FigureWorkers:
    """Processes that draw the figures (and animation) of a run of ``spec``, started now.

    Use it as a context manager around the compile and the run: the figures of
    :data:`LIFT_FIGURES` are drawn meanwhile; :func:`write_outputs` with ``figures=`` it
    hands the run to them. If the run fails, leaving the context stops the workers and
    nothing is written.

    Parameters
    ----------
    spec
        The lift.
    folder
        Output folder.
    name
        Prefix of the file names, as for :func:`write_outputs`.
    animation
        Also draw the GIF.
    formats
        Formats of the figures (of :data:`FORMATS`).
    processes
        Processes drawing; default one per processor
        (:func:`~bondlift.reporting.figure_workers.figure_processes`).
    workers
        Workers of :meth:`FigureWorkers.started
        <bondlift.reporting.figure_workers.FigureWorkers.started>`, forked before the lift
        was read: they are told what to draw (``processes`` is theirs), rather than new
        ones forked.
    """
    unknown = [extension for extension in formats if extension not in FORMATS]
    if unknown or not formats:
        raise ValueError(f"figure formats must be some of {FORMATS}, got {tuple(formats)}")
    stem = f"{name}_" if name else ""
    early = {f"{stem}{role}": functools.partial(FIGURES[role][1], {}, spec, {})
             for role in LIFT_FIGURES}
    roles = sorted((role for role in FIGURES if role not in LIFT_FIGURES),
                   key=lambda role: DRAWING_ORDER.index(role) if role in DRAWING_ORDER
                   else len(DRAWING_ORDER))
    late = ([f"{stem}animation"] if animation else []) + [f"{stem}{role}" for role in roles]
    drawings = functools.partial(_run_drawings, spec, Path(folder), stem, animation)
    if workers is not None:
        return workers.plan(early, folder, late_names=late, late=drawings, formats=formats)
    return FigureWorkers(early, folder, late_names=late, late=drawings, formats=formats,
                         processes=processes, warm=warm_plotting)


def _run_drawings(spec: LiftSpec, folder: Path, stem: str, animation: bool,
                  data: tuple[Series, Series, Mapping]) -> Drawings:
    plotted, moving, summary = data
    drawings: dict[str, Any] = {}
    if animation:
        drawings[f"{stem}animation"] = functools.partial(
            _animation, moving, spec, folder / f"{stem}animation.gif")
    drawings.update({f"{stem}{role}": functools.partial(make, plotted, spec, summary)
                     for role, (_, make) in FIGURES.items() if role not in LIFT_FIGURES})
    return drawings


def _animation(series: Series, spec: LiftSpec, path: Path) -> Path:
    from bondlift.reporting.animation import animate_lift

    return animate_lift(series, spec.stages, spec.link.length, path)


def _run_data(run: LiftRun) -> tuple[dict, dict, Mapping]:
    series = run.series
    moving = {column: np.asarray(series[column]) for column in ANIMATION_COLUMNS
              if column in series}
    plotted = {column: np.asarray(values) for column, values in run.plotted.items()}
    return plotted, moving, run.summary


def write_figures(series: Series, spec: LiftSpec, folder: str | Path, *,
                  summary: Mapping | None = None, name: str = "",
                  formats: Sequence[str] = ("png",),
                  meanwhile: Callable[[], object] | None = None) -> dict[str, Path]:
    """Draw the figures of :data:`FIGURES` that apply, in each format.

    Parameters
    ----------
    series
        The run's time series (columns as in ``timeseries.csv``).
    spec
        The lift the run is of.
    folder
        Folder the files are written to.
    summary
        The run's summary: peaks of the continuous solution are drawn as lines.
    name
        Prefix of the file names (``<name>_<role>.png``), or none.
    formats
        Formats of the figures (of :data:`FORMATS`): PNG alone by default.
    meanwhile
        Other work done by this process while the workers draw.

    Returns
    -------
    dict
        Role -> PNG path (or the first format's; any other beside it), in
        :data:`FIGURES` order.
    """
    stem = f"{name}_" if name else ""
    plotted = {column: np.asarray(values) for column, values in series.items()}
    with start_figures(spec, folder, name=name, animation=False, formats=formats) as workers:
        if meanwhile is not None:
            meanwhile()
        workers.submit((plotted, {}, summary or {}))
        files = workers.finish()
    return {role: files[f"{stem}{role}"][0] for role in FIGURES if f"{stem}{role}" in files}


def write_outputs(run: LiftRun, spec: LiftSpec, folder: str | Path, *, name: str = "",
                  animation: bool = True, formats: Sequence[str] = ("png",),
                  figures: FigureWorkers | None = None,
                  phase: Callable[[str], None] | None = None,
                  step: Callable[[int, int], None] | None = None,
                  meanwhile: Callable[[], object] | None = None) -> Artifacts:
    """Write the data files, figures and animation of one lift run.

    The figures and the animation are drawn by other processes (:func:`start_figures`)
    while this one writes the data files.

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
        Also write the GIF of the mechanism.
    formats
        Formats of the figures (of :data:`FORMATS`): PNG alone by default.
    figures
        The workers of :func:`start_figures` started before the run (then ``name``,
        ``animation`` and ``formats`` are theirs); default: started now.
    phase
        Called with the name of each step as it starts (``"data"``, then ``"plots"`` or
        ``"plots and animation"``), for progress.
    step
        Called with (figures finished, figures in all) as they finish, for progress.
    meanwhile
        Other work for this process once the data files are written, done while the
        figures are drawn (e.g. storing the compiled model).

    Returns
    -------
    Artifacts
        Every file written, figures by role.
    """
    phase = phase or (lambda name: None)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    stem = f"{name}_" if name else ""
    context = nullcontext(figures) if figures is not None else \
        start_figures(spec, folder, name=name, animation=animation, formats=formats)
    with context as workers:
        workers.submit(_run_data(run))
        phase("data")
        artifacts = write_run_data(run, spec, folder, name=name)
        if meanwhile is not None:
            meanwhile()
        phase("plots and animation" if f"{stem}animation" in workers.names else "plots")
        files = workers.finish(step)
    drawn = {role: files[f"{stem}{role}"][0] for role in FIGURES if f"{stem}{role}" in files}
    gif = files.get(f"{stem}animation")
    return replace(artifacts, figures=drawn, animation=gif[0] if gif else None)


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
                       formats: Sequence[str] = ("png",),
                       prepared: PreparedLift | None = None,
                       drawing: FigureWorkers | None = None,
                       progress: Callable[[float], None] | None = None,
                       phase: Callable[[str], None] | None = None,
                       step: Callable[[int, int], None] | None = None,
                       meanwhile: Callable[[], object] | None = None,
                       ) -> tuple[LiftRun, Artifacts]:
    """Simulate ``spec`` and write its outputs; on failure write what was computed.

    Parameters
    ----------
    spec
        The lift and its scenario.
    folder, name, animation, formats
        As for :func:`write_outputs`.
    figures
        Draw the figures (and the animation); ``False`` writes the data files only.
    prepared
        The compiled lift to run (e.g. :meth:`PreparedLift.for_design` of another
        design's); default :func:`~bondlift.scissor.simulation.prepare` of ``spec``.
    drawing
        The workers of :func:`start_figures` started before (e.g. before the compile),
        given the run once it is done; default: started after the run.
    progress
        Called with the simulated time reached (s).
    phase
        Called with the name of each step as it starts (``"solve"``, then as for
        :func:`write_outputs`), for progress.
    step, meanwhile
        As for :func:`write_outputs` (``meanwhile`` is done after the data files
        without figures too).

    Raises
    ------
    SimulationError
        The run failed; its partial files (:func:`~bondlift.scissor.outputs.write_partial_run`)
        are written first (and no figure).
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
        artifacts = write_run_data(lift_run, spec, folder, name=name)
        if meanwhile is not None:
            meanwhile()
        return lift_run, artifacts
    return lift_run, write_outputs(lift_run, spec, folder, name=name, animation=animation,
                                   formats=formats, figures=drawing, phase=phase, step=step,
                                   meanwhile=meanwhile)
