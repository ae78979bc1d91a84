"""Signal sources: set-point profiles (step, ramp, S-curve) of time.

Blocks follow :mod:`bondlift.library.control.signals`: no declared inputs; the profile
is the signal ``value``, with its ``speed`` and (S-curve) ``acceleration``.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.parameters import quantity


def setpoint_step(initial: float | str, final: float | str, t0: float | str = 0.0,
                  name: str = "SetpointStep") -> BondGraph:
    """A step set-point: ``initial`` before ``t0``, ``final`` from ``t0`` on.

    Parameters
    ----------
    initial, final
        Values before and after the step (any units, e.g. ``"5 m"``).
    t0
        Step time (s).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``initial``, ``final``, ``t0`` and the signal
        ``value``.
    """
    block = BondGraph(name)
    block.parameter("initial", quantity(initial, f"{name}: initial"))
    block.parameter("final", quantity(final, f"{name}: final"))
    block.parameter("t0", quantity(t0, f"{name}: t0", "s"))
    block.signal("value", "initial + (final - initial)*step(t0)")
    return block


def setpoint_ramp(initial: float | str, final: float | str, rate: float | str,
                  t0: float | str = 0.0, name: str = "SetpointRamp") -> BondGraph:
    """A ramp set-point from ``initial`` to ``final`` at constant speed, starting at ``t0``.

    Parameters
    ----------
    initial, final
        Start and end values (any units).
    rate
        Ramp speed (value units per second), positive; the direction follows
        ``final - initial``.
    t0
        Start time of the ramp (s).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``initial``, ``final``, ``rate``, ``t0``.

    Signals
    -------
    ``value``; ``speed`` (value units/s, +-rate while ramping, else 0); ``duration``
    (s) = ``|final - initial| / rate``.
    """
    block = BondGraph(name)
    block.parameter("initial", quantity(initial, f"{name}: initial"))
    block.parameter("final", quantity(final, f"{name}: final"))
    block.parameter("rate", quantity(rate, f"{name}: rate", positive=True))
    block.parameter("t0", quantity(t0, f"{name}: t0", "s"))
    block.signal("duration", "abs(final - initial)/rate")
    block.signal("value", "clip(initial + sign(final - initial)*rate*max(t - t0, 0), "
                          "min(initial, final), max(initial, final))")
    block.signal("speed", "sign(final - initial)*rate*(step(t0) - step(t0 + duration))")
    return block


def setpoint_scurve(initial: float | str, final: float | str, max_speed: float | str,
                    max_acceleration: float | str, t0: float | str = 0.0,
                    name: str = "SetpointSCurve") -> BondGraph:
    """A smooth rest-to-rest set-point with a trapezoidal speed profile.

    The value moves from ``initial`` to ``final`` starting at ``t0`` with constant
    acceleration ``A`` up to the peak speed, cruises, and decelerates with ``-A`` to
    rest at ``final``. The value and the speed are continuous, the acceleration is
    piecewise constant (bang-coast-bang).

    Parameters
    ----------
    initial, final
        Start and end values (any units, e.g. ``"5 m"``).
    max_speed
        Speed limit V (value units/s), positive.
    max_acceleration
        Acceleration limit A (value units/s^2), positive.
    t0
        Start time (s).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``initial``, ``final``, ``max_speed``,
        ``max_acceleration``, ``t0``.

    Signals
    -------
    ``value``; ``speed`` (units/s), ``|speed| <= V``; ``acceleration`` (units/s^2),
    ``|acceleration| <= A``; and the constant profile data ``distance`` D =
    ``|final - initial|``, ``peak_speed`` Vp = ``min(V, sqrt(D A))``,
    ``acceleration_time`` Ta = Vp/A, ``cruise_time`` Tc = ``max(D - Vp Ta, 0)/V`` and
    ``duration`` T = 2 Ta + Tc (s).

    Notes
    -----
    With ``tau = t - t0``, ``a = clip(tau, 0, Ta)``, ``c = clip(tau - Ta, 0, Tc)`` and
    ``d = clip(tau - Ta - Tc, 0, Ta)`` (time spent in each phase), the distance
    travelled is ``s = A a^2/2 + Vp c + Vp d - A d^2/2`` and the speed ``A (a - d)``.
    A short move (D < V^2/A) never reaches V: the profile is triangular, Tc = 0.
    From ``t0 + T`` on, the value is ``final`` exactly (the formula switches to it by
    a unit step, so no rounding is left over); the profile is exact, not sampled.
    """
    block = BondGraph(name)
    block.parameter("initial", quantity(initial, f"{name}: initial"))
    block.parameter("final", quantity(final, f"{name}: final"))
    block.parameter("max_speed", quantity(max_speed, f"{name}: max_speed", positive=True))
    block.parameter("max_acceleration", quantity(max_acceleration, f"{name}: max_acceleration",
                                                 positive=True))
    block.parameter("t0", quantity(t0, f"{name}: t0", "s"))
    block.signal("distance", "abs(final - initial)")
    block.signal("peak_speed", "min(max_speed, sqrt(distance*max_acceleration))")
    block.signal("acceleration_time", "peak_speed/max_acceleration")
    block.signal("cruise_time", "max(distance - peak_speed*acceleration_time, 0)/max_speed")
    block.signal("duration", "2*acceleration_time + cruise_time")
    block.signal("accelerating", "clip(t - t0, 0, acceleration_time)")
    block.signal("cruising", "clip(t - t0 - acceleration_time, 0, cruise_time)")
    block.signal("decelerating", "clip(t - t0 - acceleration_time - cruise_time, 0, "
                                 "acceleration_time)")
    block.signal("travelled", "max_acceleration*accelerating^2/2 + peak_speed*cruising"
                              " + peak_speed*decelerating - max_acceleration*decelerating^2/2")
    block.signal("value", "(1 - step(t0 + duration))*(initial + sign(final - initial)*travelled)"
                          " + step(t0 + duration)*final")
    block.signal("speed", "sign(final - initial)*max_acceleration*(accelerating - decelerating)")
    block.signal("acceleration", "sign(final - initial)*max_acceleration*(step(t0)"
                                 " - step(t0 + acceleration_time)"
                                 " - step(t0 + acceleration_time + cruise_time)"
                                 " + step(t0 + duration))")
    return block


