"""A lift scenario from description to time series and summary.

:func:`prepare` builds the bond graph of a :class:`~bondlift.scissor.spec.LiftSpec`,
derives and compiles it once and finds the static equilibrium it starts from;
:func:`run` simulates it (any number of times, for any parameter overrides) and
returns a :class:`LiftRun` with the time series and summary.
"""

from __future__ import annotations

import csv
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bondlift.errors import ModelError, PivotGrowthError, SimulationError
from bondlift.io.files import atomic_write
from bondlift.library.parameters import ARMATURE_FLUX
from bondlift.numerics import model_store, native
from bondlift.numerics.compiled import CompiledModel, StopEvent, compile_system
from bondlift.numerics.dense import DenseSolution, dense_solution
from bondlift.numerics.equilibrium import equilibrium
from bondlift.numerics.partition import CONDITION_LIMIT
from bondlift.numerics.result import Result
from bondlift.numerics.simulate import simulate
from bondlift.scissor.actuators import actuator_length
from bondlift.scissor.envelopes import (
    StructuralLoads,
    structural_quantities,
    structural_summary,
)
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.joints import JOINT_AXES, joint_names
from bondlift.scissor.metrics import FLOORS, MoveContext, lift_summary, monitored_quantities
from bondlift.scissor.ratings import rating_warnings
from bondlift.scissor.spec import LiftSpec, design_parameters

if TYPE_CHECKING:  # the bond-graph engine (sympy) loads where a lift is built
    from bondlift.core.graph import BondGraph
    from bondlift.scissor.model import LiftDesign

__all__ = ["MOTOR_COLUMNS", "MOTOR_QUANTITIES", "SERIES_COLUMNS", "SINGULAR_MARGIN",
           "SINGULAR_STOPS", "SUMMARY_COLUMNS", "DENSE_RTOL", "LiftRun", "PreparedLift",
           "design_of", "design_parameters", "holding_force", "lift_structure",
           "move_context", "pin_force_columns", "prepare", "prepare_stored", "run",
           "simulate_lift", "starting_state", "store_key", "store_prepared",
           "timeseries_columns", "write_timeseries"]

_BUILDING = {"build_lift_graph": "bondlift.scissor.assembly",
             "motor_drive_of": "bondlift.scissor.drives"}


def __getattr__(name: str) -> Any:
    # what builds a lift, importable from here as before, loaded (with sympy) when asked
    # for: a lift taken from the model store runs without the bond-graph engine
    if name in _BUILDING:
        import importlib

        return getattr(importlib.import_module(_BUILDING[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


SERIES_COLUMNS = ("time", "platform_height", "platform_velocity", "platform_acceleration",
                  "link_angle", "slider_position", "slider_velocity", "slider_acceleration",
                  "motor_speed", "motor_current", "motor_voltage", "motor_torque",
                  "reference_height", "slider_drive_force", "guide_reaction")
ACTUATOR_COLUMNS = ("actuator_length", "actuator_velocity", "actuator_force")
"""Columns of a drive along an actuator line (``drive.from``/``drive.to``)."""
HYDRAULIC_COLUMNS = ("cylinder_pressure", "cylinder_stroke", "pump_flow", "valve_flow",
                     "pump_power")
"""Columns of a hydraulic drive."""
SINGULAR_MARGIN = 2.0  # deg from flat or vertical where a run is stopped
SINGULAR_STOPS = (
    StopEvent("flat", f"link_angle - {float(np.radians(SINGULAR_MARGIN))!r}", -1),
    StopEvent("vertical", f"{float(np.radians(90 - SINGULAR_MARGIN))!r} - link_angle", -1),
)
MOTOR_QUANTITIES = ("motor_speed", "motor_current", "motor_voltage", "motor_torque")
"""The motor's columns of ``timeseries.csv`` (rad/s, A, V, N m)."""
MOTOR_COLUMNS = (*MOTOR_QUANTITIES, "reference_height")


def design_of(spec: LiftSpec) -> LiftDesign:
    """The mechanism numbers of a lift.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    LiftDesign
        Its mechanism, by keyword (for the closed forms of the statics and sizing).
    """
    joints = {} if spec.joints is None else {"joint_stiffness": spec.joints.stiffness,
                                             "joint_damping": spec.joints.damping}
    from bondlift.scissor.model import LiftDesign

    return LiftDesign(
        stages=spec.stages, length=spec.link.length, link_mass=spec.link.mass,
        platform_mass=spec.platform.mass, slider_mass=spec.slider.mass,
        slider_friction=spec.slider.friction, gravity=spec.gravity, **joints,
        link_inertia=spec.link.inertia, platform_load_position=spec.platform.load_position,
        platform_inertia=spec.platform.inertia)


def holding_force(design: LiftDesign, height: float) -> float:
    """Slider force (N, +x) that holds the lift still at ``height``.

    Parameters
    ----------
    design
        The mechanism.
    height
        Platform height (m).

    Returns
    -------
    float
    """
    theta = angle_at_height(height, design.stages, design.length)
    return float(static_slider_force(theta, design.stages, design.platform_weight,
                                     design.links_weight))


def hydraulic_structure(spec: LiftSpec) -> tuple:
    """What of a hydraulic drive changes its bond graph beyond parameter values.

    Parameters
    ----------
    spec
        A hydraulic lift.

    Returns
    -------
    tuple
        Hashable: the cylinder's acting and which optional sections the drive has.
    """
    drive = spec.drive
    assert drive.cylinder is not None
    return (drive.cylinder.acting, drive.hose_rupture is None, drive.fluid is None,
            drive.hose is None, drive.flow_control is None, drive.rupture_valve is None,
            drive.check_valve is None, drive.directional_valve is None)


def screw_hand(spec: LiftSpec) -> str:
    """The hand of an electric linear actuator's screw: positive motor speed raises.

    It follows the sign of dl/dH at the initial height: a design whose actuator
    shortens as the platform rises (over centre) needs the other hand.

    Parameters
    ----------
    spec
        A lift with a motor-driven actuator line (``drive.placement``).

    Returns
    -------
    str
        ``"right"`` (the actuator lengthens as the platform rises) or ``"left"``.
    """
    assert spec.drive.placement is not None, "an actuator line"
    theta0 = float(np.arcsin(spec.scenario.initial_height / spec.max_height))
    _, rate = actuator_length(spec.drive.placement, spec.stages, spec.link.length, theta0)
    return "right" if rate > 0 else "left"


def lift_structure(spec: LiftSpec) -> tuple:
    """What the compiled model of ``spec`` is made of, beyond its parameter values.

    Two lifts with the same structure share one compiled model: the stage count, the
    formulation, the drive type (and a force drive's expression), the reference profile,
    the controller's type (and a scheduled PID's gain table), which controller actions are
    present (integral, derivative, limiter, anti-windup),
    whether the drive has a current limit, a lossy gearbox and a lossy screw, and an
    electric actuator's screw hand (:func:`screw_hand`).

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    tuple
        Comparable and hashable: equal for lifts that share a compiled model.
    """
    scenario = spec.scenario
    # the attachment points are numbers in the graph (a Placement is hashable)
    structure: tuple = (spec.stages, scenario.formulation, spec.drive.type,
                        spec.drive.placement)
    if spec.drive.type == "force":
        return (*structure, spec.drive.force)
    if spec.drive.type == "hydraulic":
        move = float(np.sign(scenario.target_height - scenario.initial_height))
        return (*structure, move, *hydraulic_structure(spec))
    controller, drive = spec.controller, spec.drive
    assert controller is not None, "a motor drive has a controller"
    if drive.placement is not None:  # the screw's hand is a choice of the graph
        structure = (*structure, screw_hand(spec))
    return (*structure, scenario.reference, controller.type, controller.schedule,
            controller.ti is None, controller.td > 0, controller.tracking_time is None,
            controller.voltage_limit is None, controller.anti_windup,
            drive.current_limit is None, not drive.lossy_gearbox, not drive.lossy_screw)


@dataclass
class PreparedLift:
    """A lift compiled once, with the equilibrium state it starts from.

    Attributes
    ----------
    spec
        The lift description this run is for.
    graph, model
        The bond graph and its compiled model (shared by every design of a study). The
        graph is ``None`` for a lift taken from the model store (:func:`prepare_stored`;
        :func:`~bondlift.scissor.assembly.build_lift_graph` of ``spec`` builds it).
    initial_state
        The static equilibrium at the initial height for ``parameters``.
    hold_parameters
        Parameter values that hold the lift for the equilibrium (force drive).
    parameters
        Parameter values overriding the compiled defaults: :func:`design_parameters` of
        ``spec`` when the model was compiled for another design, else empty.
    """

    spec: LiftSpec
    graph: BondGraph | None
    model: CompiledModel
    initial_state: np.ndarray
    hold_parameters: dict[str, float] = field(default_factory=dict)
    parameters: dict[str, float] = field(default_factory=dict)
    store_key: tuple | None = None
    """The model store's key of this lift's compiled model, where :func:`store_prepared`
    may keep it (its own design's compile only: never a model compiled for another)."""

    @property
    def motor_driven(self) -> bool:
        return self.spec.drive.type == "motor"

    def for_design(self, spec: LiftSpec) -> PreparedLift:
        """The same compiled model set up for ``spec``: new parameters and start state.

        Parameters
        ----------
        spec
            A lift of the same :func:`lift_structure`.

        Returns
        -------
        PreparedLift
            Sharing this one's graph and compiled model.

        Raises
        ------
        ModelError
            ``spec`` has another :func:`lift_structure` (it needs its own compile).
        """
        if lift_structure(spec) != lift_structure(self.spec):
            raise ModelError("this design changes the structure of the model (stages, "
                             "formulation, drive, reference or controller actions); prepare "
                             "it separately", f"lift {spec.name!r}")
        parameters = design_parameters(spec)
        condition = self.model.partition_condition({**self.hold_parameters, **parameters})
        if not condition < CONDITION_LIMIT:
            raise ModelError(f"the exact formulation's coordinate partition, chosen for the "
                             f"compiled design, is ill-conditioned at this design's start "
                             f"(condition number {condition:.3g}, limit {CONDITION_LIMIT:g}); "
                             "prepare it separately", f"lift {spec.name!r}")
        initial = starting_state(self.model, {**self.hold_parameters, **parameters})
        return PreparedLift(spec, self.graph, self.model, initial, dict(self.hold_parameters),
                            parameters)


def prepare(spec: LiftSpec, graph: BondGraph | None = None,
            jit: bool | None = None, pivoting: bool = True) -> PreparedLift:
    """Build (or take ``graph``), derive, compile and find the starting equilibrium.

    ``jit``: run the right-hand side and outputs as native code (compiled once per
    machine and lift structure, a second or more, then loaded from a cache; several
    times faster per run); ``None`` takes the environment's choice (``BONDLIFT_JIT``, on
    by default where a C compiler is found; see :mod:`bondlift.numerics.native`). Both
    run the same expressions: the numbers are the same either way.

    Parameters
    ----------
    spec
        The lift.
    graph
        Its bond graph, if already built
        (:func:`~bondlift.scissor.assembly.build_lift_graph`).
    jit
        Native code (see above).
    pivoting
        Solve the exact lift's implicit systems by the static-pivot LU (else the sparse
        QR; see :func:`~bondlift.numerics.compiled.compile_system`). :func:`run` falls
        back to the QR by itself where the LU's pivots do not hold on a motion.

    Returns
    -------
    PreparedLift
    """
    from bondlift.core.equations import derive_equations
    from bondlift.scissor.assembly import build_lift_graph

    graph = graph if graph is not None else build_lift_graph(spec)
    native_code = native.wanted(True) if jit is None else jit
    model = compile_system(derive_equations(graph), jit=native_code, pivoting=pivoting)
    hold = {"drive_hold": 1.0} if "drive_hold" in model.parameter_names else {}
    return PreparedLift(spec, graph, model, starting_state(model, hold), hold)


def store_key(spec: LiftSpec, jit: bool) -> tuple:
    """The model store's key of the compiled model of ``spec``: structure, jit, compiler.

    With native code the C compiler is part of it: another ``$CC`` compiles its own.

    Parameters
    ----------
    spec
        The lift.
    jit
        Whether the model runs native code.
    """
    return ("scissor-lift", lift_structure(spec), bool(jit),
            native.compiler() if jit else None)


def prepare_stored(spec: LiftSpec, graph: BondGraph | None = None,
                   jit: bool | None = None,
                   phase: Callable[[str], None] | None = None) -> PreparedLift:
    """:func:`prepare`, taking the compiled model from the model store where it is kept.

    A lift of the same :func:`lift_structure` compiled by an earlier process (and kept
    by :func:`store_prepared`) is loaded, without sympy, in a few tens of milliseconds,
    and set up for ``spec`` as :meth:`PreparedLift.for_design` does: the numbers are
    those :func:`prepare` gives. Where ``spec`` would choose another coordinate
    partition (or pivot order of its implicit solves) than the stored design, the lift
    stored for that choice is taken (each choice of a structure is stored apart). It is
    compiled afresh (and may then be stored) where nothing suitable is kept, or with the
    store turned off (:mod:`bondlift.numerics.model_store`).

    Parameters
    ----------
    spec, graph, jit
        As for :func:`prepare`.
    phase
        Called with ``"build"`` and ``"compile"`` as those start (not at all when the
        model is taken from the store), for progress.

    Returns
    -------
    PreparedLift
        With :attr:`~PreparedLift.store_key` set where it was compiled here.
    """
    native_code = native.wanted(True) if jit is None else jit
    key = store_key(spec, native_code)
    stored = model_store.load(key)
    while isinstance(stored, PreparedLift):
        try:
            return _stored_for(stored, spec)
        except _OtherChoiceError as other:  # this design's own partition/pivots: stored apart
            if key[-2:] == ("choice", other.choice):
                break  # (stored for it, yet it chooses another at its start: compile)
            key = (*store_key(spec, native_code), "choice", other.choice)
            stored = model_store.load(key)
        except ModelError:
            break  # ill-conditioned at this design's start: compile it
    if graph is None:
        from bondlift.scissor.assembly import build_lift_graph

        if phase is not None:
            phase("build")
        graph = build_lift_graph(spec)
    if phase is not None:
        phase("compile")
    prepared = prepare(spec, graph, jit=native_code)
    prepared.store_key = key
    return prepared


def _stored_for(stored: PreparedLift, spec: LiftSpec) -> PreparedLift:
    model, parameters = stored.model, design_parameters(spec)
    if parameters == design_parameters(stored.spec):  # the stored design itself
        return PreparedLift(spec, None, model, stored.initial_state,
                            dict(stored.hold_parameters))
    prepared = stored.for_design(spec)
    vector = model.parameter_vector({**stored.hold_parameters, **parameters})
    if model.partition is not None:
        chosen = model.choose_partition(vector)
        if chosen is None or (chosen.dependent, chosen.independent) != (
                model.partition.dependent, model.partition.independent):
            raise _OtherChoiceError((chosen.dependent if chosen is not None else (), None))
    pivots = model.choose_pivots(vector)
    if pivots != model.pivots:
        raise _OtherChoiceError((model.partition.dependent if model.partition else (),
                                 pivots))
    return prepared


class _OtherChoiceError(ModelError):
    """A design would choose another coordinate partition, or other pivots for the
    implicit solves, than the stored lift's: ``choice`` is ``(dependent, pivots)``."""

    def __init__(self, choice: tuple) -> None:
        super().__init__("another coordinate partition or pivot order than the stored lift's")
        self.choice = choice


def store_prepared(prepared: PreparedLift) -> bool:
    """Keep ``prepared``'s compiled model in the model store, for later processes.

    Call it after a run: the functions the run made (outputs, monitored quantities,
    native code) are stored with the model. Does nothing for a lift not compiled for
    its own design (:attr:`PreparedLift.store_key` ``None``), with nothing new since
    it was last stored, or without the native code it was asked to run (a compiler
    that failed: a later process tries again).

    Parameters
    ----------
    prepared
        A lift of :func:`prepare_stored`.

    Returns
    -------
    bool
        Whether it was written.
    """
    model = prepared.model
    if prepared.store_key is None or model.made_functions <= model.stored_functions:
        return False
    if model.native_expected and model.native is None:
        return False  # native code failed here: a later process compiles (and may store)
    kept = PreparedLift(prepared.spec, None, model, prepared.initial_state,
                        dict(prepared.hold_parameters))
    if model_store.save(prepared.store_key, kept) is None:
        return False
    model.stored_functions = model.made_functions
    return True


def starting_state(model: CompiledModel, parameters: Mapping[str, float] | None = None,
                   ) -> np.ndarray:
    """Rest at the initial height: pin gaps deflected and armature current at holding.

    Parameters
    ----------
    model
        The compiled lift.
    parameters
        Parameter overrides (SI) to find the equilibrium for.

    Returns
    -------
    numpy.ndarray
        The state vector.
    """
    # displacements of compliances: pin gaps, and the oil of a hydraulic drive, whose
    # rates must vanish too (at rest a gap's rate is zero anyway)
    free, balanced = equilibrium_unknowns(model)
    return equilibrium(model, model.initial_state(parameters), free, balanced,
                       parameters=parameters, t=-1.0)


def equilibrium_unknowns(model: CompiledModel) -> tuple[list[str], list[str]]:
    """The states a lift's static equilibrium solves for, and the rates it zeroes.

    Parameters
    ----------
    model
        The compiled lift.

    Returns
    -------
    free : list of str
        Displacements of the compliances (pin gaps, the oil of a hydraulic drive:
        m, m^3) and the motor's armature flux (V s), found so that ...
    balanced : list of str
        ... every momentum and every displacement is at rest (rates zero).
    """
    gaps = model.states_of_kind("displacement")
    momenta = model.states_of_kind("momentum")
    armature = f"motor.{ARMATURE_FLUX}"
    return gaps + [s for s in momenta if s == armature], momenta + gaps


DENSE_RTOL = 1e-4
"""Tolerance of the continuous solution the summary's extremes are read from, relative
to each quantity's largest magnitude."""


@dataclass
class LiftRun:
    """A simulated lift scenario.

    Attributes
    ----------
    series
        Time series on the output grid (SI), by column name.
    summary
        Metrics and warnings, from the continuous solution.
    result
        The engine's result (states, solver statistics).
    dense
        The continuous solution of the monitored quantities, or ``None`` for a run of
        fewer than two points.
    resolved
        The columns of ``series`` at the output points and at the times the dense
        solutions added where the motion changes fast (start-up spikes, pin ringing):
        what plots draw. ``None`` for a run that keeps only some columns.
    """

    series: dict[str, np.ndarray]
    summary: dict
    result: Result
    dense: DenseSolution | None = None
    resolved: dict[str, np.ndarray] | None = None

    @property
    def plotted(self) -> dict[str, np.ndarray]:
        """:attr:`resolved` where there is one, else :attr:`series`."""
        return self.resolved if self.resolved is not None else self.series

    @property
    def columns(self) -> list[str]:
        return list(self.series)


def pin_force_columns(stages: int, formulation: str = "parasitic") -> list[str]:
    """Names of the pin-force columns (N) of a lift.

    Parameters
    ----------
    stages
        Number of stages n.
    formulation
        ``"parasitic"`` or ``"exact"``.

    Returns
    -------
    list of str
    """
    return [f"pin_force_{joint}_{axis}" for joint in joint_names(stages, formulation)
            for axis in JOINT_AXES.get(joint, "xy")]


def simulate_lift(spec: LiftSpec, *, jit: bool | None = None,
                  progress: Callable[[float], None] | None = None) -> LiftRun:
    """Simulate a lift's scenario: :func:`prepare` then :func:`run`.

    Parameters
    ----------
    spec
        The lift, with its scenario (``scenario.rtol``/``atol`` are honoured).
    jit
        Native code (see :func:`prepare`).
    progress
        Called with the simulated time reached (s).

    Returns
    -------
    LiftRun
        Series on the output grid, summary from the continuous solution; write it with
        :func:`bondlift.reporting.outputs.write_outputs`.

    Raises
    ------
    SimulationError
        The solver failed; the partial run is attached as ``partial_run``.
    """
    return run(prepare(spec, jit=jit), progress=progress)


def run(prepared: PreparedLift, parameters: Mapping[str, float] | None = None,
        progress: Callable[[float], None] | None = None, rtol: float | None = None,
        atol: float | None = None, columns: Sequence[str] | None = None) -> LiftRun:
    """Simulate the scenario; on solver failure the partial run is attached to the error.

    Parameters
    ----------
    prepared
        The compiled lift (:func:`prepare`, or :meth:`PreparedLift.for_design`).
    parameters
        Further parameter overrides (SI); the start state is found again for them.
    progress
        Called with the simulated time reached (s).
    rtol, atol
        Solver tolerances; default the scenario's (``scenario.rtol``, ``scenario.atol``).
    columns
        Only these time series (besides those the summary needs): a study that keeps the
        summary only skips evaluating the pin forces. Default: all.
    """
    scenario = prepared.spec.scenario
    rtol = scenario.rtol if rtol is None else rtol
    atol = scenario.atol if atol is None else atol
    extra = dict(parameters or {})
    values = {**prepared.parameters, **extra}
    initial = prepared.initial_state if not extra else \
        starting_state(prepared.model, {**prepared.hold_parameters, **values})
    try:
        result = simulate(prepared.model, scenario.duration, scenario.output_step,
                          parameters=values or None, initial=initial, rtol=rtol, atol=atol,
                          progress=progress, max_order=highest_order(prepared.model, rtol),
                          events=SINGULAR_STOPS)
    except PivotGrowthError as error:
        # the pivots chosen at the compiled design's start do not hold on this motion:
        # the same lift compiled with the sparse QR, which needs none
        fallback = prepare(prepared.spec, prepared.graph, jit=prepared.model.native is not None,
                           pivoting=False)
        lift_run = run(fallback, parameters, progress, rtol, atol, columns)
        lift_run.summary["warnings"].append(
            f"the static pivots of the exact lift's implicit solves did not hold on this "
            f"motion ({error.message.split(': ')[0]}); it was solved again by the sparse "
            "QR")
        return lift_run
    except SimulationError as error:
        partial = error.partial
        error.partial_run = None if partial is None else _lift_run(prepared, partial, columns)
        raise
    if result.status == "event":
        which = "flat (theta -> 0)" if result.event == "flat" else "vertical (theta -> 90 deg)"
        stopped = SimulationError(
            f"the mechanism approaches its singular {which} configuration at t = "
            f"{result.time[-1]:.4g} s (link angle {np.degrees(result['link_angle'][-1]):.2f} "
            "deg): the actuator force or the control authority would grow without bound; "
            "stopped there", f"lift {prepared.spec.name!r}")
        stopped.partial = result
        stopped.partial_run = _lift_run(prepared, result, columns)
        raise stopped
    return _lift_run(prepared, result, columns)


SUMMARY_COLUMNS = ("time", "platform_height", "platform_velocity", "link_angle",
                   "motor_current", "motor_voltage", "motor_torque")


def highest_order(model: CompiledModel, rtol: float) -> int | None:
    """The highest BDF order for a lift's run at ``rtol``: 3 or CVODES' own (5).

    Rigid loops under feedback are lightly damped oscillators, where BDF above order 3
    is stability-limited. CVODES driven directly
    (:mod:`bondlift.numerics.native_cvodes`) detects that and lowers the order itself
    (its stability limit detection), which through CasADi it cannot: there, and for
    exact loops at tolerances looser than :data:`HIGH_ORDER_RTOL`, order 3 is the cap.
    Measured on the paper lift (steps, with the detection): rtol 1e-6, 946 at order 5
    against 1562 at 3; 1e-5, 673 against 908; 1e-4, 620 against 491; 1e-3, 2072 against
    303, at errors of the same order (the electric-actuator and simscape-3stage presets
    alike).

    Parameters
    ----------
    model
        The lift's compiled model.
    rtol
        The run's relative tolerance.
    """
    if model.partition is None:
        return None
    return None if model.grid_solver is not None and rtol <= HIGH_ORDER_RTOL else 3


HIGH_ORDER_RTOL = 1e-5
"""Relative tolerances at or below which exact lifts run BDF up to order 5 (where CVODES
detects stability limits itself, see :func:`highest_order`)."""


def timeseries_columns(spec: LiftSpec) -> list[str]:
    """The columns of a lift's ``timeseries.csv``, in order (``time`` first).

    Parameters
    ----------
    spec
        The lift.
    """
    actuator = list(ACTUATOR_COLUMNS) if spec.drive.placement is not None else []
    if spec.drive.type == "hydraulic":
        actuator += HYDRAULIC_COLUMNS
        if spec.drive.cylinder is not None and spec.drive.cylinder.acting == "double":
            actuator.append("rod_pressure")
    return [*SERIES_COLUMNS, *actuator,
            *pin_force_columns(spec.stages, spec.scenario.formulation)]


def _lift_run(prepared: PreparedLift, result: Result,
              columns: Sequence[str] | None = None) -> LiftRun:
    spec = prepared.spec
    motor = prepared.motor_driven
    extra = ["controller_unlimited"] if motor else []
    every = timeseries_columns(spec)
    if columns is not None:
        keep = set(columns) | set(SUMMARY_COLUMNS)
        every = [c for c in every if c in keep]
    wanted = [c for c in every if motor or c not in MOTOR_COLUMNS] + extra
    values = result.select(wanted)
    blank = np.full(len(result.time), np.nan)
    series = {c: np.asarray(values.get(c, blank), float) for c in [*every, *extra]}
    series.pop("controller_unlimited", None)
    tolerances = {"rtol": DENSE_RTOL, "solver_rtol": result.statistics.get("rtol", 1e-6),
                  "solver_atol": result.statistics.get("atol", 1e-8)}
    dense: DenseSolution | None = None
    resolved: dict[str, np.ndarray] | None = None
    summary: dict[str, Any] = {"warnings": []}
    try:
        if len(result.time) >= 2:
            quantities = monitored_quantities(motor, spec.drive.type == "hydraulic",
                                              "rod_pressure" in series)
            floors = dict(FLOORS)
            if columns is None:  # the full run: the pin forces share the drive's refinement
                pins, pin_floors = structural_quantities(spec)
                quantities, floors = {**quantities, **pins}, {**pin_floors, **FLOORS}
            dense = dense_solution(result.model, result.time, result.states,
                                   result.parameters, quantities, floors=floors, **tolerances)
            summary = lift_summary(series, dense, move_context(spec))
            summary["warnings"] += rating_warnings(summary, spec)
            if columns is None:  # the full run: pin forces resolved between output points too
                structure = structural_summary(result, spec, dense=dense, columns=list(series),
                                               **tolerances)
                summary["structure"] = structure.summary
                resolved = _resolved_series(series, structure)
    except SimulationError:
        if result.status == "complete":
            raise
        dense = None  # a partial run may not integrate again up to its failure
    summary["status"] = result.status
    summary["solver"] = dict(result.statistics)
    if dense is not None:
        summary["solver"]["dense_nodes"] = len(dense.time)
    return LiftRun(series, summary, result, dense, resolved)


def _resolved_series(series: Mapping[str, np.ndarray], structure: StructuralLoads
                     ) -> dict[str, np.ndarray]:
    """The output points' ``series`` with the dense solution's other nodes (the times the
    refinement added where the drive or the pin forces change fast, and the pin peaks)
    merged in, in time order: the columns there were evaluated once by
    :func:`structural_summary`. Every output point is kept (the nodes start from every
    few of them only), so a plot of it spans the whole run."""
    time = np.concatenate([series["time"], structure.time])
    time, first = np.unique(time, return_index=True)  # an output point's own row first
    blank = np.full(len(structure.time), np.nan)
    return {c: np.concatenate([values, structure.series.get(c, blank)])[first]
            for c, values in series.items()}


def move_context(spec: LiftSpec) -> MoveContext:
    """The move, the drive's limits and the application of ``spec``, for its summary.

    Parameters
    ----------
    spec
        The lift.
    """
    scenario, controller = spec.scenario, spec.controller
    limit = reference = gain = None
    if spec.drive.type == "motor" and controller is not None:
        limit, reference, gain = controller.voltage_limit, scenario.reference, controller.kp
    return MoveContext(scenario.initial_height, scenario.target_height, limit, reference,
                       gain, spec.application,
                       spec.drive.hose_rupture.at if spec.drive.hose_rupture else None,
                       spec.drive.rupture_valve is not None,
                       spec.drive.pump.relief_pressure if spec.drive.pump is not None
                       and spec.drive.type == "hydraulic" else None)


def write_timeseries(series: Mapping[str, np.ndarray], path: str | Path) -> None:
    """Write the time series as CSV (atomically); NaN (no motor) is written empty.

    Parameters
    ----------
    series
        Column name to values (SI).
    path
        The CSV file.
    """
    columns = list(series)
    table = np.column_stack([np.asarray(series[c], dtype=float) for c in columns])
    # Python floats (tolist) print as repr(float(v)) does, ten times faster than numpy's
    rows = [[repr(v) if finite else "" for v, finite in zip(row, finites, strict=True)]
            for row, finites in zip(table.tolist(), np.isfinite(table).tolist(),
                                    strict=True)]
    with atomic_write(path, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        writer.writerows(rows)
