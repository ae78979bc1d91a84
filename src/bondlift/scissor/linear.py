"""Linear analysis of a lift: operating points, the inputs and outputs of the linear model.

:func:`linearize_lift` linearises a prepared lift (:func:`~bondlift.scissor.simulation.prepare`)
at rest at a platform height (the scenario's initial height by default) or at the state a
run of the scenario reaches at a time, with :func:`~bondlift.numerics.linear.linearize`:
exact Jacobians of the compiled model. The exact formulation gives the minimal state
(the independent states of its coordinate partition: one momentum, the lift angle, the
armature flux and the controller's two states); the parasitic one every body and pin.

Inputs (:func:`lift_inputs`); the lift model has no input vector, so each is a parameter
or an additive perturbation the model already has:

``reference_height`` (m)
    A shift of the controller's reference. Realised by moving the parameters
    ``initial_height`` and ``target_height`` together, which shifts the whole reference
    profile (step, ramp or S-curve) at every time; both enter the rates only through the
    reference (``initial_height`` also sets initial values, which a linearisation does
    not use).
``disturbance_voltage`` (V)
    A voltage in series with the armature (added to the supply's, e.g. a supply sag): an
    additive perturbation of the rate of the armature's flux linkage. The output
    ``motor_voltage`` (the supply's) does not include it.
``payload_force`` (N, downward)
    Extra weight on the platform, realised by the parameter ``platform_mass`` scaled by
    ``1/g``: at rest (zero velocities and accelerations) a change of mass acts only
    through its weight, so this column is exactly that of a vertical force. Away from
    rest (``time=``) it also carries the change of inertia (noted in the result).
``slider_force`` (N, +x; parasitic formulation only)
    A force on the slider: the rate of the slider's momentum. The exact formulation
    recovers that momentum from the constraints, so it has no such input.

Outputs (:func:`lift_outputs`): platform height and velocity, slider position, motor
current, torque, speed and voltage (motor drive) and every pin force.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike

from bondlift.errors import ModelError, SimulationError
from bondlift.library.electrical import ARMATURE_FLUX
from bondlift.library.planar import SLIDER_MOMENTUM
from bondlift.numerics.linear import LinearInput, LinearSystem, linearize
from bondlift.numerics.partition import CONDITION_LIMIT
from bondlift.numerics.simulate import simulate
from bondlift.scissor.simulation import SINGULAR_MARGIN, highest_order, starting_state

REFERENCE_PARAMETERS = ("initial_height", "target_height")
MOTION_OUTPUTS = ("platform_height", "platform_velocity", "slider_position")
MOTOR_OUTPUTS = ("motor_current", "motor_torque", "motor_speed", "motor_voltage",
                 "reference_height")
STEP_AMPLITUDE = 1e-3  # m: the small reference step of the linear/nonlinear comparison
REFERENCE_OFFSET = 1e-6  # m: the settled move the reference column at rest is taken after
SETTLED_AFTER = 1.0  # s after the reference's start: a 1 um move has ended by then
STEP_RTOL, STEP_ATOL = 1e-9, 1e-12  # the nonlinear runs of that comparison


def lift_inputs(prepared, moving: bool = False) -> tuple[LinearInput, ...]:
    """The inputs of the linear lift model (see the module notes).

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    moving
        The operating point is not at rest (the payload input then also changes inertia).
    """
    model = prepared.model
    gravity = float(model.parameter_vector(_parameters(prepared))[
        model.parameter_names.index("gravity")])
    inputs = []
    if all(name in model.parameter_names for name in REFERENCE_PARAMETERS):
        inputs.append(LinearInput(
            "reference_height", parameter=REFERENCE_PARAMETERS, unit="m",
            description="shift of the controller's reference profile (initial_height and "
                        "target_height together)"))
    armature = _armature_state(model)
    if armature is not None:
        inputs.append(LinearInput(
            "disturbance_voltage", state=armature, unit="V",
            description="voltage in series with the armature: added to the rate of "
                        f"{armature}"))
    inputs.append(LinearInput(
        "payload_force", parameter="platform_mass", scale=1.0 / gravity, unit="N",
        description="downward force on the platform, as platform_mass/g (exact at rest"
                    + ("; here also a change of inertia, the point is not at rest)"
                       if moving else ")")))
    if f"slider.{SLIDER_MOMENTUM}" in model.state_names:
        inputs.append(LinearInput(
            "slider_force", state=f"slider.{SLIDER_MOMENTUM}", unit="N",
            description="force on the slider (+x away from the fixed pin)"))
    return tuple(inputs)


def lift_outputs(prepared) -> tuple[str, ...]:
    """Outputs of the linear lift model: motion, motor and pin forces, as present.

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    """
    names = prepared.model.output_names
    wanted = [*MOTION_OUTPUTS, *MOTOR_OUTPUTS]
    return tuple([n for n in wanted if n in names]
                 + [n for n in names if n.startswith("pin_force_")])


def rest_state(prepared, height: float | None = None) -> tuple[np.ndarray, dict[str, float]]:
    """The static equilibrium at ``height`` (m; default the scenario's initial height).

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    height
        Platform height (m).

    Returns
    -------
    state, parameters
        The state vector (pin gaps deflected, armature at its holding current, PID
        integral at the holding voltage) and the parameter overrides it holds for (the
        reference at ``height``).

    Raises
    ------
    ModelError
        A height outside the mechanism's reach (within 2 deg of flat or vertical), or
        no equilibrium found there.
    """
    model = prepared.model
    parameters = _parameters(prepared)
    if height is None:  # at rest where the scenario starts, the reference held there
        vector = model.parameter_vector(parameters)
        height = float(vector[model.parameter_names.index("initial_height")])
    _check_height(prepared, float(height))
    parameters.update({name: float(height) for name in REFERENCE_PARAMETERS
                       if name in model.parameter_names})
    condition = model.partition_condition(parameters)
    if not condition < CONDITION_LIMIT:
        raise ModelError(f"the exact formulation's coordinate partition is ill-conditioned "
                         f"there (condition number {condition:.3g}); prepare the lift with "
                         "its initial height nearer this one", f"height {height!r} m")
    # as the scenario's start (the same equilibrium)
    return starting_state(model, parameters), parameters


def state_at(prepared, time: float) -> np.ndarray:
    """The state the scenario's run reaches at ``time`` (s), from its start at rest.

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    time
        Time of the run (s), at most the scenario's duration.

    Raises
    ------
    ModelError
        ``time`` not positive or beyond the scenario's duration.
    SimulationError
        The run fails before ``time``.
    """
    scenario = prepared.spec.scenario
    if not 0 < time <= scenario.duration:
        raise ModelError(f"must be in (0, {scenario.duration:g}] s, the scenario's duration",
                         f"time {time!r}")
    step = min(float(scenario.output_step), time)
    result = simulate(prepared.model, time, step, parameters=_parameters(prepared) or None,
                      initial=prepared.initial_state, rtol=1e-9, atol=1e-11,
                      max_order=highest_order(prepared.model, 1e-9))
    if result.status != "complete" or not math.isclose(result.time[-1], time, rel_tol=1e-9):
        raise SimulationError(f"the run stopped at t = {result.time[-1]:.4g} s "
                              f"({result.status})", f"time {time!r}")
    return np.asarray(result.states[-1], float)


def linearize_lift(prepared, *, height: float | None = None, time: float | None = None,
                   outputs: Sequence[str] | None = None) -> LinearSystem:
    """Linearise the lift at rest at ``height``, or at the state of its run at ``time``.

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    height
        Platform height (m) of the static equilibrium; default the scenario's initial one.
    time
        Instead of ``height``: run the scenario up to ``time`` (s) and linearise there
        (the Jacobians of the moving lift, not an equilibrium).
    outputs
        Output names; default :func:`lift_outputs`.

    Returns
    -------
    LinearSystem
        Inputs :func:`lift_inputs`; the operating point records the platform height
        (``platform_height``, m) and link angle (``link_angle_deg``).
    """
    if height is not None and time is not None:
        raise ModelError("give a height or a time, not both", "linearize")
    model = prepared.model
    outputs = tuple(lift_outputs(prepared) if outputs is None else outputs)
    notes = []
    if time is None:
        state, parameters = rest_state(prepared, height)
        at = 0.0
        where = f"static equilibrium at {_height_of(prepared, state, parameters):.6g} m"
    else:
        state, parameters, at = state_at(prepared, float(time)), _parameters(prepared), time
        where = f"state of the scenario's run at t = {time:g} s"
        notes.append("not an equilibrium: the Jacobians of the moving lift at that instant")
    inputs = lift_inputs(prepared, moving=time is not None)
    extra = {"platform_height": _height_of(prepared, state, parameters, at)}
    if "lift_angle" in model.output_names or "link_angle" in model.output_names:
        name = "link_angle" if "link_angle" in model.output_names else "lift_angle"
        angle = linearize(model, state, parameters=parameters, time=at, outputs=(name,))
        extra["link_angle_deg"] = math.degrees(angle.operating_point.outputs[name])
    if f"slider.{SLIDER_MOMENTUM}" not in model.state_names:
        notes.append("the slider's momentum is recovered from the constraints (exact "
                     "formulation): no slider_force input")
    if time is not None or not inputs or inputs[0].name != "reference_height":
        return linearize(model, state, parameters=parameters, time=at, inputs=inputs,
                         outputs=outputs, description=where, extra=extra, notes=notes)
    system = linearize(model, state, parameters=parameters, time=at, inputs=inputs[1:],
                       outputs=outputs, description=where, extra=extra, notes=notes)
    reference = _settled_reference_column(prepared, state, parameters, inputs[0], outputs)
    return replace(system, inputs=(inputs[0].name, *system.inputs),
                   B=np.column_stack([reference.B, system.B]),
                   D=np.column_stack([reference.D, system.D]),
                   input_details=(inputs[0], *system.input_details))


def linearize_heights(prepared, heights: ArrayLike,
                      outputs: Sequence[str] | None = None) -> list[LinearSystem]:
    """:func:`linearize_lift` at rest at each of ``heights`` (m).

    Parameters
    ----------
    prepared
        A :class:`~bondlift.scissor.simulation.PreparedLift`.
    heights
        Platform heights (m).
    outputs
        Output names; default :func:`lift_outputs`.
    """
    return [linearize_lift(prepared, height=float(h), outputs=outputs)
            for h in np.atleast_1d(np.asarray(heights, float))]


@dataclass(frozen=True)
class StepComparison:
    """The linear model's response to a small step beside the nonlinear model's.

    Attributes
    ----------
    input, output
        Names of the stepped input and of the compared output.
    amplitude
        Step size (input units).
    time
        Times (s) from the operating point's time.
    linear, nonlinear
        Deviation of ``output`` from its unstepped course (output units): the linear
        model's, and the nonlinear model's (the stepped run minus the unstepped run).
    """

    input: str
    output: str
    amplitude: float
    time: np.ndarray
    linear: np.ndarray
    nonlinear: np.ndarray

    @property
    def largest_difference(self) -> float:
        """max |linear - nonlinear|, relative to the step amplitude."""
        return float(np.max(np.abs(self.linear - self.nonlinear)) / abs(self.amplitude))


def step_comparison(prepared, system: LinearSystem, *, amplitude: float = STEP_AMPLITUDE,
                    duration: float | None = None, points: int = 501,
                    output: str = "platform_height") -> StepComparison:
    """A small ``reference_height`` step: the linear response beside the nonlinear one.

    The nonlinear model runs twice from the operating point's state, with the reference
    shifted by ``amplitude`` and without, at tight tolerances (rtol 1e-9); the
    difference is its response.

    Parameters
    ----------
    prepared
        The :class:`~bondlift.scissor.simulation.PreparedLift` ``system`` was made from.
    system
        Its linearisation (:func:`linearize_lift`).
    amplitude
        Step of the reference (m), default 1 mm.
    duration
        Length of the comparison (s); default five times the slowest time constant of
        ``system``, at most the scenario's duration.
    points
        Number of comparison times.
    output
        The compared output (default the platform height, m).

    Raises
    ------
    ModelError
        ``system`` has no ``reference_height`` input (a force-driven lift).
    """
    if "reference_height" not in system.inputs:
        raise ModelError("this lift has no controller reference to step (a force drive)",
                         "step comparison")
    point = system.operating_point
    if duration is None:
        duration = _settling_time(system, prepared.spec.scenario.duration)
    start = point.time
    times = start + np.linspace(0.0, duration, points)
    state = np.array([point.state[name] for name in system.states])
    base = {**_parameters(prepared), **point.parameters}
    shifted = dict(base)
    vector = prepared.model.parameter_vector(base)
    for name in REFERENCE_PARAMETERS:
        shifted[name] = float(vector[prepared.model.parameter_names.index(name)]) + amplitude
    runs = []
    for values in (shifted, base):
        result = simulate(prepared.model, float(times[-1]), t_eval=times.tolist(),
                          parameters=values,
                          initial=state, rtol=STEP_RTOL, atol=STEP_ATOL,
                          max_order=highest_order(prepared.model, STEP_RTOL))
        if result.status != "complete":
            raise SimulationError(f"the step run stopped at t = {result.time[-1]:.4g} s",
                                  "step comparison")
        runs.append(np.asarray(result[output], float))
    linear = system.step_response("reference_height", times - start, amplitude)
    return StepComparison("reference_height", output, amplitude, times - start,
                          linear[system.output_index(output)], runs[0] - runs[1])


# ---------------------------------------------------------------------------- helpers
def _settled_reference_column(prepared, state: np.ndarray, parameters: Mapping[str, float],
                              reference: LinearInput, outputs: Sequence[str]) -> LinearSystem:
    """The reference input's column at rest, taken after a settled tiny move.

    At rest the profile's two ends coincide, where an S-curve's dependence on them is
    singular (its duration grows as the square root of the distance). After a move of
    :data:`REFERENCE_OFFSET` has ended the profile sits at its target, whatever its
    shape, so moving both ends shifts the reference one for one; the rates depend on the
    reference through the (unsaturated, linear) controller only, so the column is the
    same as for a zero-length move.
    """
    model = prepared.model
    vector = model.parameter_vector(parameters)
    shifted = dict(parameters)
    shifted["target_height"] = float(vector[model.parameter_names.index("target_height")]) \
        + REFERENCE_OFFSET
    start = float(vector[model.parameter_names.index("reference.t0")]) \
        if "reference.t0" in model.parameter_names else 0.0
    return linearize(model, state, parameters=shifted, time=start + SETTLED_AFTER,
                     inputs=(reference,), outputs=outputs)


def _parameters(prepared) -> dict[str, float]:
    """The prepared lift's parameter overrides, with those that hold it (force drive)."""
    return {**getattr(prepared, "hold_parameters", {}), **dict(prepared.parameters)}


def _armature_state(model) -> str | None:
    for name in model.state_names:
        if name == f"motor.{ARMATURE_FLUX}":
            return name
    return None


def _check_height(prepared, height: float) -> None:
    model = prepared.model
    vector = model.parameter_vector(_parameters(prepared))
    reach = prepared.spec.stages * float(vector[model.parameter_names.index("length")])
    low, high = (reach * math.sin(math.radians(a))
                 for a in (SINGULAR_MARGIN, 90 - SINGULAR_MARGIN))
    if not low < height < high:
        raise ModelError(f"outside the lift's working range ({low:.4g} m to {high:.4g} m, "
                         f"{SINGULAR_MARGIN:g} deg from flat and from vertical)",
                         f"height {height!r} m")


def _height_of(prepared, state: np.ndarray, parameters: Mapping[str, float],
               at: float = 0.0) -> float:
    system = linearize(prepared.model, state, parameters=parameters, time=at,
                       outputs=("platform_height",))
    return system.operating_point.outputs["platform_height"]


def _settling_time(system: LinearSystem, longest: float) -> float:
    decay = -system.eigenvalues.real
    slowest = float(decay[decay > 0].min()) if np.any(decay > 0) else 1.0
    return float(min(max(5.0 / slowest, 1.0), longest))
