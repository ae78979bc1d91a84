"""What a worker does with one design: the lift's run on a model compiled once.

Each worker (a process of the local pool, a Dask worker process or thread) keeps the
compiled lifts it has made, one per :func:`~bondlift.scissor.simulation.lift_structure`;
a design only sets the parameters (:meth:`PreparedLift.for_design`) and runs with the
same code as ``bondlift simulate``, so its numbers are those of a single run.
"""

from __future__ import annotations

import threading
import time
import traceback
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from bondlift.errors import BondliftError, ModelError
from bondlift.numerics import native
from bondlift.scissor.drives import motor_drive_of
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.hydraulic_drive import worst_static_point
from bondlift.scissor.simulation import (
    LiftRun,
    PreparedLift,
    design_of,
    lift_structure,
    prepare_stored,
    run,
    store_prepared,
)
from bondlift.scissor.spec import LiftSpec, with_overrides

SIZE_METRICS = ("peak_motor_torque", "rms_motor_torque", "peak_motor_current", "peak_power",
                "time_to_target", "peak_platform_speed")
"""The columns of ``bondlift size`` (SI): N m, N m, A, W, s, m/s."""

SUMMARY_METRICS = ("peak_motor_torque", "rms_motor_torque", "peak_motor_current",
                   "peak_electrical_power", "peak_platform_speed", "overshoot",
                   "settling_time_2pct", "final_error", "energy_drawn")
EXTRA_METRICS = ("peak_power", "time_to_target", "peak_motor_voltage", "itae",
                 "static_holding_torque")
HYDRAULIC_METRICS = ("peak_cylinder_pressure", "peak_cylinder_force", "peak_pump_power",
                     "peak_descent_speed", "height_at_peak_cylinder_pressure")
"""A hydraulic drive's metrics (SI: Pa, N, W, m/s, m)."""
STATIC_HYDRAULIC_METRICS = ("peak_static_pressure", "peak_static_force",
                            "height_of_peak_static_pressure")
"""The holding pressure's worst point over the move (Pa, N, m; virtual work)."""
HYDRAULIC_SIZE_METRICS = ("peak_cylinder_pressure", "peak_cylinder_force",
                          "height_at_peak_cylinder_pressure", *STATIC_HYDRAULIC_METRICS,
                          "peak_pump_power", "peak_platform_speed", "time_to_target")
"""The columns of ``bondlift size`` for a hydraulic drive (SI): Pa, N, m, Pa, N, m, W,
m/s, s."""
ALL_METRICS = SUMMARY_METRICS + EXTRA_METRICS + HYDRAULIC_METRICS + STATIC_HYDRAULIC_METRICS
"""Every metric a design's row holds (see :func:`design_metrics`)."""

_WORKER = threading.local()  # per thread: a Dask worker may run several threads


def prepared_for(spec: LiftSpec) -> PreparedLift:
    """This worker's compiled lift for ``spec``'s structure, set up for ``spec``.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    PreparedLift
    """
    cache = getattr(_WORKER, "prepared", None)
    if cache is None:
        cache = _WORKER.prepared = {}
    structure = lift_structure(spec)
    if structure not in cache:
        # once per worker: loaded from the model store, or derived and compiled (to
        # native code where a compiler is found) and stored after its first run
        cache[structure] = prepare_stored(spec, jit=native.wanted(True))
        return cache[structure]
    return cache[structure].for_design(spec)


def compiled_structures() -> int:
    """How many lifts this worker has compiled (for tests and throughput checks)."""
    return len(getattr(_WORKER, "prepared", {}))


def warm(base: LiftSpec) -> int:
    """Compile ``base``'s lift in this worker ahead of the designs.

    Parameters
    ----------
    base
        The study's lift.

    Returns
    -------
    int
        How many lifts this worker has compiled.
    """
    prepared_for(base)
    return compiled_structures()


def static_holding_torque(spec: LiftSpec) -> float | None:
    """The larger motor torque (N m) that holds the lift still at the move's two ends.

    The closed form: :func:`~bondlift.scissor.geometry.static_slider_force` turned into
    motor torque by :meth:`~bondlift.scissor.drives.MotorDrive.holding_torque`; a lower
    bound of the peak torque of any move that starts and ends at rest there.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    float or None
        None for a force drive.
    """
    if spec.drive.type != "motor" or spec.drive.placement is not None:
        return None  # the closed form is the slider drive's
    design, drive = design_of(spec), motor_drive_of(spec)
    torques = []
    for height in (spec.scenario.initial_height, spec.scenario.target_height):
        theta = angle_at_height(height, design.stages, design.length)
        force = static_slider_force(theta, design.stages, design.platform_weight,
                                    design.links_weight)
        torques.append(abs(drive.holding_torque(float(force))))
    return max(torques)


def design_metrics(spec: LiftSpec, lift_run: LiftRun) -> dict[str, Any]:
    """The metrics of one run (SI): the run's summary and :data:`EXTRA_METRICS`.

    ``peak_power`` is the peak electrical power (W); ``time_to_target`` the time (s)
    after which the platform stays within 2 % of the move from the target (``None`` if
    it does not get there); ``itae`` the integral of time times absolute height error
    (m s^2).

    Parameters
    ----------
    spec
        The lift.
    lift_run
        Its run.
    """
    summary = lift_run.summary
    metrics = {name: summary.get(name) for name in SUMMARY_METRICS}
    metrics.update(
        peak_power=summary.get("peak_electrical_power"),
        time_to_target=summary.get("settling_time_2pct"),
        peak_motor_voltage=summary.get("peak_motor_voltage"),
        itae=summary.get("itae"),
        static_holding_torque=static_holding_torque(spec),
        **{name: summary.get(name) for name in HYDRAULIC_METRICS})
    if spec.drive.type == "hydraulic":  # the worst point of the holding pressure
        metrics.update(worst_static_point(spec))
    return metrics


def inverse_metrics(spec: LiftSpec) -> dict[str, Any]:
    """Sizing metrics by inverse dynamics along the scenario's ramp or S-curve profile.

    The current is the torque over the torque constant and the electrical power
    ``(R i + K w) i`` (the inductance's share is neglected); ``time_to_target`` is the
    profile's own duration. Each design is derived and compiled on its own.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    dict
    """
    from bondlift.scissor.inverse import inverse_dynamics

    scenario = spec.scenario
    if scenario.reference == "step" or scenario.max_speed is None:
        raise ModelError("inverse-dynamics sizing follows a ramp or S-curve profile: give "
                         "--profile ramp|scurve and --max-speed", "--inverse")
    acceleration = scenario.max_acceleration if scenario.reference == "scurve" else None
    drive = inverse_dynamics(spec, scenario.max_speed, acceleration)
    motor = spec.drive.motor
    if motor is None or drive.motor_torque is None or drive.motor_speed is None:
        raise ModelError("inverse-dynamics sizing needs a motor drive", "scissor_lift.drive")
    current = drive.motor_torque / motor.torque_constant
    power = (motor.resistance * current + motor.torque_constant * drive.motor_speed) * current
    move = abs(scenario.target_height - scenario.initial_height)
    away = np.nonzero(np.abs(drive.platform_height - scenario.target_height) > 1e-6 * move)[0]
    speed = np.gradient(drive.platform_height, drive.time)
    return {"peak_motor_torque": drive.peak_motor_torque,
            "rms_motor_torque": drive.rms_motor_torque,
            "peak_motor_current": float(np.abs(current).max()),
            "peak_power": float(np.abs(power).max()),
            "time_to_target": float(drive.time[min(away[-1] + 1, len(drive.time) - 1)])
            if len(away) else 0.0,
            "peak_platform_speed": float(np.abs(speed).max()),
            "static_holding_torque": static_holding_torque(spec)}


def judge(spec: LiftSpec, metrics: Mapping[str, Any], task: Mapping[str, Any]) -> str:
    """``"ok"``, or ``"inadequate: ..."`` naming each limit the design's motor misses.

    Limits from ``task``: ``rated_torque`` (N m, against the RMS torque), ``max_torque``
    (N m, peak), ``max_current`` (A, peak), ``max_power`` (W, peak), ``max_overshoot``
    (%); for sizing the platform must also reach the target within the scenario.

    Parameters
    ----------
    spec
        The lift.
    metrics
        Its metrics (SI).
    task
        The limits.

    Returns
    -------
    str
    """
    reasons = []
    if task.get("kind") == "size" and metrics.get("time_to_target") is None:
        reasons.append(f"the platform does not settle at {spec.scenario.target_height:g} m "
                       f"within {spec.scenario.duration:g} s")
    checks = (("max_pressure", "peak_cylinder_pressure", "peak pressure", "Pa"),
              ("rated_torque", "rms_motor_torque", "RMS torque", "N*m"),
              ("max_torque", "peak_motor_torque", "peak torque", "N*m"),
              ("max_current", "peak_motor_current", "peak current", "A"),
              ("max_power", "peak_power", "peak power", "W"),
              ("max_overshoot", "overshoot", "overshoot", "%"))
    for limit, metric, label, unit in checks:
        bound, value = task.get(limit), metrics.get(metric)
        if bound is not None and value is not None and value > bound:
            reasons.append(f"{label} {value:.4g} {unit} above {bound:g} {unit}")
    return "inadequate: " + "; ".join(reasons) if reasons else "ok"


def evaluate(base: LiftSpec, design: Mapping[str, float], task: Mapping[str, Any]) -> dict:
    """Run one design of a study; never raises for the design's own failures.

    Parameters
    ----------
    base
        The study's lift.
    design
        Overrides of :func:`~bondlift.scissor.spec.with_overrides`.
    task
        What is asked: ``kind`` (``"size"``, ``"sweep"`` or ``"tune"``) and the limits of
        :func:`judge`.

    Returns
    -------
    dict
        ``design``, ``metrics`` (:data:`ALL_METRICS`, ``None`` where not applicable),
        ``status`` (``"ok"``, ``"inadequate: ..."`` or ``"failed: REASON"``: an invalid
        design such as an unreachable target, a solver failure, a singular
        configuration, no static equilibrium), ``warnings`` and ``seconds`` (wall time).
    """
    started = time.perf_counter()
    row: dict[str, Any] = {"design": dict(design), "metrics": dict.fromkeys(ALL_METRICS),
                           "warnings": []}
    try:
        spec = with_overrides(base, design)
        if task.get("inverse"):
            row["metrics"].update(inverse_metrics(spec))
        else:
            prepared = prepared_for(spec)
            lift_run = run(prepared, columns=("reference_height",))
            store_prepared(prepared)  # (this worker's compile, after its first run)
            row["metrics"] = design_metrics(spec, lift_run)
            row["warnings"] = list(lift_run.summary.get("warnings", []))
        row["status"] = judge(spec, row["metrics"], task)
    except BondliftError as exc:
        row["status"] = f"failed: {exc}"
    except Exception as exc:  # a bug must not end the study; keep what it says
        last = traceback.format_exception_only(type(exc), exc)[-1].strip()
        row["status"] = f"failed: internal error: {last}"
    row["seconds"] = time.perf_counter() - started
    return row


def evaluate_many(base: LiftSpec, designs: Sequence[tuple[str, Mapping[str, float]]],
                  task: Mapping[str, Any]) -> list[tuple[str, dict]]:
    """:func:`evaluate` for a batch of ``(key, design)`` pairs: one round trip to a worker.

    Parameters
    ----------
    base
        The study's lift.
    designs
        ``(key, overrides)`` pairs.
    task
        What is run.

    Returns
    -------
    list of tuple
    """
    return [(key, evaluate(base, design, task)) for key, design in designs]
