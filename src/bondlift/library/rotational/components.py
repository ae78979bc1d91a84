"""Transmissions between rotational and translational ports: gearbox, lead screw, rack
and pinion, each ideal or with direction-dependent losses (:class:`Efficiency`).

Transmissions are ideal transformers (TF, ``e1 = m e2``, ``f2 = m f1``; port 1 is the
bond pointing into the TF): they store and dissipate nothing, so the power at their two
ports is equal at every instant. Given an :class:`Efficiency`, a gearbox or lead screw
adds friction whose loss depends on the direction of power flow (forward and
back-driving efficiencies, self-locking when ``eta_b <= 0``); see
:func:`lossy_transformer`.

Sign convention of the lift (``paper-notes.md`` section 5): positive motor voltage,
current, torque and speed raise the platform. The motor itself is symmetric; the
assembly chooses the direction with the lead screw's ``hand``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError, UnitError
from bondlift.library.parameters import DEFAULT_LOAD_TIME, quantity
from bondlift.units import parsed_quantity

_ANGLE_UNITS = ("radian", "revolution", "turn", "degree", "arcminute", "arcsecond", "grade")


def _length_per_turn(value: float | str, where: str) -> float:
    """A lead in metres per turn: ``0.005``, ``"5 mm"`` or ``"5 mm/turn"``.

    pint treats angles as dimensionless, so ``"5 mm/turn"`` in base units would be
    metres per *radian*; a value written with an angle unit is converted to m/turn.
    """
    if isinstance(value, str) and not isinstance(value, bool):
        parsed: Any
        try:  # screened: pint evaluates powers exactly ('5 mm**9**9' would never end)
            parsed = parsed_quantity(value, where)
        except UnitError:
            parsed = None
        units = getattr(parsed, "units", None)
        names = [str(unit) for unit in getattr(units, "_units", {})]
        if parsed is not None and any(name in _ANGLE_UNITS for name in names):
            try:
                number = float(parsed.to("m/turn").magnitude)
            except Exception:
                raise UnitError(f"{value!r} is not a length per turn (e.g. '5 mm' or "
                                "'5 mm/turn')", where) from None
            return quantity(number, where, positive=True)
    return quantity(value, where, "m", positive=True)


DEFAULT_TRANSITION_FLOW = 0.01
"""Input flow (rad/s, or m/s for a translational input) over which a lossy transmission
passes from its back-driving to its motoring efficiency (see :func:`lossy_transformer`)."""


@dataclass(frozen=True)
class Efficiency:
    """Losses of a transmission.

    For :func:`gearbox`, :func:`lead_screw` and :func:`lossy_transformer`.

    Attributes
    ----------
    forward
        eta_f, output power / input power while motoring (power flows from the input to
        the output port), 0 < eta_f <= 1.
    back
        eta_b, input-side power / output-side power while back-driven (power flows from
        the output to the input port), -1 <= eta_b <= 1; ``eta_b <= 0`` is self-locking:
        the output load cannot drive the input, and moving it backwards needs input
        torque in the direction of motion.
    transition_flow
        Input flow (rad/s or m/s) over which the regime passes from back-driving to
        motoring (the regularisation scale), positive.
    load_time
        Time constant (s) of the lag with which the friction follows the output effort,
        positive.
    load0
        Initial output effort of that lag (N m or N): the static load of a scenario that
        starts at rest, so that the lag starts in equilibrium.
    """

    forward: float | str = 1.0
    back: float | str = 1.0
    transition_flow: float | str = DEFAULT_TRANSITION_FLOW
    load_time: float | str = DEFAULT_LOAD_TIME
    load0: float | str = 0.0


def _transmission(name: str, first: str, second: str, modulus: str, description: str,
                  signals: tuple[str, str, str, str],
                  efficiency: Efficiency | None = None) -> BondGraph:
    """Two 1-junction ports joined by a TF ``first -> transmission -> second``, and with
    ``efficiency`` the friction R of :func:`lossy_transformer` on the ``first`` junction.

    ``signals`` names the first port's flow, the second port's flow, the first port's
    effort and the second port's effort.
    """
    component = BondGraph(name)
    component.add(first, "1", f"port {first}")
    component.add("transmission", "TF", description, modulus=modulus)
    component.add(second, "1", f"port {second}")
    component.connect(first, "transmission")
    component.connect("transmission", second)
    component.expose(first, first)
    component.expose(second, second)
    first_effort = "transmission.e1"
    if efficiency is not None:
        _add_friction(component, first, modulus, efficiency)
        first_effort = "transmission.e1 + friction.e"
    for signal, variable in zip(signals, (f"{first}.f", f"{second}.f", first_effort,
                                          "transmission.e2"), strict=True):
        component.signal(signal, variable)
    return component


def _add_friction(component: BondGraph, first: str, modulus: str,
                  efficiency: Efficiency) -> None:
    """The power-flow dependent friction of :func:`lossy_transformer` (see its Notes)."""
    where = component.name
    eta_f = quantity(efficiency.forward, f"{where}: forward_efficiency", "", positive=True)
    if eta_f > 1:
        raise ModelError(f"must lie in 0 < eta_f <= 1, got {eta_f:g}",
                         f"{where}: forward_efficiency")
    eta_b = quantity(efficiency.back, f"{where}: back_efficiency", "")
    if not -1 <= eta_b <= 1:
        raise ModelError(f"must lie in -1 <= eta_b <= 1 (<= 0: self-locking), got {eta_b:g}",
                         f"{where}: back_efficiency")
    component.parameter("forward_efficiency", eta_f, minimum=0)
    component.parameter("back_efficiency", eta_b, minimum=-1, strict=False)
    component.parameter("transition_flow", quantity(efficiency.transition_flow,
                                                    f"{where}: transition_flow",
                                                    positive=True), minimum=0)
    component.parameter("load_time", quantity(efficiency.load_time, f"{where}: load_time",
                                              "s", positive=True), minimum=0)
    component.parameter("load0", quantity(efficiency.load0, f"{where}: load0"))
    component.integrator("load", "(transmission.e2 - load)/load_time", "load0")
    component.signal("ideal_input_effort", f"({modulus})*load")
    component.signal("forward_loss", "1/forward_efficiency - 1")
    component.signal("back_loss", "1 - back_efficiency")
    component.add("friction", "R", "transmission friction (depends on the power flow)",
                  effort="tanh(f/transition_flow)*((forward_loss + back_loss)/2"
                         "*abs(ideal_input_effort) + (forward_loss - back_loss)/2"
                         "*tanh(f/transition_flow)*ideal_input_effort)")
    component.connect(first, "friction")
    component.signal("regime", f"sign(ideal_input_effort)*tanh({first}.f/transition_flow)")
    component.signal("loss_power", "friction.power")


def lossy_transformer(modulus: float | str, efficiency: Efficiency | None = None,
                      name: str = "LossyTransformer") -> BondGraph:
    """A transformer with friction whose loss depends on the direction of power flow.

    Parameters
    ----------
    modulus
        m (output flow per input flow, e.g. m/rad or dimensionless), non-zero.
    efficiency
        Forward and back-driving efficiencies and the regularisation (default: 100 %
        both ways, i.e. a TF plus a friction element that dissipates nothing).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``modulus``, ``forward_efficiency``,
        ``back_efficiency``, ``transition_flow`` (units of the input flow), ``load_time``
        (s) and ``load0`` (units of the output effort).

    States
    ------
    ``load``: the output effort seen by the friction, lagged by ``load_time`` (units of
    the output effort).

    Ports
    -----
    ``input``: 1-junction, flow f_in, effort e_in. ``output``: 1-junction, flow
    ``f_out = m f_in``, effort e_out.

    Signals
    -------
    ``input_flow``, ``output_flow``, ``input_effort``, ``output_effort`` (positive when
    power flows from input to output, as for :func:`gearbox`), ``loss_power`` (W, >= 0),
    ``regime`` (+1 motoring, -1 back-driven, in between while switching or at rest).

    Notes
    -----
    *Model.* The kinematics are those of an ideal TF, ``f_out = m f_in``. The efforts obey
    ``e_in = m e_out / eta_f`` while motoring (power flows input to output: output power
    = eta_f x input power) and ``e_in = eta_b m e_out`` while back-driven (input-side
    power = eta_b x output-side power). With ``eta_b <= 0`` (self-locking) a load on the
    output cannot turn the input; driving it backwards takes input effort in the
    direction of motion, ``|eta_b| |m e_out|``.

    *Bond graph.* ``input -> TF(m) -> output`` with an R on the input 1-junction (flow
    f_in) whose effort is the friction ``e_R = e_in - m e_out``:
    ``e_R = t (mu_f + mu_b)/2 |E| + t^2 (mu_f - mu_b)/2 E``, with ``E = m load``, ``mu_f =
    1/eta_f - 1``, ``mu_b = 1 - eta_b`` and ``t = tanh(f_in/transition_flow)``. For
    ``|f_in| >> transition_flow`` this is ``mu_f E`` when ``E f_in > 0`` (motoring) and
    ``-mu_b E`` when ``E f_in < 0`` (back-driven): the two efficiencies above. The
    switch between them is regularised by the tanh of the *input flow* (the relative
    sliding velocity of the teeth or thread) on the scale ``transition_flow``, and the
    friction vanishes at rest; ``e_R f_in >= min(mu_f, mu_b) |E f_in t| >= 0``, so the
    element only dissipates.

    *Causality.* The friction reads the output effort through the state ``load``, a lag
    ``load' = (e_out - load)/load_time``, not the instantaneous ``e_out``. The R is
    therefore a function of states (resistance causality on the input junction) and
    the TF keeps whatever causality the rest of the graph gives it: an inertia rigidly
    coupled through the transmission (a motor rotor driving a slider) stays in
    derivative causality and the compiler still eliminates it, because the state rates
    remain linear in its unknown effort (the lag's rate is linear in ``e_out``). The
    lag also keeps the effective inertia of such a coupling at its ideal value over
    times shorter than ``load_time``: a friction reading the instantaneous effort would
    add ``(c - 1) m^2 M`` to the input-side inertia (c = e_in/(m e_out), M the output
    inertia), which is negative for a self-locking screw (c = eta_b <= 0) with a large
    reflected load, and the regularised model then chatters (on the paper-2stage lift,
    lowering through a self-locking screw hunts with a 1 ms lag and moves smoothly with
    30 ms). So the friction follows the quasi-static load: give ``load_time`` longer
    than the inertial transients and shorter than a move (default 30 ms), and ``load0``
    the static output effort of a start at rest.

    *Limits of the regularisation.* At rest the friction is zero, so holding a load
    takes the ideal input effort ``m e_out``; a self-locking transmission with no input
    effort creeps backwards at an input flow of the order of ``transition_flow``
    instead of sticking (``t`` solves ``t (mu_f + mu_b)/2 - t^2 (mu_f - mu_b)/2 = 1``).
    """
    m = quantity(modulus, f"{name}: modulus")
    if m == 0:
        raise ModelError("must be non-zero", f"{name}: modulus")
    component = _transmission(name, "input", "output", "modulus", "lossy transformer",
                              ("input_flow", "output_flow", "input_effort", "output_effort"),
                              efficiency or Efficiency())
    component.parameter("modulus", m)
    return component


def gearbox(ratio: float | str, name: str = "Gearbox",
            efficiency: Efficiency | None = None) -> BondGraph:
    """A gearbox: output speed = input speed / ratio; ideal, or lossy with ``efficiency``.

    Parameters
    ----------
    ratio
        Gear ratio N_g, input (motor) turns per output turn (dimensionless), positive.
    name
        Component name.
    efficiency
        ``None`` for an ideal gearbox; else its losses (:class:`Efficiency`, usually with
        ``forward == back``, the tooth efficiency both ways), modelled as in
        :func:`lossy_transformer` (``transition_flow`` in rad/s at the input).

    Returns
    -------
    BondGraph
        A component with the parameter ``ratio`` (and, when lossy, those of
        :func:`lossy_transformer` except ``modulus``).

    Ports
    -----
    ``input``: angular-velocity port (1-junction), omega_in (rad/s), torque (N m).
    ``output``: angular-velocity port (1-junction), omega_out = omega_in / N_g (rad/s).

    Signals
    -------
    ``input_speed``, ``output_speed`` (rad/s); ``input_torque``, ``output_torque``
    (N m, positive when power flows from input to output; output = N_g * input when
    ideal); when lossy also ``loss_power`` (W) and ``regime``.

    Notes
    -----
    A TF ``input -> transmission -> output`` with modulus 1/N_g: ``f2 = f1 / N_g``,
    ``e1 = e2 / N_g``. Ideal: ``input_torque*input_speed ==
    output_torque*output_speed``.
    """
    n = quantity(ratio, f"{name}: ratio", "", positive=True)
    box = _transmission(name, "input", "output", "1/ratio", "gear ratio",
                        ("input_speed", "output_speed", "input_torque", "output_torque"),
                        efficiency)
    box.parameter("ratio", n, minimum=0)
    return box


def lead_screw(lead: float | str, hand: str = "right", name: str = "LeadScrew",
               efficiency: Efficiency | None = None) -> BondGraph:
    """A lead screw: rotation of the screw to translation of the nut; ideal or lossy.

    Parameters
    ----------
    lead
        Lead l_s, nut travel per screw turn (m/turn), positive: ``0.005``, ``"5 mm"``
        or ``"5 mm/turn"``.
    hand
        ``"right"``: positive screw speed moves the nut in its positive direction,
        ``v = l_s/(2 pi) omega``; ``"left"``: ``v = -l_s/(2 pi) omega``.
    name
        Component name.
    efficiency
        ``None`` for an ideal screw; else its thread losses (:class:`Efficiency`:
        ``forward`` while the shaft drives the nut, ``back`` while the load drives the
        shaft, ``back <= 0`` self-locking), modelled as in :func:`lossy_transformer`
        (``transition_flow`` in rad/s of the screw).

    Returns
    -------
    BondGraph
        A component with the parameter ``lead`` (m per turn) (and, when lossy, those of
        :func:`lossy_transformer` except ``modulus``).

    Ports
    -----
    ``shaft``: angular-velocity port (1-junction), omega (rad/s), torque (N m).
    ``nut``: velocity port (1-junction), v (m/s), force (N).

    Signals
    -------
    ``speed`` (rad/s), ``velocity`` (m/s), ``torque`` (N m) and ``force`` (N),
    positive when power flows from the shaft to the nut; when lossy also
    ``loss_power`` (W) and ``regime``.

    Notes
    -----
    A TF ``shaft -> transmission -> nut`` with modulus ``m = +-l_s/(2 pi)`` (m/rad):
    ``v = m omega``, ``torque = m force`` when ideal (no thread friction).
    """
    where = f"{name}"
    pitch = _length_per_turn(lead, f"{where}: lead")
    if hand not in ("right", "left"):
        raise ModelError(f"must be 'right' or 'left', got {hand!r}", f"{where}: hand")
    sign = "" if hand == "right" else "-"
    screw = _transmission(name, "shaft", "nut", f"{sign}lead/(2*pi)",
                          f"{hand}-hand lead screw", ("speed", "velocity", "torque", "force"),
                          efficiency)
    screw.parameter("lead", pitch, minimum=0)
    return screw


def rack_and_pinion(radius: float | str, name: str = "RackAndPinion") -> BondGraph:
    """An ideal rack and pinion: pinion rotation to rack translation, ``v = r omega``.

    Parameters
    ----------
    radius
        Pitch radius r of the pinion (m), positive.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``radius``.

    Ports
    -----
    ``shaft``: angular-velocity port (1-junction) of the pinion, omega (rad/s),
    torque (N m).
    ``rack``: velocity port (1-junction) of the rack, v = r omega (m/s), force (N).

    Signals
    -------
    ``speed`` (rad/s), ``velocity`` (m/s), ``torque`` (N m), ``force`` (N); torque =
    r force.
    """
    r = quantity(radius, f"{name}: radius", "m", positive=True)
    rack = _transmission(name, "shaft", "rack", "radius", "pinion radius",
                         ("speed", "velocity", "torque", "force"))
    rack.parameter("radius", r, minimum=0)
    return rack
