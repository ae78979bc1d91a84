"""Controller blocks beyond the plain PID: feedforward, gain-scheduled and state feedback.

Every block follows :mod:`bondlift.library.control.signals` and has the actions, limit
and anti-windup of :func:`~bondlift.library.control.blocks.pid` (20-sim form), so its
actuating signal is ``output`` and the value before the limit ``unlimited``:

- :func:`feedforward_pid`: the PID plus a feedforward signal (declared input
  ``feedforward``) added before the limit;
- :func:`scheduled_pid`: the PID with ``kp``, ``ti`` and ``td`` interpolated in a table
  over a scheduling signal (declared input ``scheduling``, e.g. the platform height);
- :func:`state_feedback`: proportional and integral action on the error plus a static
  feedback of measured signals (``u = integral + kp e - sum_j k_j y_j``), the servo
  form of state feedback with integral action.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.control.blocks import ANTI_WINDUP, _pid, add_pid_actions
from bondlift.library.control.signals import piecewise_linear
from bondlift.library.parameters import quantity


def feedforward_pid(kp: float | str, ti: float | str | None = None, td: float | str = 0.0,
                    tameness: float | str = 0.1, anti_windup: str | None = None,
                    limit: float | str | None = None, tracking_time: float | str | None = None,
                    integral0: float | str = 0.0,
                    name: str = "FeedforwardPID") -> BondGraph:
    """A PID (:func:`~bondlift.library.control.blocks.pid`) plus a feedforward signal.

    ``output = clip(kp (e + (1/ti) integral(e) dt + td D) + feedforward, -limit, limit)``.

    Parameters
    ----------
    kp, ti, td, tameness, anti_windup, limit, tracking_time, integral0
        As :func:`~bondlift.library.control.blocks.pid`: kp (output units per error unit),
        ti (s), td (s), tameness (-), anti_windup, limit (output units), tracking_time (s),
        integral0 (output units; with a feedforward that holds the plant at the start,
        0).
    name
        Component name.

    Returns
    -------
    BondGraph
        The PID's component with a second declared input ``feedforward`` (output units).

    Signals
    -------
    Those of :func:`~bondlift.library.control.blocks.pid`; ``unlimited`` includes the
    feedforward, so a back-calculation anti-windup sees the saturation it causes.
    """
    return _pid(kp, ti, td, tameness, anti_windup, limit, tracking_time, integral0, 0.0, name,
                extra=" + feedforward", inputs=("feedforward",))


def _table(values: Sequence[float | str], where: str, unit: str | None, *,
           positive: bool) -> list[float]:
    return [quantity(v, f"{where}[{i}]", unit, positive=positive) for i, v in enumerate(values)]


def scheduled_pid(heights: Sequence[float | str], kp: Sequence[float | str],
                  ti: Sequence[float | str] | None = None,
                  td: Sequence[float | str] | None = None, tameness: float | str = 0.1,
                  anti_windup: str | None = None, limit: float | str | None = None,
                  integral0: float | str = 0.0, *, tracking_time: float | str | None = None,
                  name: str = "ScheduledPID") -> BondGraph:
    """A PID whose gains are interpolated in a table over a scheduling signal.

    ``kp(x)``, ``ti(x)`` and ``td(x)`` are linear between the table's points and constant
    beyond its ends (:func:`~bondlift.library.control.signals.piecewise_linear`), ``x``
    the declared input ``scheduling``; the actions are those of
    :func:`~bondlift.library.control.blocks.pid` with these gains. The integral state is
    the integral action (output units), so a gain that changes with ``x`` does not make
    the output jump.

    Parameters
    ----------
    heights
        The table's points x_j (units of the scheduling signal, e.g. m), increasing.
    kp
        kp at each point (output units per error unit), positive.
    ti
        Integral time at each point (s), positive; ``None`` for no integral action.
    td
        Derivative time at each point (s), positive; ``None`` for no derivative action.
    tameness
        Derivative filter factor (-), positive.
    anti_windup
        ``None``, ``"clamping"`` or ``"back_calculation"`` (tracking time ``sqrt(ti td)``
        with a derivative action, else ``ti``, at the scheduled gains).
    limit
        Output limit (output units), positive, or ``None``.
    integral0
        Initial integral action (output units).
    tracking_time
        Back-calculation tracking time (s), positive; default ``sqrt(ti td)`` with a
        derivative action, else ``ti``, at the scheduled gains.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with declared inputs ``error`` (error units) and ``scheduling``
        (units of ``heights``), parameters ``height_j``, ``kp_j``, ``ti_j``, ``td_j``
        (j = 0, 1, ...), ``tameness``, ``limit``, ``integral0``, ``filter0``.

    Signals
    -------
    Those of :func:`~bondlift.library.control.blocks.pid`, and the scheduled gains
    ``kp``, ``ti``, ``td`` (and ``tracking_time``) as signals.

    Raises
    ------
    ModelError
        Tables of different lengths, points not increasing, a gain not positive.
    """
    where = name
    points = [quantity(h, f"{where}: heights[{i}]") for i, h in enumerate(heights)]
    if not points or any(not b > a for a, b in zip(points, points[1:], strict=False)):
        raise ModelError(f"must be increasing and not empty, got {points}", f"{where}: heights")
    tables = {"kp": _table(kp, f"{where}: kp", None, positive=True)}
    if ti is not None:
        tables["ti"] = _table(ti, f"{where}: ti", "s", positive=True)
    if td is not None:
        tables["td"] = _table(td, f"{where}: td", "s", positive=True)
    for key, values in tables.items():
        if len(values) != len(points):
            raise ModelError(f"needs one value per height ({len(points)}), got {len(values)}",
                             f"{where}: {key}")
    if anti_windup not in ANTI_WINDUP:
        raise ModelError(f"must be None, 'clamping' or 'back_calculation', got {anti_windup!r}",
                         f"{where}: anti_windup")
    if anti_windup is not None and (limit is None or ti is None):
        raise ModelError("anti-windup needs an output limit and an integral action",
                         f"{where}: anti_windup")
    block = BondGraph(name)
    block.declare_input("error")
    block.declare_input("scheduling")
    names = [f"height_{j}" for j in range(len(points))]
    for label, value in zip(names, points, strict=True):
        block.parameter(label, value)
    for key, values in tables.items():
        for j, value in enumerate(values):
            block.parameter(f"{key}_{j}", value, minimum=0)
        block.signal(key, piecewise_linear("scheduling", names,
                                           [f"{key}_{j}" for j in range(len(values))]))
    block.parameter("integral0", quantity(integral0, f"{where}: integral0"))
    block.parameter("filter0", 0.0)
    if td is not None:
        block.parameter("tameness", quantity(tameness, f"{where}: tameness", "", positive=True),
                        minimum=0)
    if limit is not None:
        block.parameter("limit", quantity(limit, f"{where}: limit", positive=True), minimum=0)
    if anti_windup == "back_calculation" and tracking_time is not None:
        block.parameter("tracking_time", quantity(tracking_time, f"{where}: tracking_time", "s",
                                                  positive=True), minimum=0)
    elif anti_windup == "back_calculation":
        block.signal("tracking_time", "sqrt(ti*td)" if td is not None else "ti")
    add_pid_actions(block, integral=ti is not None, derivative=td is not None,
                    limited=limit is not None, anti_windup=anti_windup)
    return block


def state_feedback(kp: float | str, feedback: Mapping[str, float | str],
                   ti: float | str | None = None, anti_windup: str | None = None,
                   limit: float | str | None = None, tracking_time: float | str | None = None,
                   integral0: float | str = 0.0, name: str = "StateFeedback") -> BondGraph:
    """State feedback with integral action: ``u = integral + kp e - sum_j k_j y_j``.

    The servo form of a state feedback ``u = -K x + k_i integral(r - y) dt`` on a plant
    whose states are given by the measured signals ``y_j`` and the output ``y`` (whose
    error ``e = r - y`` is the input ``error``): ``kp`` is the feedback gain of ``y``
    itself (applied to the error, so the reference enters through it), ``k_j`` those of
    the other measurements, ``kp/ti`` the integral gain (the 20-sim form's, so the
    integral state is in output units).

    Parameters
    ----------
    kp
        Gain on the error (output units per error unit), non-zero.
    feedback
        Measured signal name -> its gain k_j (output units per measured unit); each name
        becomes a declared input. Names must be identifiers other than ``error``.
    ti
        Integral time (s), positive; ``None`` for no integral action.
    anti_windup, limit, tracking_time
        As :func:`~bondlift.library.control.blocks.pid`: anti_windup, limit (output units),
        tracking_time (s; default ``ti``).
    integral0
        Initial integral action (output units): to start at rest, the output that holds
        the plant plus ``sum_j k_j y_j`` there.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with declared inputs ``error`` and the names of ``feedback``, and
        parameters ``kp``, ``ti``, ``limit``, ``tracking_time`` (as enabled),
        ``integral0`` and ``<name>_gain`` for each measurement.

    Signals
    -------
    Those of :func:`~bondlift.library.control.blocks.pid` (``derivative`` is 0) and
    ``feedback`` = ``sum_j k_j y_j`` (output units).
    """
    for key in feedback:
        if not key.isidentifier() or key in ("error", "feedback"):
            raise ModelError(f"a measurement name must be an identifier other than 'error', got "
                             f"{key!r}", f"{name}: feedback")
    block = _pid(kp, ti, 0.0, 0.1, anti_windup, limit, tracking_time, integral0, 0.0, name,
                 extra=" - feedback", inputs=tuple(feedback))
    terms = []
    for key, gain in feedback.items():
        value = quantity(gain, f"{name}: feedback[{key}]")
        if not math.isfinite(value):
            raise ModelError("must be finite", f"{name}: feedback[{key}]")
        block.parameter(f"{key}_gain", value)
        terms.append(f"{key}_gain*{key}")
    block.signal("feedback", " + ".join(terms) if terms else 0.0)
    return block
