"""The lift file: a scissor lift, its drive, its controller and a scenario, as YAML.

.. code-block:: yaml

    scissor_lift:
      name: paper-2stage
      description: free text            # optional
      sources: [where the numbers come from]   # optional
      application: lifting_table        # lifting_table (default) | mewp | other
      stages: 2
      gravity: 9.81 m/s^2               # default 9.80665
      link: {length: 4 m, mass: 45 kg}  # inertia: default m L^2 / 12 about the centre
      platform: {mass: 550 kg}          # platform + payload; load_position: default L/2
      slider: {mass: 15 kg, friction: 0 N*s/m}
      joints: {stiffness: 1e8 N/m, damping: 5e4 N*s/m}
      drive:
        type: motor                     # or: force (then force: "EXPRESSION of t", N)
        motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
                rotor_inertia: 5e-4 kg*m^2, viscous_friction: 1e-4 N*m*s/rad,
                rated_torque: 2.9 N*m, rated_speed: 2200 rpm, max_speed: 3000 rpm}  # optional
        gear_ratio: 10                  # motor turns per screw turn
        screw_lead: 10 mm               # slider travel per screw turn
        current_limit: 40 A             # optional: current-limited amplifier
        gear_efficiency: 0.95           # optional, both ways; default 1
        screw_efficiency: 0.4           # optional, motoring; default 1
        screw_back_efficiency: -0.2     # optional, back-driving (<= 0 self-locking); default 1
      controller: {kp: 200 V/m, ti: 5 s, td: 0.5 s, tameness: 0.1, voltage_limit: 48 V,
                   anti_windup: false}  # false | clamping | back_calculation
    scenario:
      initial_height: 5 m
      target_height: 6 m
      reference: step                   # step | ramp | scurve
      max_speed: 0.1 m/s                # ramp and scurve
      max_acceleration: 0.05 m/s^2      # scurve
      duration: 30 s
      output_step: 0.01 s
      formulation: parasitic            # parasitic | exact

Every quantity is a plain number (taken as SI) or a string with units (``"0.5 mH"``);
inside bondlift all of them are floats in SI base units. Errors name the key path
(``scissor_lift.link.length``) and say what to write instead.

Ready-made lifts live in :data:`PRESETS` (YAML files in ``bondlift/presets``).
"""

from __future__ import annotations

import copy
import difflib
import math
import numbers
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, fields
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from bondlift.core.expressions import names_in, parse_expression
from bondlift.errors import BondliftError, ModelError
from bondlift.io.files import atomic_write
from bondlift.units import STANDARD_GRAVITY, is_quantity_text, to_si

DEFAULT_FORMULATION = "exact"
"""Formulation of the pin joints used when a scenario does not name one."""

FORMULATIONS = ("parasitic", "exact")
REFERENCES = ("step", "ramp", "scurve")
DRIVE_TYPES = ("motor", "force")
APPLICATIONS = ("lifting_table", "mewp", "other")
DEFAULT_APPLICATION = "lifting_table"
ANTI_WINDUP = ("clamping", "back_calculation")
DEFAULT_TAMENESS = 0.1

# Every leaf of the file: full key path -> (pint unit or None for non-quantities, example).
# The order is the order of the file; sections are the prefixes of these paths.
_SCHEMA: dict[str, tuple[str | None, str]] = {
    "scissor_lift.name": (None, "my-lift"),
    "scissor_lift.description": (None, "free text"),
    "scissor_lift.sources": (None, "['data sheet X', 'assumption: ...']"),
    "scissor_lift.application": (None, DEFAULT_APPLICATION),
    "scissor_lift.stages": (None, "2"),
    "scissor_lift.gravity": ("m/s^2", "9.81 m/s^2"),
    "scissor_lift.link.length": ("m", "4 m"),
    "scissor_lift.link.mass": ("kg", "45 kg"),
    "scissor_lift.link.inertia": ("kg*m^2", "60 kg*m^2"),
    "scissor_lift.platform.mass": ("kg", "550 kg"),
    "scissor_lift.platform.load_position": ("m", "2 m"),
    "scissor_lift.slider.mass": ("kg", "15 kg"),
    "scissor_lift.slider.friction": ("N*s/m", "0 N*s/m"),
    "scissor_lift.joints.stiffness": ("N/m", "1e8 N/m"),
    "scissor_lift.joints.damping": ("N*s/m", "5e4 N*s/m"),
    "scissor_lift.drive.type": (None, "motor"),
    "scissor_lift.drive.motor.resistance": ("ohm", "0.1 ohm"),
    "scissor_lift.drive.motor.inductance": ("H", "0.5 mH"),
    "scissor_lift.drive.motor.torque_constant": ("N*m/A", "0.2 N*m/A"),
    "scissor_lift.drive.motor.rotor_inertia": ("kg*m^2", "5e-4 kg*m^2"),
    "scissor_lift.drive.motor.viscous_friction": ("N*m*s/rad", "1e-4 N*m*s/rad"),
    "scissor_lift.drive.motor.rated_torque": ("N*m", "2.9 N*m"),
    "scissor_lift.drive.motor.rated_speed": ("rad/s", "2200 rpm"),
    "scissor_lift.drive.motor.max_speed": ("rad/s", "3000 rpm"),
    "scissor_lift.drive.gear_ratio": ("dimensionless", "10"),
    "scissor_lift.drive.screw_lead": ("m", "10 mm"),
    "scissor_lift.drive.current_limit": ("A", "40 A"),
    "scissor_lift.drive.gear_efficiency": ("dimensionless", "0.95"),
    "scissor_lift.drive.screw_efficiency": ("dimensionless", "0.4"),
    "scissor_lift.drive.screw_back_efficiency": ("dimensionless", "-0.2"),
    "scissor_lift.drive.force": (None, "'-2e4*step(1)'"),
    "scissor_lift.controller.kp": ("V/m", "200 V/m"),
    "scissor_lift.controller.ti": ("s", "5 s"),
    "scissor_lift.controller.td": ("s", "0.5 s"),
    "scissor_lift.controller.tameness": ("dimensionless", "0.1"),
    "scissor_lift.controller.voltage_limit": ("V", "48 V"),
    "scissor_lift.controller.anti_windup": (None, "clamping"),
    "scenario.initial_height": ("m", "5 m"),
    "scenario.target_height": ("m", "6 m"),
    "scenario.reference": (None, "step"),
    "scenario.max_speed": ("m/s", "0.1 m/s"),
    "scenario.max_acceleration": ("m/s^2", "0.05 m/s^2"),
    "scenario.duration": ("s", "30 s"),
    "scenario.output_step": ("s", "0.01 s"),
    "scenario.formulation": (None, DEFAULT_FORMULATION),
}

ALIASES: dict[str, str] = {
    "link_length": "link.length",
    "link_mass": "link.mass",
    "platform_mass": "platform.mass",
    "stages": "stages",
}
"""Short override names accepted by :func:`with_overrides` (design sweeps)."""


# ------------------------------------------------------------------ the specification
@dataclass(frozen=True)
class LinkSpec:
    """One link of the scissor (all 2 n links are equal).

    Attributes
    ----------
    length
        Pin-to-pin length L (m).
    mass
        Mass m (kg).
    inertia
        Moment of inertia about the centre J_G (kg m^2); ``None`` for the uniform rod
        value m L^2 / 12 (see :attr:`centroidal_inertia`).
    """

    length: float
    mass: float
    inertia: float | None = None

    @property
    def centroidal_inertia(self) -> float:
        """J_G (kg m^2): :attr:`inertia`, or m L^2 / 12 when it is not given."""
        if self.inertia is not None:
            return self.inertia
        return self.mass * self.length**2 / 12.0


@dataclass(frozen=True)
class PlatformSpec:
    """The platform.

    Attributes
    ----------
    mass
        Platform plus payload M_p (kg).
    load_position
        Horizontal distance a (m) of the centre of mass of platform plus payload from the
        top pin towards the roller, fixed to the platform, in 0 <= a <= L; ``None`` for
        the default L / 2 (half the link length).
    """

    mass: float
    load_position: float | None = None


@dataclass(frozen=True)
class SliderSpec:
    """The base slider (driven along x).

    Attributes
    ----------
    mass
        Slider mass m_s (kg).
    friction
        Viscous friction on its guide (N s/m), default 0.
    """

    mass: float
    friction: float = 0.0


@dataclass(frozen=True)
class JointSpec:
    """Parasitic compliance closing every revolute joint, per axis.

    Attributes
    ----------
    stiffness
        Pin stiffness k (N/m).
    damping
        Pin damping c (N s/m).
    """

    stiffness: float
    damping: float


@dataclass(frozen=True)
class MotorSpec:
    """A permanent-magnet DC motor.

    Attributes
    ----------
    resistance
        Armature resistance R_a (ohm).
    inductance
        Armature inductance L_a (H).
    torque_constant
        Torque (and back-EMF) constant K (N m/A = V s/rad).
    rotor_inertia
        Rotor inertia J_m (kg m^2).
    viscous_friction
        Rotor viscous friction b_m (N m s/rad), default 0.
    rated_torque
        Continuous (rated) torque (N m), or ``None``; for the rating checks only.
    rated_speed
        Rated speed (rad/s; the file accepts rpm), or ``None``; for the rating checks.
    max_speed
        Highest permissible speed (rad/s), or ``None``; for the rating checks.
    """

    resistance: float
    inductance: float
    torque_constant: float
    rotor_inertia: float
    viscous_friction: float = 0.0
    rated_torque: float | None = None
    rated_speed: float | None = None
    max_speed: float | None = None


@dataclass(frozen=True)
class DriveSpec:
    """What moves the slider.

    Attributes
    ----------
    type
        ``"motor"`` (DC motor, gearbox and lead screw, driven by the controller) or
        ``"force"`` (a prescribed force on the slider).
    motor
        The motor (``type == "motor"``), else ``None`` unless given.
    gear_ratio
        Gearbox ratio N_g, motor turns per screw turn (dimensionless).
    screw_lead
        Lead screw lead l_s, slider travel per screw turn (m).
    force
        Force on the slider (N, +x away from the fixed pin) as an expression of ``t``
        (``type == "force"``).
    current_limit
        Armature current limit I_max (A) of a current-limited amplifier between the
        controller and the motor, or ``None`` (no amplifier limit).
    gear_efficiency
        Gearbox efficiency, both ways, 0 < eta_g <= 1; ``None``: ideal (1).
    screw_efficiency
        Lead screw efficiency while the motor drives the load, 0 < eta_f <= 1; ``None``: 1.
    screw_back_efficiency
        Lead screw efficiency while the load drives the motor, -1 <= eta_b <= 1 (<= 0:
        self-locking); ``None``: 1. With both screw efficiencies ``None`` the screw is
        ideal.
    """

    type: str
    motor: MotorSpec | None = None
    gear_ratio: float | None = None
    screw_lead: float | None = None
    force: str | None = None
    current_limit: float | None = None
    gear_efficiency: float | None = None
    screw_efficiency: float | None = None
    screw_back_efficiency: float | None = None


@dataclass(frozen=True)
class ControllerSpec:
    """PID on the height error with a limiter (20-sim form, paper-notes s. 5).

    ``u = kp (e + (1/ti) integral(e) + td D)``, ``D = s / (1 + tameness td s) e``,
    ``|u| <= voltage_limit``.

    Attributes
    ----------
    kp
        Proportional gain (V/m).
    ti
        Integral time (s); ``None`` disables the integral action.
    td
        Derivative time (s); 0 disables the derivative action.
    tameness
        Derivative filter factor (dimensionless), default 0.1.
    voltage_limit
        Limiter on the motor voltage (V); ``None`` for no limit.
    anti_windup
        ``None`` (none), ``"clamping"`` or ``"back_calculation"``.
    """

    kp: float
    ti: float | None = None
    td: float = 0.0
    tameness: float = DEFAULT_TAMENESS
    voltage_limit: float | None = None
    anti_windup: str | None = None


@dataclass(frozen=True)
class ScenarioSpec:
    """A run: start at rest at one height, follow a reference to another.

    Attributes
    ----------
    initial_height
        Platform height at t = 0 (m), in static equilibrium.
    target_height
        Final platform height (m).
    reference
        ``"step"``, ``"ramp"`` (at ``max_speed``) or ``"scurve"`` (speed and
        acceleration limited).
    max_speed
        Reference speed limit (m/s) for ``ramp`` and ``scurve``, else ``None`` unless given.
    max_acceleration
        Reference acceleration limit (m/s^2) for ``scurve``.
    duration
        Simulated time (s).
    output_step
        Output interval (s), at most ``duration``.
    formulation
        Joint formulation, ``"parasitic"`` (pins with stiffness and damping) or
        ``"exact"``.
    """

    initial_height: float
    target_height: float
    reference: str
    max_speed: float | None
    max_acceleration: float | None
    duration: float
    output_step: float
    formulation: str = DEFAULT_FORMULATION


@dataclass(frozen=True)
class LiftSpec:
    """A whole lift file: the lift, its drive and controller, and one scenario.

    Attributes
    ----------
    name
        Name of the lift.
    stages
        Number of stages n (>= 1).
    gravity
        Gravitational acceleration g (m/s^2).
    link, platform, slider, joints
        The mechanism.
    drive
        The actuator.
    controller
        The height controller; required by a motor drive, ignored by a force drive.
    scenario
        The run.
    description
        Free text.
    sources
        Where the numbers come from.
    application
        ``"lifting_table"`` (default; EN 1570-1 applies), ``"mewp"`` (mobile elevating
        work platform) or ``"other"``.
    """

    name: str
    stages: int
    gravity: float
    link: LinkSpec
    platform: PlatformSpec
    slider: SliderSpec
    joints: JointSpec
    drive: DriveSpec
    controller: ControllerSpec | None
    scenario: ScenarioSpec
    description: str = ""
    sources: tuple[str, ...] = ()
    application: str = DEFAULT_APPLICATION

    @property
    def max_height(self) -> float:
        """n L (m): the platform height of the fully raised (singular) lift."""
        return self.stages * self.link.length


# ------------------------------------------------------------------ helpers
def _closest(key: str, allowed) -> str:
    close = difflib.get_close_matches(str(key), list(allowed), n=1)
    return f"; did you mean {close[0]!r}?" if close else f"; allowed: {', '.join(allowed)}"


def _children(prefix: str) -> list[str]:
    """The keys directly under section ``prefix`` ("" for the top level), in file order."""
    start = f"{prefix}." if prefix else ""
    names: list[str] = []
    for path in _SCHEMA:
        if path.startswith(start):
            name = path[len(start):].split(".", 1)[0]
            if name not in names:
                names.append(name)
    return names


def _section(data: Mapping, key: str, prefix: str, *, required: bool = True) -> dict | None:
    """``data[key]`` as a mapping whose keys are all known, or ``None`` if absent."""
    path = f"{prefix}.{key}" if prefix else key
    value = data.get(key)
    if value is None:
        if required:
            allowed = ", ".join(_children(path))
            raise ModelError(f"missing section; add '{key}:' with {allowed}", path)
        return None
    if not isinstance(value, Mapping):
        raise ModelError(f"expected a mapping (key: value), got {type(value).__name__} "
                         f"{value!r}", path)
    _check_keys(value, path)
    return dict(value)


def _check_keys(data: Mapping, prefix: str) -> None:
    allowed = _children(prefix)
    for key in data:
        if key not in allowed:
            path = f"{prefix}.{key}" if prefix else str(key)
            raise ModelError(f"unknown key {key!r}{_closest(key, allowed)}", path)


def _missing(path: str) -> ModelError:
    unit, example = _SCHEMA[path]
    key = path.rsplit(".", 1)[-1]
    what = f" (in {unit})" if unit and unit != "dimensionless" else ""
    return ModelError(f"missing required key{what}; add e.g. '{key}: {example}'", path)


def _plain(value: Any) -> Any:
    """Numbers of any kind (numpy included, or number text such as YAML's ``1e8``, which
    PyYAML reads as a string) as float; everything else unchanged."""
    if isinstance(value, numbers.Real) and not isinstance(value, bool | int | float):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value.strip())
        except ValueError:
            return value
    return value


def _quantity(data: Mapping, key: str, prefix: str, *, default: Any = ...,
              check: str = "") -> Any:
    """Read ``data[key]`` as an SI float.

    ``default`` absent (``...``) makes the key required; ``check`` is ``"positive"``,
    ``"nonnegative"`` or ``""``.
    """
    path = f"{prefix}.{key}"
    value = data.get(key)
    if value is None:
        if default is ...:
            raise _missing(path)
        return default
    unit = _SCHEMA[path][0]
    number = to_si(_plain(value), path, unit)
    shown = "" if unit == "dimensionless" else f" {unit}"
    if not math.isfinite(number):
        raise ModelError(f"must be a finite number, got {value!r}", path)
    if check == "positive" and not number > 0:
        raise ModelError(f"must be positive, got {number:g}{shown} (SI)", path)
    if check == "nonnegative" and number < 0:
        raise ModelError(f"must not be negative, got {number:g}{shown} (SI)", path)
    return number


def _choice(data: Mapping, key: str, prefix: str, choices, default: Any = ...) -> str:
    path = f"{prefix}.{key}"
    value = data.get(key)
    if value is None:
        if default is ...:
            raise _missing(path)
        return default
    if value not in choices:
        close = difflib.get_close_matches(str(value), list(choices), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ModelError(f"must be one of {' | '.join(choices)}, got {value!r}{hint}", path)
    return str(value)


# ------------------------------------------------------------------ parsing
def parse_lift(text: str, source: str = "") -> LiftSpec:
    """Parse lift-file text (see the module docstring).

    Parameters
    ----------
    text
        The YAML text.
    source
        File name or label; when given, it is put in front of the location of errors.

    Returns
    -------
    LiftSpec
        The validated lift, all numbers SI.

    Raises
    ------
    ModelError, UnitError
        Any problem, with ``where`` the key path (``scissor_lift.link.length``).
    """
    try:
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line = f" at line {mark.line + 1}" if mark is not None else ""
            raise ModelError(f"not valid YAML{line}: {getattr(exc, 'problem', exc)}") from None
        return lift_from_dict(data)
    except BondliftError as exc:
        if source:
            raise exc.located(source) from None
        raise


def load_lift(path: str | Path) -> LiftSpec:
    """Read a lift file.

    Raises
    ------
    ModelError, UnitError
        Any problem, located as ``FILE: scissor_lift.link.length: ...``.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ModelError(f"cannot read the lift file ({exc.strerror})", str(path)) from None
    return parse_lift(text, source=str(path))


def lift_from_dict(data: Any) -> LiftSpec:
    """Validate a lift-file mapping (as loaded from YAML) into a :class:`LiftSpec`."""
    if not isinstance(data, Mapping):
        raise ModelError("a lift file is a mapping with the sections 'scissor_lift:' and "
                         "'scenario:'")
    _check_keys(data, "")
    lift = _section(data, "scissor_lift", "")
    scenario_data = _section(data, "scenario", "")
    assert lift is not None and scenario_data is not None
    top = "scissor_lift"

    name = lift.get("name")
    if name is None or isinstance(name, bool) or not isinstance(name, str | numbers.Real) \
            or not str(name).strip():
        raise ModelError("every lift needs a name; add e.g. 'name: my-lift'", f"{top}.name")
    description = lift.get("description") or ""
    if not isinstance(description, str):
        raise ModelError("must be text", f"{top}.description")
    sources = _sources(lift.get("sources"), f"{top}.sources")
    application = _choice(lift, "application", top, APPLICATIONS, default=DEFAULT_APPLICATION)
    stages = _stages(lift.get("stages"), f"{top}.stages")
    gravity = _quantity(lift, "gravity", top, default=STANDARD_GRAVITY, check="nonnegative")

    link_data = _section(lift, "link", top)
    where = f"{top}.link"
    link = LinkSpec(_quantity(link_data, "length", where, check="positive"),
                    _quantity(link_data, "mass", where, check="positive"),
                    _quantity(link_data, "inertia", where, default=None, check="positive"))
    platform_data = _section(lift, "platform", top)
    platform = PlatformSpec(_quantity(platform_data, "mass", f"{top}.platform",
                                      check="positive"),
                            _load_position(platform_data, f"{top}.platform", link.length))
    slider_data = _section(lift, "slider", top)
    where = f"{top}.slider"
    slider = SliderSpec(_quantity(slider_data, "mass", where, check="positive"),
                        _quantity(slider_data, "friction", where, default=0.0,
                                  check="nonnegative"))
    joints_data = _section(lift, "joints", top)
    where = f"{top}.joints"
    joints = JointSpec(_quantity(joints_data, "stiffness", where, check="positive"),
                       _quantity(joints_data, "damping", where, check="nonnegative"))
    controller = _controller(_section(lift, "controller", top, required=False))
    drive = _drive(_section(lift, "drive", top), controller)
    scenario = _scenario(scenario_data, stages, link.length)
    return LiftSpec(str(name).strip(), stages, gravity, link, platform, slider, joints, drive,
                    controller, scenario, description, sources, application)


def _load_position(data: Mapping, prefix: str, length: float) -> float | None:
    """The platform's ``load_position`` (m), checked to lie on the platform, 0 <= a <= L."""
    position = _quantity(data, "load_position", prefix, default=None)
    if position is not None and not 0.0 <= position <= length:
        raise ModelError(f"must lie in 0 m <= a <= L = {length:g} m (from the top pin "
                         f"towards the roller; the link length), got {position:g} m",
                         f"{prefix}.load_position")
    return position


def _sources(value: Any, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        return (value,)
    if not isinstance(value, list | tuple):
        raise ModelError("must be a list of texts saying where the numbers come from", where)
    for index, item in enumerate(value):
        if not isinstance(item, str):
            raise ModelError(f"must be text, got {item!r}", f"{where}[{index}]")
    return tuple(value)


def _stages(value: Any, where: str) -> int:
    if value is None:
        raise _missing(where)
    value = _plain(value)
    whole = isinstance(value, int) and not isinstance(value, bool)
    if isinstance(value, float) and value.is_integer():
        value, whole = int(value), True
    if not whole or value < 1:
        raise ModelError(f"must be a whole number >= 1 (the number of stages), got {value!r}",
                         where)
    return int(value)


def _drive(data: dict, controller: ControllerSpec | None) -> DriveSpec:
    where = "scissor_lift.drive"
    kind = _choice(data, "type", where, DRIVE_TYPES)
    motor_data = _section(data, "motor", where, required=False)
    motor = None
    if motor_data is not None:
        at = f"{where}.motor"
        motor = MotorSpec(
            _quantity(motor_data, "resistance", at, check="positive"),
            _quantity(motor_data, "inductance", at, check="positive"),
            _quantity(motor_data, "torque_constant", at, check="positive"),
            _quantity(motor_data, "rotor_inertia", at, check="positive"),
            _quantity(motor_data, "viscous_friction", at, default=0.0, check="nonnegative"),
            *_motor_ratings(motor_data, at))
    gear_ratio = _quantity(data, "gear_ratio", where, default=None, check="positive")
    screw_lead = _quantity(data, "screw_lead", where, default=None, check="positive")
    current_limit = _quantity(data, "current_limit", where, default=None, check="positive")
    gear_efficiency = _efficiency(data, "gear_efficiency", where)
    screw_efficiency = _efficiency(data, "screw_efficiency", where)
    screw_back_efficiency = _efficiency(data, "screw_back_efficiency", where, back=True)
    force = _force(data.get("force"), f"{where}.force")
    if kind == "motor":
        if motor is None:
            raise ModelError("a motor drive needs 'motor: {resistance, inductance, "
                             "torque_constant, rotor_inertia, viscous_friction}'",
                             f"{where}.motor")
        if gear_ratio is None:
            raise _missing(f"{where}.gear_ratio")
        if screw_lead is None:
            raise _missing(f"{where}.screw_lead")
        if controller is None:
            raise ModelError("a motor drive needs a controller to follow the reference; add "
                             "'controller: {kp: 200 V/m, ti: 5 s, td: 0.5 s, voltage_limit: "
                             "48 V}' or use 'drive: {type: force, force: EXPRESSION}'",
                             "scissor_lift.controller")
    elif force is None:
        raise ModelError("a force drive needs 'force: EXPRESSION' (N on the slider, +x away "
                         "from the fixed pin, a function of t), e.g. force: '-2e4*step(1)'",
                         f"{where}.force")
    return DriveSpec(kind, motor, gear_ratio, screw_lead, force, current_limit,
                     gear_efficiency, screw_efficiency, screw_back_efficiency)


def _motor_ratings(data: Mapping, where: str) -> tuple[float | None, float | None,
                                                       float | None]:
    """The optional ``rated_torque`` (N m), ``rated_speed`` and ``max_speed`` (rad/s)."""
    rated_torque = _quantity(data, "rated_torque", where, default=None, check="positive")
    rated_speed = _quantity(data, "rated_speed", where, default=None, check="positive")
    max_speed = _quantity(data, "max_speed", where, default=None, check="positive")
    if rated_speed is not None and max_speed is not None and max_speed < rated_speed:
        raise ModelError(f"must not be below rated_speed ({rated_speed:g} rad/s), got "
                         f"{max_speed:g} rad/s", f"{where}.max_speed")
    return rated_torque, rated_speed, max_speed


def _efficiency(data: Mapping, key: str, where: str, back: bool = False) -> float | None:
    """An efficiency in (0, 1] (``back``: a back-driving efficiency in [-1, 1]) or None."""
    value = _quantity(data, key, where, default=None)
    if value is None:
        return None
    low_ok = value >= -1 if back else value > 0
    if not (low_ok and value <= 1):
        allowed = ("-1 <= eta <= 1 (<= 0 means self-locking)" if back
                   else "0 < eta <= 1 (1 is lossless)")
        raise ModelError(f"must lie in {allowed}, got {value:g}", f"{where}.{key}")
    return value


def _force(value: Any, where: str) -> str | None:
    if value is None:
        return None
    value = _plain(value)
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise ModelError(f"must be an expression of t in N (text), got {value!r}", where)
    if isinstance(value, int | float):
        value = repr(float(value))
    elif is_quantity_text(value):
        value = repr(to_si(value, where, "N"))
    text = value.strip()
    try:
        unknown = names_in(parse_expression(text, where))
    except BondliftError as exc:
        raise ModelError(exc.message, where) from None
    if unknown:
        raise ModelError(f"the force may use only t (time, s) and numbers, not "
                         f"{', '.join(sorted(unknown))}", where)
    return text


def _controller(data: dict | None) -> ControllerSpec | None:
    if data is None:
        return None
    where = "scissor_lift.controller"
    kp = _quantity(data, "kp", where, check="positive")
    ti_value = _plain(data.get("ti"))  # "inf", .inf and null disable the integral action
    if isinstance(ti_value, float) and math.isinf(ti_value) and ti_value > 0:
        ti_value = None
    if isinstance(ti_value, str) and ti_value.strip().lower() == "none":
        ti_value = None
    ti = _quantity({"ti": ti_value}, "ti", where, default=None, check="positive")
    td = _quantity(data, "td", where, default=0.0, check="nonnegative")
    tameness = _quantity(data, "tameness", where, default=DEFAULT_TAMENESS, check="positive")
    limit = _quantity(data, "voltage_limit", where, default=None, check="positive")
    anti_windup = data.get("anti_windup")
    if anti_windup is False or (isinstance(anti_windup, str)
                                and anti_windup.strip().lower() in ("false", "none")):
        anti_windup = None
    if anti_windup is not None:
        anti_windup = _choice({"anti_windup": anti_windup}, "anti_windup", where,
                              ("false",) + ANTI_WINDUP)
    return ControllerSpec(kp, ti, td, tameness, limit, anti_windup)


def _scenario(data: dict, stages: int, length: float) -> ScenarioSpec:
    where = "scenario"
    top = stages * length
    heights = []
    for key in ("initial_height", "target_height"):
        height = _quantity(data, key, where)
        if not 0 < height < top:
            raise ModelError(f"must lie in 0 m < H < n L = {stages} x {length:g} m = {top:g} m, "
                             f"got {height:g} m", f"{where}.{key}")
        heights.append(height)
    reference = _choice(data, "reference", where, REFERENCES, default="step")
    max_speed = _quantity(data, "max_speed", where, default=None, check="positive")
    max_acceleration = _quantity(data, "max_acceleration", where, default=None,
                                 check="positive")
    if reference in ("ramp", "scurve") and max_speed is None:
        raise ModelError(f"a {reference} reference needs max_speed (m/s); add e.g. "
                         "'max_speed: 0.1 m/s'", f"{where}.max_speed")
    if reference == "scurve" and max_acceleration is None:
        raise ModelError("an scurve reference needs max_acceleration (m/s^2); add e.g. "
                         "'max_acceleration: 0.05 m/s^2'", f"{where}.max_acceleration")
    duration = _quantity(data, "duration", where, check="positive")
    output_step = _quantity(data, "output_step", where, default=min(0.01, duration / 100),
                            check="positive")
    if output_step > duration:
        raise ModelError(f"must not exceed the duration ({duration:g} s), got "
                         f"{output_step:g} s", f"{where}.output_step")
    formulation = _choice(data, "formulation", where, FORMULATIONS,
                          default=DEFAULT_FORMULATION)
    return ScenarioSpec(heights[0], heights[1], reference, max_speed, max_acceleration,
                        duration, output_step, formulation)


# ------------------------------------------------------------------ writing
def _fields(record: Any, skip_none: bool = True) -> dict[str, Any]:
    out = {}
    for item in fields(record):
        value = getattr(record, item.name)
        if value is not None or not skip_none:
            out[item.name] = value
    return out


def lift_to_dict(spec: LiftSpec) -> dict[str, Any]:
    """The lift-file mapping of ``spec`` (SI numbers); :func:`lift_from_dict` inverts it."""
    lift: dict[str, Any] = {"name": spec.name}
    if spec.description:
        lift["description"] = spec.description
    if spec.sources:
        lift["sources"] = list(spec.sources)
    lift["application"] = spec.application
    lift["stages"] = int(spec.stages)
    lift["gravity"] = spec.gravity
    lift["link"] = _fields(spec.link)
    lift["platform"] = _fields(spec.platform)
    lift["slider"] = _fields(spec.slider)
    lift["joints"] = _fields(spec.joints)
    drive: dict[str, Any] = {"type": spec.drive.type}
    if spec.drive.motor is not None:
        drive["motor"] = _fields(spec.drive.motor)
    for key in ("gear_ratio", "screw_lead", "force", "current_limit", "gear_efficiency",
                "screw_efficiency", "screw_back_efficiency"):
        if getattr(spec.drive, key) is not None:
            drive[key] = getattr(spec.drive, key)
    lift["drive"] = drive
    if spec.controller is not None:
        controller = _fields(spec.controller, skip_none=False)
        controller["anti_windup"] = spec.controller.anti_windup or False
        lift["controller"] = controller
    return {"scissor_lift": lift, "scenario": _fields(spec.scenario)}


def save_lift(spec: LiftSpec, path: str | Path) -> None:
    """Write ``spec`` as a lift file (SI numbers), atomically."""
    data = lift_to_dict(spec)
    with atomic_write(path) as handle:
        handle.write("# bondlift lift file; numbers in SI units (m, kg, s, N, V, A, ohm, H)\n")
        yaml.safe_dump(data, handle, sort_keys=False, default_flow_style=False, width=100,
                       allow_unicode=True)


# ------------------------------------------------------------------ overrides
def _override_keys() -> list[str]:
    """The names :func:`with_overrides` accepts, in file order (short forms)."""
    short = [path[len("scissor_lift."):] if path.startswith("scissor_lift.") else path
             for path in _SCHEMA]
    return short + [alias for alias in ALIASES if alias not in short]


def _override_path(key: str) -> str:
    key = str(key)
    if key in ALIASES:
        key = ALIASES[key]
    for path in (key, f"scissor_lift.{key}"):
        if path in _SCHEMA:
            return path
    valid = _override_keys()
    close = difflib.get_close_matches(key, valid, n=1)
    hint = f"; did you mean {close[0]!r}?" if close else f"; valid keys: {', '.join(valid)}"
    raise ModelError(f"unknown parameter {key!r}{hint}", key)


def with_overrides(spec: LiftSpec, overrides: Mapping[str, Any]) -> LiftSpec:
    """A copy of ``spec`` with some leaves replaced, validated again.

    Parameters
    ----------
    spec
        The lift.
    overrides
        ``{key: value}``; a key is a dotted path below ``scissor_lift`` (``link.length``,
        ``drive.motor.torque_constant``, ``controller.kp``), a path below ``scenario``
        (``scenario.target_height``), a full path (``scissor_lift.platform.mass``) or an
        alias of :data:`ALIASES` (``link_length``, ``link_mass``, ``platform_mass``,
        ``stages``). Values are SI numbers or strings with units.

    Raises
    ------
    ModelError, UnitError
        An unknown key (with the closest valid one), or a value the lift file would reject.
    """
    data = copy.deepcopy(lift_to_dict(spec))
    for key, value in overrides.items():
        parts = _override_path(key).split(".")
        node = data
        for part in parts[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[parts[-1]] = list(value) if isinstance(value, tuple) else value
    return lift_from_dict(data)


# ------------------------------------------------------------------ presets
class _PresetRegistry(Mapping[str, LiftSpec]):
    """Lifts shipped as YAML files in ``bondlift/presets``, loaded on first use."""

    def __init__(self, package: str = "bondlift.presets") -> None:
        self._package = package
        self._cache: dict[str, LiftSpec] = {}

    def _files(self) -> dict[str, Any]:
        folder = resources.files(self._package)
        return {item.name[:-len(".yaml")]: item for item in folder.iterdir()
                if item.name.endswith(".yaml")}

    def __getitem__(self, name: str) -> LiftSpec:
        if name not in self._cache:
            files = self._files()
            if name not in files:
                raise KeyError(name)
            self._cache[name] = parse_lift(files[name].read_text(encoding="utf-8"),
                                           source=f"preset {name!r}")
        return self._cache[name]

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self._files()))

    def __len__(self) -> int:
        return len(self._files())

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._files()


PRESETS: Mapping[str, LiftSpec] = _PresetRegistry()
"""Ready-made lifts by name (``paper-2stage``, ``simscape-3stage``, ``en1570-table``, ...)."""


def preset_names() -> list[str]:
    """The names of the presets, sorted."""
    return list(PRESETS)


def load_preset(name: str) -> LiftSpec:
    """The preset lift ``name``.

    Raises
    ------
    ModelError
        No preset of that name (the message lists the presets and the closest match).
    """
    names = preset_names()
    if name not in names:
        close = difflib.get_close_matches(str(name), names, n=1)
        hint = f"; did you mean {close[0]!r}?" if close else ""
        raise ModelError(f"unknown preset {name!r}{hint} (presets: {', '.join(names)})",
                         "preset")
    return PRESETS[name]
