"""PID gains by optimisation: minimise ITAE subject to overshoot, voltage, torque limits.

The paper found its gains by guess-and-check and invites "any other tuning technique".
:func:`tune` searches the controller's gains (``kp`` and, where the preset's controller
has them, ``ti`` and ``td``) in two steps on the one compiled lift:

1. a Latin hypercube sample of the gains within ``[g / span, g * span]`` of the
   preset's, run as a study on the executor (in parallel, recorded in the store);
2. Nelder-Mead (``scipy.optimize``) on the logarithms of the gains, within the same
   box, from the best of the preset and the samples, each step one run (looked up in
   the store first, so a rerun resumes).

The objective is ``ITAE (1 + 100 sum max(0, value/limit - 1))`` over the limits given;
a failed run scores infinity. The structure of the controller (its actions, limiter
and anti-windup) is kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bondlift.errors import ModelError
from bondlift.scissor.spec import LiftSpec
from bondlift.scissor.studies.designs import Axis, design_key, sample_designs
from bondlift.scissor.studies.evaluate import evaluate
from bondlift.scissor.studies.store import MemoryStore, ResultStore
from bondlift.scissor.studies.study import Study, run_study

PENALTY = 100.0
LIMITS = {"max_overshoot": "overshoot", "max_torque": "peak_motor_torque",
          "max_current": "peak_motor_current", "max_voltage": "peak_motor_voltage"}
"""Limit name to the metric it bounds (overshoot in %, N m, A, V)."""


def tunable_gains(spec: LiftSpec) -> dict[str, float]:
    """The controller's gains as lift-file keys.

    Parameters
    ----------
    spec
        A motor-driven lift.

    Returns
    -------
    dict
        ``controller.kp`` (V/m) and, where present, ``controller.ti`` (s) and
        ``controller.td`` (s).
    """
    if spec.drive.type != "motor" or spec.controller is None:
        raise ModelError("tuning needs a motor drive with a controller", "scissor_lift.drive")
    controller = spec.controller
    if controller.type == "scheduled_pid":
        raise ModelError("a scheduled_pid's gains are its schedule, which the optimiser does "
                         "not vary; use 'bondlift tune --method poles --schedule'",
                         "scissor_lift.controller.type")
    gains = {"controller.kp": controller.kp}
    if controller.ti is not None and math.isfinite(controller.ti):
        gains["controller.ti"] = controller.ti
    if controller.td > 0:
        gains["controller.td"] = controller.td
    return gains


def objective(row: Mapping[str, Any], limits: Mapping[str, float | None]) -> float:
    """ITAE with penalties for the limits a run exceeds; ``inf`` for a failed run.

    Parameters
    ----------
    row
        A design's row (metrics and status).
    limits
        The limits (SI).

    Returns
    -------
    float
    """
    metrics = row.get("metrics") or {}
    value = metrics.get("itae")
    if str(row.get("status", "")).startswith("failed") or value is None:
        return math.inf
    excess = 0.0
    for limit, metric in LIMITS.items():
        bound, measured = limits.get(limit), metrics.get(metric)
        if bound is not None and measured is not None:
            excess += max(0.0, measured / bound - 1.0) if bound > 0 else max(0.0, measured)
    return float(value) * (1.0 + PENALTY * excess)


@dataclass
class TuningOutcome:
    """The preset's and the tuned gains with their runs' rows and objective values."""

    preset_gains: dict[str, float]
    preset_row: dict
    preset_objective: float
    tuned_gains: dict[str, float]
    tuned_row: dict
    tuned_objective: float
    limits: dict[str, float | None]
    history: list[tuple[dict[str, float], float]] = field(default_factory=list)

    @property
    def improvement(self) -> float:
        """Relative decrease of the objective (0.25 = 25 % lower than the preset's)."""
        if not math.isfinite(self.preset_objective):
            return 1.0 if math.isfinite(self.tuned_objective) else 0.0
        return 1.0 - self.tuned_objective / self.preset_objective


def tune(spec: LiftSpec, executor, limits: Mapping[str, float | None] | None = None,
         samples: int = 8, iterations: int = 60, span: float = 4.0, seed: int = 0,
         folder: str | Path | None = None,
         progress: Callable[[int, int], None] | None = None) -> TuningOutcome:
    """Tune the PID gains of ``spec``'s controller on its scenario.

    Parameters
    ----------
    spec
        A motor-driven lift; its scenario is the move tuned for.
    executor
        Runs the sampled gains (local pool or Dask cluster).
    limits
        ``max_overshoot`` (%), ``max_torque`` (N m), ``max_current`` (A),
        ``max_voltage`` (V); ``None`` entries are not limited.
    samples
        Latin hypercube samples of the gains before the local search (0 for none).
    iterations
        Nelder-Mead run budget.
    span
        Samples lie within ``[g / span, g * span]`` of the preset's gains ``g``.
    seed
        Seed of the sample (the same seed gives the same study, so it resumes).
    folder
        The result store's folder (``None``: in memory).
    progress
        Called with (runs done, runs planned).

    Returns
    -------
    TuningOutcome
    """
    from scipy.optimize import minimize

    limits = dict(limits or {})
    preset = tunable_gains(spec)
    names = list(preset)
    task = {"kind": "tune", **{k: v for k, v in limits.items() if v is not None}}
    if not span > 1:
        raise ModelError(f"must exceed 1, got {span:g}", "--span")
    axes = [Axis(n, low=math.log(g / span), high=math.log(g * span)) for n, g in preset.items()]
    sampled = [] if samples <= 0 else [{n: float(math.exp(v)) for n, v in d.items()}
                                       for d in sample_designs(axes, samples, seed)]
    planned = 1 + len(sampled) + iterations
    count = [0]

    def tick(done: int, total: int) -> None:
        count[0] = done
        if progress is not None:
            progress(done, planned)

    outcome = run_study(Study(spec, [dict(preset), *sampled], task, ()), folder, executor,
                        tick)
    history = [(design, objective(row, limits))
               for design, row in zip(outcome.study.designs, outcome.rows, strict=True)]
    store = ResultStore(folder) if folder is not None else MemoryStore()
    try:
        def score(log_gains: np.ndarray) -> float:
            design = {n: float(math.exp(v)) for n, v in zip(names, log_gains, strict=True)}
            key = design_key(spec, design, task)
            row = store.rows.get(key)
            if row is None:
                row = evaluate(spec, design, task)
                store.add(key, {"design": design, **row})
                row = store.rows[key]
            value = objective(row, limits)
            history.append((design, value))
            count[0] += 1
            if progress is not None:
                progress(min(count[0], planned), planned)
            return value if math.isfinite(value) else 1e300

        start, best = min(history, key=lambda item: item[1])
        if iterations > 0 and math.isfinite(best):
            x0 = np.log([start[n] for n in names])
            box = [(a.low, a.high) for a in axes if a.low is not None and a.high is not None]
            minimize(score, np.clip(x0, [b[0] for b in box], [b[1] for b in box]),
                     method="Nelder-Mead", bounds=box,
                     options={"maxfev": iterations, "xatol": 1e-3, "fatol": 1e-6 * best,
                              "initial_simplex": _simplex(x0)})
        tuned, tuned_value = min(history, key=lambda item: item[1])
        preset_row = store.rows.get(design_key(spec, preset, task)) or outcome.rows[0]
        tuned_row = store.rows.get(design_key(spec, tuned, task)) or outcome.rows[0]
    finally:
        store.close()
    if progress is not None:
        progress(planned, planned)
    return TuningOutcome(dict(preset), preset_row, objective(preset_row, limits), dict(tuned),
                         tuned_row, tuned_value, limits, history)


def _simplex(x0: np.ndarray, step: float = math.log(1.5)) -> np.ndarray:
    """A start simplex that moves each log-gain by ``step`` (gains times 1.5)."""
    return np.vstack([x0, *(x0 + step * np.eye(len(x0))[i] for i in range(len(x0)))])


# ------------------------------------------------------------------ model-based tuning
@dataclass
class PoleTuning:
    """Gains from pole placement on the linearisation, verified on the nonlinear lift.

    Attributes
    ----------
    tuned
        The lift with the designed controller.
    targets
        The placed poles (1/s).
    design_poles
        Every pole of the linear design at the initial height (1/s).
    lift_poles
        The poles of the tuned nonlinear lift linearised at its initial height (1/s):
        equal to ``design_poles`` up to round-off.
    gains
        The designed lift-file keys (``controller.kp``, ...).
    margins
        A PID design's loop margins at the initial height, before and after
        (``{"preset": LoopMargins, "tuned": LoopMargins}``); empty for a state feedback.
    """

    tuned: LiftSpec
    targets: np.ndarray
    design_poles: np.ndarray
    lift_poles: np.ndarray
    gains: dict[str, Any]
    margins: dict[str, Any] = field(default_factory=dict)

    @property
    def placement_error(self) -> float:
        """Largest distance of a placed pole to the nonlinear lift's nearest, relative."""
        return float(max(min(abs(p - t) for p in self.lift_poles) / abs(t)
                         for t in self.targets))


def dominant_pair(settling_time: float, damping: float) -> np.ndarray:
    """The poles (1/s) of a second-order response settling within 2% in ``settling_time``.

    ``omega_n = 4 / (zeta T_s)``, poles ``-zeta omega_n +- j omega_n sqrt(1 - zeta^2)``.

    Parameters
    ----------
    settling_time
        T_s (s), positive.
    damping
        zeta (-), in (0, 1].
    """
    if not settling_time > 0 or not math.isfinite(settling_time):
        raise ModelError(f"must be positive, got {settling_time!r}", "--settling-time")
    if not 0 < damping <= 1:
        raise ModelError(f"must be in (0, 1], got {damping!r}", "--damping")
    omega = 4.0 / (damping * settling_time)
    imag = omega * math.sqrt(max(1.0 - damping**2, 0.0))
    return np.array([complex(-damping * omega, imag), complex(-damping * omega, -imag)])


def tune_poles(spec: LiftSpec, settling_time: float, damping: float = 0.9, *,
               schedule: bool = False, controller: str = "pid",
               jit: bool | None = None) -> PoleTuning:
    """Gains that place the closed loop's dominant pair, from the linearisation.

    At the scenario's initial height, kp and ti (td kept) put the pair of
    :func:`dominant_pair` on the PID's linear closed loop
    (:func:`bondlift.scissor.controllers.place_pid`). With ``schedule``, the third
    dominant pole of that design is kept too, and gains at
    :func:`~bondlift.scissor.controllers.schedule_heights` hold all three over the stroke
    (a ``scheduled_pid``). With ``controller="state_feedback"`` every pole is placed
    instead: the pair and the open loop's two fast (electromechanical) poles, left where
    they are (:func:`bondlift.scissor.controllers.design_state_feedback`; with
    back-calculation anti-windup the PID's tracking time ``sqrt(ti td)``). The tuned lift
    is then linearised as compiled (the check that the nonlinear model has the placed
    poles); its step response is for the caller to run.

    Parameters
    ----------
    spec
        A motor-driven lift whose PID has an integral action.
    settling_time
        Wanted 2% settling time (s) of the dominant pair (linear, without saturation).
    damping
        Wanted damping ratio of the pair.
    schedule
        Schedule the gains over the platform height (a PID only).
    controller
        ``"pid"`` or ``"state_feedback"``.
    jit
        Native code for the design's compiles.

    Returns
    -------
    PoleTuning
    """
    from bondlift.scissor import controllers as design
    from bondlift.scissor.linear import linearize_lift
    from bondlift.scissor.simulation import prepare_stored
    from bondlift.scissor.spec import with_overrides

    start = design.pid_gains_of(_motor_spec(spec))
    if not math.isfinite(start.ti):
        raise ModelError("pole placement tunes kp and ti: the controller needs an integral "
                         "time (ti)", "scissor_lift.controller.ti")
    if controller not in ("pid", "state_feedback"):
        raise ModelError(f"must be 'pid' or 'state_feedback', got {controller!r}",
                         "--controller")
    if schedule and controller != "pid":
        raise ModelError("a schedule is of PID gains; leave out --schedule or use --controller "
                         "pid", "--schedule")
    open_lift = design.open_loop(spec, jit=jit)
    plant = design.plant_at(open_lift, spec.scenario.initial_height)
    pair = dominant_pair(settling_time, damping)
    if controller == "state_feedback":
        fast = design.closed_loop_poles(plant.A)[-2:]
        feedback = design.design_state_feedback(plant, [*pair, *fast])
        overrides: dict[str, Any] = dict(feedback.overrides())
        if spec.controller is not None and spec.controller.anti_windup == "back_calculation" \
                and start.td > 0:
            overrides["controller.tracking_time"] = math.sqrt(start.ti * start.td)
        tuned = with_overrides(spec, overrides)
        system = linearize_lift(prepare_stored(tuned, jit=jit), outputs=("platform_height",))
        return PoleTuning(tuned, np.array([*pair, *fast]), feedback.poles,
                          design.closed_loop_poles(np.asarray(system.A, float)), overrides)
    placed = design.place_pid(plant, list(pair), start, fixed_td=True)
    poles = design.closed_loop_poles(design.pid_closed_loop(plant, placed))
    gains: dict[str, Any] = {"controller.kp": placed.kp, "controller.ti": placed.ti}
    targets = pair
    if schedule and placed.td > 0:
        targets = design.dominant_poles(poles)
        points = design.schedule_heights(spec)
        table = design.schedule_pid(open_lift, list(points), list(targets), placed)
        gains.update({"controller.type": "scheduled_pid", "controller.schedule": {
            "heights": [float(h) for h in points], "kp": [g.kp for g in table],
            "ti": [g.ti for g in table], "td": [g.td for g in table]}})
    tuned = with_overrides(spec, gains)
    system = linearize_lift(prepare_stored(tuned, jit=jit), outputs=("platform_height",))
    margins = {"preset": design.loop_margins(plant, start),
               "tuned": design.loop_margins(plant, placed)}
    return PoleTuning(tuned, np.asarray(targets), poles,
                      design.closed_loop_poles(np.asarray(system.A, float)), gains, margins)


def _motor_spec(spec: LiftSpec) -> LiftSpec:
    tunable_gains(spec)  # refuses a lift without a motor-driven controller
    return spec
