"""Controller design from the lift's linearisations: pole placement, LQR, gain schedules.

The plant is the lift's linear model from the motor voltage to the platform height,
platform velocity and motor current, at rest at a height (:func:`plant_at`). It is read
off the compiled lift with a ``state_feedback`` controller whose gains are all zero
(``u`` is then the integral state alone, a constant): linearising that closed loop
(:func:`~bondlift.scissor.linear.linearize_lift`) gives the plant's matrices, and the
column of ``A`` of the integral state is ``B`` (``du/dintegral = 1``). The exact
formulation is used (the minimal state: one momentum, the lift angle and the armature
flux linkage), so the plant's states are given by the three measurements.

- :func:`pid_closed_loop` closes the plant with the 20-sim PID (its integral and
  derivative-filter states), as the lift's own PID block does;
- :func:`place_pid` finds kp, ti (and td) that put chosen poles on that closed loop
  (``1 + C(s) G(s) = 0`` at each), :func:`schedule_pid` does so at several heights;
- :func:`loop_margins` gives the gain and phase margins of the PID loop (loop shaping
  by its frequency response ``C(j w) G(j w)``);
- :func:`design_state_feedback` places all poles of the plant with integral action (or
  minimises an LQR cost) and returns the lift file's gains;
- :func:`controller_variants` makes the paper's PID and the three better controllers of
  one lift, designed so, for :mod:`bondlift.reporting.controller_comparison`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from bondlift.errors import ModelError
from bondlift.scissor.linear import linearize_lift
from bondlift.scissor.simulation import PreparedLift, prepare_stored
from bondlift.scissor.spec import LiftSpec, with_overrides

__all__ = ["MEASUREMENTS", "LoopMargins", "Plant", "PidGains", "StateFeedbackGains",
           "closed_loop_poles", "controller_variants", "design_state_feedback",
           "dominant_poles", "loop_margins", "open_loop", "pid_closed_loop", "pid_transfer",
           "place_pid", "plant_at", "schedule_heights", "schedule_pid"]

MEASUREMENTS = ("platform_height", "platform_velocity", "motor_current")
"""What the plant's outputs are (m, m/s, A), in this order."""
DOMINANT = 3
"""Closed-loop poles a PID sets (the slowest three): a PID has three gains."""


@dataclass(frozen=True)
class Plant:
    """The lift's linear model at rest at a height: ``x' = A x + b u``, ``y = C x``.

    Attributes
    ----------
    height
        Platform height (m) of the operating point.
    A, b, C
        State matrix (1/s), input column (state units per V s), outputs ``C`` rows
        :data:`MEASUREMENTS` (m, m/s, A per state unit).
    states
        The state names.
    """

    height: float
    A: np.ndarray
    b: np.ndarray
    C: np.ndarray
    states: tuple[str, ...]

    def transfer(self, s: complex) -> complex:
        """G(s): platform height (m) per motor voltage (V) at the complex frequency s (1/s).

        Parameters
        ----------
        s
            Complex frequency (1/s), not a pole of the plant.
        """
        n = len(self.states)
        return complex(self.C[0] @ np.linalg.solve(s * np.eye(n) - self.A, self.b))


@dataclass(frozen=True)
class PidGains:
    """PID gains (20-sim form): kp (V/m), ti (s), td (s), tameness (-)."""

    kp: float
    ti: float
    td: float
    tameness: float = 0.1


@dataclass(frozen=True)
class StateFeedbackGains:
    """The lift file's gains of a ``state_feedback`` controller, and the poles they place.

    Attributes
    ----------
    kp
        Height gain (V/m).
    ti
        Integral time (s): the integral gain is kp/ti (V/(m s)).
    velocity_gain, current_gain
        Gains on the platform velocity (V s/m) and the motor current (V/A).
    poles
        The closed-loop poles of the linear design (1/s).
    """

    kp: float
    ti: float
    velocity_gain: float
    current_gain: float
    poles: np.ndarray

    def overrides(self) -> dict[str, float | str]:
        """The lift-file overrides that set this controller (:func:`with_overrides`)."""
        return {"controller.type": "state_feedback", "controller.kp": self.kp,
                "controller.ti": self.ti, "controller.td": 0.0,
                "controller.velocity_gain": self.velocity_gain,
                "controller.current_gain": self.current_gain}


def open_loop(spec: LiftSpec, jit: bool | None = None) -> PreparedLift:
    """The lift compiled with a zero-gain state feedback: its plant for :func:`plant_at`.

    Parameters
    ----------
    spec
        A motor-driven lift with its motor on the slider or along an actuator.
    jit
        Native code (see :func:`~bondlift.scissor.simulation.prepare`).

    Returns
    -------
    PreparedLift
        Exact formulation; the gains are zero through its parameters (``kp`` 0).
    """
    if spec.drive.type != "motor" or spec.controller is None:
        raise ModelError("controller design needs a motor drive", "scissor_lift.drive.type")
    plain = with_overrides(spec, {
        "controller.type": "state_feedback", "controller.td": 0.0, "controller.schedule": None,
        "controller.velocity_gain": 0.0, "controller.current_gain": 0.0,
        "scenario.formulation": "exact"})
    prepared = prepare_stored(plain, jit=jit)
    return replace(prepared, parameters={**prepared.parameters, "kp": 0.0, "velocity_gain": 0.0,
                                         "current_gain": 0.0})


def plant_at(open_lift: PreparedLift, height: float) -> Plant:
    """The plant at rest at ``height`` (m).

    Parameters
    ----------
    open_lift
        From :func:`open_loop`.
    height
        Platform height (m), within the lift's working range.

    Returns
    -------
    Plant
    """
    system = linearize_lift(open_lift, height=height, outputs=MEASUREMENTS)
    index = system.states.index("controller.integral")
    keep = [i for i in range(len(system.states)) if i != index]
    A = np.asarray(system.A, float)
    return Plant(float(height), A[np.ix_(keep, keep)], A[keep, index],
                 np.asarray(system.C, float)[:, keep],
                 tuple(system.states[i] for i in keep))


def pid_closed_loop(plant: Plant, gains: PidGains) -> np.ndarray:
    """State matrix (1/s) of the plant under the 20-sim PID on the height error.

    States: the plant's, then the derivative filter's (if td > 0), then the integral.
    ``u = kp e + integral + kp (e - z)/tameness``, ``z' = (e - z)/(tameness td)``,
    ``integral' = (kp/ti) e``, ``e = -H`` (the reference held).

    Parameters
    ----------
    plant
        The plant.
    gains
        The PID gains.

    Returns
    -------
    numpy.ndarray
    """
    A, b, height = plant.A, plant.b, plant.C[0]
    kp, ti, td, beta = gains.kp, gains.ti, gains.td, gains.tameness
    n = len(A)
    if td > 0:
        top = np.column_stack([A - np.outer(b, kp * (1 + 1 / beta) * height),
                               -b * kp / beta, b])
        filter_row = np.concatenate([-height / (beta * td), [-1 / (beta * td), 0.0]])
        integral_row = np.concatenate([-kp / ti * height, [0.0, 0.0]])
        return np.vstack([top, filter_row, integral_row])
    top = np.column_stack([A - np.outer(b, kp * height), b])
    return np.vstack([top, np.concatenate([-kp / ti * height, [0.0]])]).reshape(n + 1, n + 1)


@dataclass(frozen=True)
class LoopMargins:
    """Stability margins of the loop ``L(s) = C(s) G(s)`` broken at the plant's input.

    Attributes
    ----------
    crossover
        Gain-crossover frequency (rad/s), ``|L| = 1`` (the lowest), or None.
    phase_margin
        180 deg + arg L there (deg), or None.
    phase_crossover
        The lowest frequency (rad/s) above ``crossover`` where arg L = -180 deg, or None.
    gain_margin
        1/|L| there (-, as a ratio; in dB ``20 log10``): how much more gain the loop
        takes, or None (no such crossing: unbounded).
    """

    crossover: float | None
    phase_margin: float | None
    phase_crossover: float | None
    gain_margin: float | None


def pid_transfer(gains: PidGains, s: complex) -> complex:
    """C(s) of the 20-sim PID (V per m of error) at the complex frequency s (1/s).

    Parameters
    ----------
    gains
        The gains (ti infinite: no integral action; td 0: no derivative action).
    s
        Complex frequency (1/s), non-zero with an integral action.
    """
    value = 1.0 + (0.0 if not math.isfinite(gains.ti) else 1.0 / (gains.ti * s))
    if gains.td > 0:
        value += gains.td * s / (1 + gains.tameness * gains.td * s)
    return complex(gains.kp * value)


def loop_margins(plant: Plant, gains: PidGains,
                 frequencies: np.ndarray | None = None) -> LoopMargins:
    """Gain and phase margins of the PID loop on ``plant`` from its frequency response.

    ``L(j w) = C(j w) G(j w)`` on a logarithmic grid (default 1e-4 to 1e5 rad/s, 4000
    points); each crossing is refined by linear interpolation in log frequency.

    Parameters
    ----------
    plant
        The plant.
    gains
        The PID gains.
    frequencies
        The grid (rad/s), increasing.

    Returns
    -------
    LoopMargins
    """
    grid = np.logspace(-4, 5, 4000) if frequencies is None else np.asarray(frequencies, float)
    loop = np.array([pid_transfer(gains, 1j * w) * plant.transfer(1j * w) for w in grid])
    magnitude = np.abs(loop)
    phase = np.degrees(np.unwrap(np.angle(loop)))
    # arg L of an integrating loop starts near -90 or -180 deg: put it in (-360, 0]
    phase -= 360.0 * np.ceil(phase[0] / 360.0)
    log_w = np.log(grid)

    def first_crossing(values: np.ndarray, level: float, after: float = 0.0) -> float | None:
        above = values - level
        index = np.nonzero((np.sign(above[:-1]) != np.sign(above[1:]))
                           & (grid[1:] > after))[0]
        if len(index) == 0:
            return None
        i = int(index[0])
        fraction = above[i] / (above[i] - above[i + 1])
        return float(np.exp(log_w[i] + fraction * (log_w[i + 1] - log_w[i])))

    crossover = first_crossing(np.log(magnitude), 0.0)
    margin = None
    if crossover is not None:
        at = pid_transfer(gains, 1j * crossover) * plant.transfer(1j * crossover)
        arg = float(np.interp(np.log(crossover), log_w, phase))
        margin = 180.0 + arg
        assert abs(abs(at) - 1.0) < 1e-2, "crossover refined on a fine grid"
    # an integrating loop may cross -180 deg below the crossover too (conditionally
    # stable: less gain destabilises); the margin that matters is the one above it
    phase_crossover = first_crossing(phase, -180.0, crossover or 0.0)
    gain_margin = None
    if phase_crossover is not None:
        gain_margin = 1.0 / abs(pid_transfer(gains, 1j * phase_crossover)
                                * plant.transfer(1j * phase_crossover))
    return LoopMargins(crossover, margin, phase_crossover, gain_margin)


def closed_loop_poles(matrix: np.ndarray) -> np.ndarray:
    """Eigenvalues (1/s) sorted by modulus.

    Parameters
    ----------
    matrix
        A state matrix (1/s).
    """
    poles = np.linalg.eigvals(matrix)
    return poles[np.argsort(np.abs(poles), kind="stable")]


def dominant_poles(poles: np.ndarray, count: int = DOMINANT) -> np.ndarray:
    """The slowest poles (1/s) worth ``count`` real conditions, conjugate pairs kept whole.

    In order of modulus a real pole counts one, a pair two; a pair that would go past
    ``count`` is passed over for the next real pole (so fewer may be returned when none
    is left).

    Parameters
    ----------
    poles
        Poles (1/s), conjugates both listed.
    count
        How many real conditions (a PID's three gains: 3).
    """
    ordered = np.asarray(poles, complex)[np.argsort(np.abs(poles), kind="stable")]
    chosen: list[complex] = []
    used = 0
    for pole in ordered:
        if used == count:
            break
        if abs(pole.imag) <= 1e-9 * abs(pole):
            chosen.append(complex(pole))
            used += 1
        elif pole.imag > 0 and used + 2 <= count:
            chosen.extend([complex(pole), complex(pole.conjugate())])
            used += 2
    return np.array(chosen)


def _conditions(targets: np.ndarray) -> list[complex]:
    """One representative of each pole, its conjugate implied."""
    chosen: list[complex] = []
    for pole in targets:
        if abs(pole.imag) <= 1e-9 * abs(pole):
            chosen.append(complex(pole.real, 0.0))
        elif pole.imag > 0:
            chosen.append(complex(pole))
    return chosen


def place_pid(plant: Plant, targets: Sequence[complex], start: PidGains,
              fixed_td: bool = False) -> PidGains:
    """kp, ti (and td) that make ``targets`` poles of the PID's closed loop.

    Solves ``1 + C(s) G(s) = 0`` at each target (a complex target gives two real
    equations, its conjugate none): as many equations as free gains (three, or two
    with ``fixed_td``), by least squares on the logarithms of the gains from ``start``.

    Parameters
    ----------
    plant
        The plant.
    targets
        The poles to place (1/s), conjugates both listed or one of each pair.
    start
        Starting gains (and the tameness, and td when ``fixed_td``).
    fixed_td
        Keep ``start.td``.

    Returns
    -------
    PidGains

    Raises
    ------
    ModelError
        No gains place the poles (residual above 1e-6) or a count mismatch.
    """
    from scipy.optimize import least_squares

    chosen = _conditions(np.asarray(targets, complex))
    equations = sum(1 if p.imag == 0 else 2 for p in chosen)
    free = 2 if fixed_td or start.td <= 0 else 3
    if equations != free:
        raise ModelError(f"{free} gains place {free} real conditions, got {equations} from "
                         f"the poles {list(targets)}", "controller design")
    loop = [plant.transfer(s) for s in chosen]

    def gains_of(x: np.ndarray) -> PidGains:
        td = float(math.exp(x[2])) if free == 3 else start.td
        return PidGains(float(math.exp(x[0])), float(math.exp(x[1])), td, start.tameness)

    def residual(x: np.ndarray) -> np.ndarray:
        g = gains_of(x)
        out = []
        for s, G in zip(chosen, loop, strict=True):
            derivative = g.td * s / (1 + g.tameness * g.td * s) if g.td > 0 else 0.0
            value = 1 + g.kp * (1 + 1 / (g.ti * s) + derivative) * G
            out.extend([value.real] if s.imag == 0 else [value.real, value.imag])
        return np.array(out)

    x0 = np.log([start.kp, start.ti] + ([start.td] if free == 3 else []))
    solution = least_squares(residual, x0, xtol=1e-14, ftol=1e-14, gtol=1e-14,
                             max_nfev=2000)
    if not np.max(np.abs(solution.fun)) < 1e-6:
        raise ModelError(f"no PID gains put the poles at {list(targets)} at H = "
                         f"{plant.height:g} m (residual {np.max(np.abs(solution.fun)):.2g}); "
                         "ask for poles nearer the present ones", "controller design")
    return gains_of(solution.x)


def schedule_heights(spec: LiftSpec, count: int = 12) -> np.ndarray:
    """Default schedule points (m): ``count`` heights over 20% to 85% of the reach n L.

    The scenario's initial height (the design height) is added where it lies in that
    span, so the schedule holds the design's gains exactly there.

    Parameters
    ----------
    spec
        The lift.
    count
        How many (>= 2).
    """
    points = np.linspace(0.2, 0.85, max(int(count), 2)) * spec.max_height
    start = spec.scenario.initial_height
    if points[0] < start < points[-1] and np.min(np.abs(points - start)) > 1e-3 * start:
        points = np.sort(np.append(points, start))
    return points


def schedule_pid(open_lift: PreparedLift, heights: Sequence[float], targets: Sequence[complex],
                 start: PidGains) -> list[PidGains]:
    """PID gains at each of ``heights`` (m) that keep the closed loop's poles at ``targets``.

    Parameters
    ----------
    open_lift
        From :func:`open_loop`.
    heights
        Platform heights (m), increasing.
    targets
        The dominant poles (1/s) to keep (three real conditions). Where no PID holds all
        three, the slowest two are held (kp and ti; td from the neighbouring height).
    start
        Gains to start the search from at the first height (then each height's from its
        neighbour's).

    Returns
    -------
    list of PidGains
    """
    order = np.argsort(np.abs(np.asarray(heights) - open_lift.spec.scenario.initial_height))
    slowest = list(dominant_poles(np.asarray(targets, complex), 2))
    found: dict[int, PidGains] = {}
    for index in order:  # outwards from the design height, each from the nearest solved
        near = min(found, key=lambda j: abs(heights[j] - heights[index]), default=None)
        guess = start if near is None else found[near]
        plant = plant_at(open_lift, float(heights[index]))
        try:
            found[int(index)] = place_pid(plant, targets, guess)
        except ModelError:
            # the third pole may be the plant's own, out of a PID's reach there: hold the
            # slowest two with kp and ti, td as at the neighbour
            found[int(index)] = place_pid(plant, slowest, guess, fixed_td=True)
    return [found[i] for i in range(len(heights))]


def design_state_feedback(plant: Plant, poles: Sequence[complex] | None = None, *,
                          weights: Sequence[float] | None = None,
                          voltage_weight: float | None = None) -> StateFeedbackGains:
    """State feedback with integral action on ``plant``: pole placement or LQR.

    The plant in its measured coordinates ``y = C x`` (height, velocity, current), with
    the integral ``xi' = r - H``: ``u = -K [y; xi]``. Its gains become the lift file's:
    ``kp = K_H``, ``velocity_gain = K_v``, ``current_gain = K_i`` and ``ti = -kp/K_xi``.

    Parameters
    ----------
    plant
        The plant (3 states: exact formulation).
    poles
        The four closed-loop poles (1/s) to place (:func:`scipy.signal.place_poles`).
    weights
        Instead of ``poles``: LQR state weights on (H, v, i, xi) (1/m^2, s^2/m^2, 1/A^2,
        1/(m s)^2), with ``voltage_weight`` (1/V^2) on u.
    voltage_weight
        The LQR weight on the voltage (1/V^2), default 1/48^2.

    Returns
    -------
    StateFeedbackGains

    Raises
    ------
    ModelError
        The plant's states are not given by the measurements, neither or both of
        ``poles`` and ``weights`` given, or gains of the wrong sign (kp, ti <= 0).
    """
    from scipy.linalg import solve_continuous_are
    from scipy.signal import place_poles

    if (poles is None) == (weights is None):
        raise ModelError("give the poles or the LQR weights", "state feedback design")
    if plant.C.shape != (3, 3) or abs(np.linalg.det(plant.C)) < 1e-300:
        raise ModelError("the plant's states must be given by height, velocity and current "
                         "(the exact formulation's three states)", "state feedback design")
    C_inverse = np.linalg.inv(plant.C)
    A_y = plant.C @ plant.A @ C_inverse
    b_y = plant.C @ plant.b
    A = np.zeros((4, 4))
    A[:3, :3] = A_y
    A[3, 0] = -1.0  # xi' = r - H
    B = np.concatenate([b_y, [0.0]]).reshape(4, 1)
    if poles is not None:
        placed = place_poles(A, B, np.asarray(poles, complex), method="YT")
        K = np.asarray(placed.gain_matrix, float)[0]
    else:
        assert weights is not None
        r = (1 / 48.0**2) if voltage_weight is None else float(voltage_weight)
        P = solve_continuous_are(A, B, np.diag(np.asarray(weights, float)), np.array([[r]]))
        K = (B.T @ P)[0] / r
    kp, kv, kc, kxi = (float(k) for k in K)
    if not kp > 0 or not -kxi > 0:
        raise ModelError(f"the design gives a height gain {kp:.4g} V/m and an integral gain "
                         f"{-kxi:.4g} V/(m s); both must be positive: choose other poles",
                         "state feedback design")
    return StateFeedbackGains(kp, kp / -kxi, kv, kc, closed_loop_poles(A - B @ K[None, :]))


def pid_gains_of(spec: LiftSpec) -> PidGains:
    """The PID gains of ``spec``'s controller (ti infinite without integral action).

    Parameters
    ----------
    spec
        A motor-driven lift.
    """
    controller = spec.controller
    assert controller is not None, "a motor drive has a controller"
    return PidGains(controller.kp, controller.ti if controller.ti is not None else math.inf,
                    controller.td, controller.tameness)


def controller_variants(spec: LiftSpec, heights: Sequence[float] | None = None,
                        jit: bool | None = None) -> dict[str, LiftSpec]:
    """The paper's PID and the three better controllers of ``spec``, designed on it.

    - ``pid``: ``spec`` as it is;
    - ``feedforward_pid``: the same gains plus the model-based feedforward;
    - ``scheduled_pid``: gains at :func:`schedule_heights` (or ``heights``) that keep the
      PID's three dominant poles at the initial height over the stroke;
    - ``state_feedback``: the plant at the initial height with integral action, its
      poles the PID's dominant pair (held at the initial height's) and the open loop's
      two fast (electromechanical) poles left where they are; with back-calculation
      anti-windup, the PID's tracking time ``sqrt(ti td)``.

    Parameters
    ----------
    spec
        A motor-driven lift whose PID has integral and derivative actions.
    heights
        Schedule points (m).
    jit
        Native code for the design's compile.

    Returns
    -------
    dict
        Name to lift.
    """
    gains = pid_gains_of(spec)
    if not math.isfinite(gains.ti) or gains.td <= 0:
        raise ModelError("the comparison designs from a PID with integral and derivative "
                         "actions (ti and td)", "scissor_lift.controller")
    open_lift = open_loop(spec, jit=jit)
    height = spec.scenario.initial_height
    plant = plant_at(open_lift, height)
    poles = closed_loop_poles(pid_closed_loop(plant, gains))
    targets = dominant_poles(poles)
    points = schedule_heights(spec) if heights is None else np.asarray(heights, float)
    table = schedule_pid(open_lift, list(points), list(targets), gains)
    fast = closed_loop_poles(plant.A)[-2:]
    pair = [p for p in targets if abs(p.imag) > 0] or list(targets[:2])
    feedback = design_state_feedback(plant, [*pair[:2], *fast])
    variants = {"pid": spec,
                "feedforward_pid": with_overrides(spec, {"controller.type": "feedforward_pid"})}
    if spec.drive.placement is not None:
        del variants["feedforward_pid"]
    variants["scheduled_pid"] = with_overrides(spec, {
        "controller.type": "scheduled_pid",
        "controller.schedule": {"heights": [float(h) for h in points],
                                "kp": [g.kp for g in table], "ti": [g.ti for g in table],
                                "td": [g.td for g in table]}})
    # the same anti-windup as the PID it is compared with: its tracking time sqrt(ti td)
    tracking = {} if spec.controller is None or spec.controller.anti_windup != \
        "back_calculation" else {"controller.tracking_time": math.sqrt(gains.ti * gains.td)}
    variants["state_feedback"] = with_overrides(spec, {**feedback.overrides(), **tracking})
    return variants
