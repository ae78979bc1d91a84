"""Signal blocks: PID controller, limiter, current-limited amplifier.

Each factory returns a component :class:`~bondlift.core.graph.BondGraph` built
from signals and integrators only (no power bonds, no ports). Inputs are
*declared inputs*, bound by the parent when it places the block::

    bg.instantiate("pid", pid(kp=20, ti=2, td=0.1, limit=24),
                   inputs={"error": "reference.value - lift.height"})

and the block's signals are then ``pid.output``, ``pid.integral``, ... in the
parent. Numbers may be given in SI or as strings with units (``"2 s"``); a
value whose units cannot be known in advance (a gain, a set-point) accepts any
units and is converted to SI base units.

Functions used in the expressions (``min``, ``max``, ``clip``, ``sign``, ``step``,
``sqrt``, ``abs``) are those of :mod:`bondlift.core.expressions`;
``step(a)`` is the unit step at time ``a`` (1 for ``t >= a``).
"""

from __future__ import annotations

import math

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.parameters import quantity

ANTI_WINDUP = (None, "clamping", "back_calculation")


def _disabled_time(value: float | str | None, where: str) -> float | None:
    """``None`` for a disabled integral time (None, inf, "inf", "none"), else seconds > 0."""
    if value is None:
        return None
    if isinstance(value, str) and value.strip().lower() in ("inf", "+inf", "infinity", "none"):
        return None
    if isinstance(value, int | float) and not isinstance(value, bool) and math.isinf(value) \
            and value > 0:
        return None
    return quantity(value, where, "s", positive=True)


# ------------------------------------------------------------------------ PID
def pid(kp: float | str, ti: float | str | None = None, td: float | str = 0.0,
        tameness: float | str = 0.1, anti_windup: str | None = None,
        limit: float | str | None = None, tracking_time: float | str | None = None,
        integral0: float | str = 0.0, filter0: float | str = 0.0,
        name: str = "PID") -> BondGraph:
    """A PID controller in the 20-sim form, with an optional limiter and anti-windup.

    ``u = kp (e + (1/ti) integral(e) dt + td D)``, ``D = s / (1 + tameness td s) e``,
    then ``output = clip(u, -limit, limit)``.

    Parameters
    ----------
    kp
        Proportional gain (output units per error unit, e.g. V/m), finite and non-zero
        (negative for a reverse-acting loop).
    ti
        Integral time (s), positive; ``None`` or ``inf`` disables the integral action.
    td
        Derivative time (s), non-negative; 0 disables the derivative action.
    tameness
        Derivative filter factor beta (dimensionless), positive; the filter time
        constant is ``tameness * td`` (s). 20-sim's default 0.1.
    anti_windup
        ``None``, ``"clamping"`` or ``"back_calculation"``; needs ``limit`` and ``ti``.
    limit
        Output limit L (output units), positive: ``|output| <= L``; ``None`` for none.
    tracking_time
        Back-calculation tracking time T_t (s), positive; default ``sqrt(ti*td)`` with
        a derivative action, else ``ti`` (Astrom and Hagglund's rule of thumb). Only
        for ``anti_windup="back_calculation"``.
    integral0
        Initial value of the integral action (output units): preload it with the
        holding output to start a loop in equilibrium. Without an integral action
        it is a constant output bias.
    filter0
        Initial state of the derivative filter (error units): the error the filter
        has settled at, so that the derivative action starts at zero for that error.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``error`` (error units) and the
        parameters ``kp``, ``integral0``, ``filter0`` and, as enabled, ``ti``, ``td``,
        ``tameness``, ``limit``, ``tracking_time``.

    States
    ------
    ``integral``: the integral action ``(kp/ti) integral(e) dt`` in output units
    (if ``ti`` is given); ``filtered_error``: the derivative filter state z (error
    units, if ``td > 0``).

    Signals
    -------
    ``proportional`` = kp e; ``integral`` (a constant ``integral0`` without integral
    action); ``derivative`` = kp td D (0 without derivative action);
    ``unlimited`` = their sum; ``output`` (the limited value, equal to ``unlimited``
    without ``limit``); ``integral_rate`` = (kp/ti) e; ``frozen`` (clamping only: 1
    while the integrator is held, else 0).

    Notes
    -----
    *Derivative filter.* ``D = s/(1 + a s) e`` with ``a = tameness*td`` is realised
    with one state z, the first-order low-pass of the error:
    ``z' = (e - z)/a`` and ``D = (e - z)/a = z'``; indeed
    ``(e - e/(1 + a s))/a = s/(1 + a s) e``. So ``derivative = kp td D =
    kp (e - z)/tameness``, and a step of the error by Delta gives a derivative kick
    ``kp Delta/tameness`` decaying with the time constant ``a``.

    *Clamping* (conditional integration): the integrator is held (rate 0) while the
    output is saturated (``unlimited > L`` or ``< -L``) and its rate would drive
    ``unlimited`` further into that saturation; otherwise it integrates normally.
    While saturated with a fixed error the integral therefore stays where it was.

    *Back-calculation*: ``integral' = (kp/ti) e + (output - unlimited)/T_t``. While
    saturated high, ``integral`` relaxes with time constant T_t towards
    ``L - kp e - kp td D + (kp/ti) T_t e``, so it stays bounded:
    ``|integral(t)| <= max(|integral0|, L + |kp| (1 + T_t/ti) E + Dmax)``, with E the
    largest ``|e|`` and Dmax the largest ``|derivative|`` seen so far. Under a constant
    error it settles at exactly ``L - kp e (1 - T_t/ti)`` (sign mirrored when
    saturated low).
    """
    return _pid(kp, ti, td, tameness, anti_windup, limit, tracking_time, integral0, filter0,
                name)


def _pid(kp: float | str, ti: float | str | None, td: float | str, tameness: float | str,
         anti_windup: str | None, limit: float | str | None,
         tracking_time: float | str | None, integral0: float | str, filter0: float | str,
         name: str, extra: str = "", inputs: tuple[str, ...] = ()) -> BondGraph:
    """:func:`pid` with ``extra`` added before the limit and more declared ``inputs``."""
    where = f"{name}"
    gain = quantity(kp, f"{where}: kp")
    if gain == 0:
        raise ModelError("must be non-zero (the 20-sim form multiplies every action by kp)",
                         f"{where}: kp")
    integral_time = _disabled_time(ti, f"{where}: ti")
    derivative_time = quantity(td, f"{where}: td", "s", non_negative=True)
    if anti_windup not in ANTI_WINDUP:
        raise ModelError(f"must be None, 'clamping' or 'back_calculation', got {anti_windup!r}",
                         f"{where}: anti_windup")
    bound = None if limit is None else quantity(limit, f"{where}: limit", positive=True)
    if anti_windup is not None and bound is None:
        raise ModelError("anti-windup acts on a saturated output: give 'limit' too",
                         f"{where}: anti_windup")
    if anti_windup is not None and integral_time is None:
        raise ModelError("anti-windup needs an integral action: give a finite 'ti'",
                         f"{where}: anti_windup")
    if tracking_time is not None and anti_windup != "back_calculation":
        raise ModelError("is used by anti_windup='back_calculation' only",
                         f"{where}: tracking_time")

    block = BondGraph(name)
    block.declare_input("error")
    for extra_input in inputs:
        block.declare_input(extra_input)
    block.parameter("kp", gain)
    block.parameter("integral0", quantity(integral0, f"{where}: integral0"))
    block.parameter("filter0", quantity(filter0, f"{where}: filter0"))
    if derivative_time > 0:
        block.parameter("td", derivative_time, minimum=0)
        block.parameter("tameness", quantity(tameness, f"{where}: tameness", "", positive=True),
                        minimum=0)
    if bound is not None:
        block.parameter("limit", bound, minimum=0)
    tracking = None
    if integral_time is not None:
        block.parameter("ti", integral_time, minimum=0)
        if anti_windup == "back_calculation":
            if tracking_time is None:
                tracking = (math.sqrt(integral_time * derivative_time) if derivative_time > 0
                            else integral_time)
            else:
                tracking = quantity(tracking_time, f"{where}: tracking_time", "s",
                                    positive=True)
            block.parameter("tracking_time", tracking, minimum=0)
    add_pid_actions(block, integral=integral_time is not None, derivative=derivative_time > 0,
                    limited=bound is not None, anti_windup=anti_windup, extra=extra)
    return block


def add_pid_actions(block: BondGraph, *, integral: bool, derivative: bool, limited: bool,
                    anti_windup: str | None, extra: str = "") -> None:
    """The 20-sim PID's actions in ``block``, on names the block already defines.

    ``block`` declares the input ``error`` and defines ``kp``, ``integral0``, ``filter0``
    and, as enabled, ``ti``, ``td``, ``tameness``, ``limit``, ``tracking_time`` (as
    parameters or as signals, e.g. gains scheduled on a measurement); this adds the
    signals and states of :func:`pid`.

    Parameters
    ----------
    block
        The block being built.
    integral, derivative, limited
        Whether it has an integral action, a derivative action, an output limit.
    anti_windup
        ``None``, ``"clamping"`` or ``"back_calculation"`` (which uses ``tracking_time``).
    extra
        An expression added to the sum of the actions before the limit (output units),
        e.g. ``" + feedforward"`` or ``" - feedback"``; empty for none.
    """
    block.signal("proportional", "kp*error")
    if derivative:
        block.integrator("filtered_error", "(error - filtered_error)/(tameness*td)", "filter0")
        block.signal("derivative", "kp*(error - filtered_error)/tameness")
    else:
        block.signal("derivative", 0.0)
    block.signal("unlimited", f"proportional + integral + derivative{extra}")
    block.signal("output", "clip(unlimited, -limit, limit)" if limited else "unlimited")
    if not integral:
        block.signal("integral", "integral0")
        return
    block.signal("integral_rate", "kp/ti*error")
    if anti_windup is None:
        rate = "integral_rate"
    elif anti_windup == "clamping":
        block.signal("frozen", "max(sign(unlimited - limit), 0)*max(sign(integral_rate), 0)"
                               " + max(sign(-limit - unlimited), 0)*max(sign(-integral_rate), 0)")
        rate = "integral_rate*(1 - frozen)"
    else:
        rate = "integral_rate + (output - unlimited)/tracking_time"
    block.integrator("integral", rate, "integral0")


# ------------------------------------------------------------------- limiter
def limiter(lower: float | str, upper: float | str, name: str = "Limiter") -> BondGraph:
    """A saturation: ``output = clip(u, lower, upper)``.

    Parameters
    ----------
    lower, upper
        Bounds (units of the input, any), ``lower < upper``.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``u`` and parameters ``lower``, ``upper``.

    Signals
    -------
    ``output``: the limited input; ``saturated``: +1 above ``upper``, -1 below
    ``lower``, else 0.
    """
    low = quantity(lower, f"{name}: lower")
    high = quantity(upper, f"{name}: upper")
    if not low < high:
        raise ModelError(f"must exceed lower ({low:g}), got {high:g}", f"{name}: upper")
    block = BondGraph(name)
    block.declare_input("u")
    block.parameter("lower", low)
    block.parameter("upper", high)
    block.signal("output", "clip(u, lower, upper)")
    block.signal("saturated", "max(sign(u - upper), 0) - max(sign(lower - u), 0)")
    return block


# ------------------------------------------------------- current-limited amplifier
def soft_minimum(a: str, b: str, width: str) -> str:
    """Expression of a C1 minimum of ``a`` and ``b``, rounded over ``|a - b| < width``.

    ``min(a, b) - (width - min(|a - b|, width))^2/(4 width)``: exactly ``min(a, b)``
    where ``|a - b| >= width`` (so an equilibrium away from the corner is that of the
    plain min), below it by ``width/4`` at ``a = b``, with a continuous slope.

    Parameters
    ----------
    a, b
        Expressions (text) of the two values, in one unit.
    width
        Expression of the width of the rounded band, in the unit of ``a`` and ``b``.

    Returns
    -------
    str
        The expression of the soft minimum.
    """
    return (f"(min({a}, {b}) - (({width}) - min(abs(({a}) - ({b})), {width}))^2"
            f"/(4*({width})))")


def soft_maximum(a: str, b: str, width: str) -> str:
    """Expression of the C1 maximum of ``a`` and ``b``: ``-soft_minimum(-a, -b)``.

    Parameters
    ----------
    a, b
        Expressions (text) of the two values, in one unit.
    width
        Expression of the width of the rounded band, in the unit of ``a`` and ``b``.

    Returns
    -------
    str
        The expression of the soft maximum.
    """
    return f"(-{soft_minimum(f'-({a})', f'-({b})', width)})"


def current_limiter(current_limit: float | str, resistance: float | str,
                    inductance: float | str, loop_time: float | str = 1e-3,
                    smoothing: float | str = 0.1,
                    name: str = "CurrentLimiter") -> BondGraph:
    """A current-limited amplifier: a voltage command folded back at the current limit.

    It passes the command, folding it back so that the motor current stays within
    ``+-current_limit``.

    Parameters
    ----------
    current_limit
        I_max (A), positive.
    resistance, inductance
        The armature's R_a (ohm) and L_a (H) the amplifier's current loop is tuned to.
    loop_time
        tau_c (s), the time constant of the inner current loop, positive.
    smoothing
        Width w (V) over which the fold-back is rounded, positive (the regularised
        saturation).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with declared inputs ``command`` (V, the voltage asked for),
        ``current`` (A, the armature current) and ``back_emf`` (V, K omega) and
        parameters ``current_limit``, ``resistance``, ``inductance``, ``loop_time``,
        ``smoothing``.

    Signals
    -------
    ``upper``, ``lower`` (V): the fold-back bounds; ``output`` (V): the voltage applied;
    ``limiting``: +1 while the command exceeds ``upper``, -1 while it is below
    ``lower``, else 0.

    Notes
    -----
    *Model.* An amplifier with an inner current loop that feeds forward the armature
    resistance and back-EMF: its output is ``u = clip(u_cmd, lower, upper)`` with
    ``upper = K omega + R_a I_max + (L_a/tau_c)(I_max - i)`` and
    ``lower = K omega - R_a I_max - (L_a/tau_c)(I_max + i)``. While the upper bound is
    applied the armature equation ``L_a i' = u - R_a i - K omega`` becomes
    ``i' = -(R_a/L_a + 1/tau_c)(i - I_max)``: the current settles at the limit with the
    time constant ``1/(R_a/L_a + 1/tau_c)`` (<= tau_c) and never exceeds it. Below the
    bounds the command passes unchanged.

    *Regularisation.* The clip is a C1 saturation (:func:`soft_minimum`,
    :func:`soft_maximum`), rounded over a band ``w`` and exact outside it: the command
    passes exactly while ``lower + w <= u_cmd <= upper - w`` (so the static start of a
    scenario is the same as without the limiter) and the bound exactly while the
    command is beyond it by ``w``. In the band the steady current lies in
    ``I_max - w/(R_a + L_a/tau_c) <= i <= I_max``. The bounds are ``2 I_max (R_a +
    L_a/tau_c)`` apart; keep that well above ``2 w``.
    """
    where = f"{name}"
    block = BondGraph(name)
    block.declare_input("command")
    block.declare_input("current")
    block.declare_input("back_emf")
    block.parameter("current_limit", quantity(current_limit, f"{where}: current_limit", "A",
                                              positive=True), minimum=0)
    block.parameter("resistance", quantity(resistance, f"{where}: resistance", "ohm",
                                           positive=True), minimum=0)
    block.parameter("inductance", quantity(inductance, f"{where}: inductance", "H",
                                           positive=True), minimum=0)
    block.parameter("loop_time", quantity(loop_time, f"{where}: loop_time", "s",
                                          positive=True), minimum=0)
    block.parameter("smoothing", quantity(smoothing, f"{where}: smoothing", "V",
                                          positive=True), minimum=0)
    block.signal("upper", "back_emf + resistance*current_limit"
                          " + inductance/loop_time*(current_limit - current)")
    block.signal("lower", "back_emf - resistance*current_limit"
                          " - inductance/loop_time*(current_limit + current)")
    block.signal("output", soft_maximum(soft_minimum("command", "upper", "smoothing"),
                                        "lower", "smoothing"))
    block.signal("limiting", "max(sign(command - upper), 0) - max(sign(lower - command), 0)")
    return block
