"""The lift data model: a scissor lift, its drive, its controller and a scenario.

One frozen dataclass per section of the lift file; every field's metadata (a
:class:`~bondlift.io.liftfile.Key`) carries its unit, an example, its bounds, the
compiled-model parameter it sets and what it is. From that metadata come the lift
file's schema (:data:`SCHEMA`), its parser (:func:`lift_from_dict`), its writer
(:func:`lift_to_dict`), the study overrides (:func:`with_overrides`) and the compiled
model's parameters (:func:`design_parameters`). Adding a lift parameter is one field here
(and, if the model does not use it yet, its binding in the graph).

.. code-block:: yaml

    scissor_lift:
      name: paper-2stage
      description: free text            # optional
      sources: [where the numbers come from]   # optional
      application: lifting_table        # lifting_table (default) | mewp | other
      stages: 2
      gravity: 9.81 m/s^2               # default 9.80665
      link: {length: 4 m, mass: 45 kg}  # inertia: default m L^2 / 12 about the centre
      platform: {mass: 550 kg}          # platform + payload; load_position: default L/2;
                                        # inertia (about its centre of mass): M_p L^2 / 12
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
      # type: pid (default) | feedforward_pid | scheduled_pid (with schedule: {heights,
      # kp, ti, td}) | state_feedback (with velocity_gain, current_gain); docs/control.md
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

Ready-made lifts are in :mod:`bondlift.scissor.presets`.
"""

from __future__ import annotations

import copy
import math
import numbers
from collections.abc import Mapping
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import yaml

from bondlift.errors import BondliftError, ModelError, closest
from bondlift.io.files import atomic_write
from bondlift.io.liftfile import (
    check_keys,
    child_names,
    choice,
    key_of,
    load_yaml,
    mapping_at,
    missing_key,
    plain,
    quantity,
    read_record,
    record_fields,
    record_parameters,
    record_to_dict,
    schema,
    section,
    text,
)
from bondlift.io.yamlfile import read_text
from bondlift.library.parameters import DEFAULT_LOAD_TIME
from bondlift.scissor.actuators import (
    Attachment,
    Placement,
    attachment_from_dict,
    check_placement,
    static_actuator_force,
)
from bondlift.units import STANDARD_GRAVITY, is_quantity_text, to_si

DEFAULT_FORMULATION = "exact"
"""Formulation of the pin joints used when a scenario does not name one."""

FORMULATIONS = ("parasitic", "exact")
REFERENCES = ("step", "ramp", "scurve")
DRIVE_TYPES = ("motor", "force", "hydraulic")
APPLICATIONS = ("lifting_table", "mewp", "other")
DEFAULT_APPLICATION = "lifting_table"
ANTI_WINDUP = ("clamping", "back_calculation")
DEFAULT_TAMENESS = 0.1
MAX_STAGES = 50
"""Stages of a lift at the most (a bound on the model's size; override by editing it)."""

CURRENT_LOOP_TIME = 1e-3
"""Current-loop time constant tau_c (s) of the current-limited amplifier."""
CURRENT_LIMIT_SMOOTHING = 0.1
"""Width (V) of the amplifier's rounded saturation."""
DEFAULT_FRICTION_SPEED = 0.1
"""Motor speed (rad/s) over which lossy transmissions switch regime: small against
working speeds (tens to hundreds of rad/s), large enough for the solver; a self-locking
screw without current creeps at about this motor speed."""


# ------------------------------------------------------------------ when a parameter is one
def _motor(spec: LiftSpec) -> bool:
    return spec.drive.type == "motor"


def _parasitic(spec: LiftSpec) -> bool:
    return spec.scenario.formulation == "parasitic"


def _lossy_screw(spec: LiftSpec) -> bool:
    return _motor(spec) and spec.drive.lossy_screw


def _derivative(spec: LiftSpec) -> bool:
    return spec.controller is not None and spec.controller.td > 0


def _given(name: str):
    """A motor drive's parameter present when its field ``name`` of the drive is given."""
    return lambda spec: _motor(spec) and getattr(spec.drive, name) is not None


# ------------------------------------------------------------------ special leaves
def _name(value: Any, where: str) -> str:
    if value is None or isinstance(value, bool) or not isinstance(value, str | numbers.Real) \
            or not str(value).strip():
        raise ModelError("every lift needs a name; add e.g. 'name: my-lift'", where)
    return str(value).strip()


def _description(value: Any, where: str) -> str:
    value = value or ""
    if not isinstance(value, str):
        raise ModelError("must be text", where)
    return value


def _sources(value: Any, where: str) -> tuple[str, ...]:
    if value is None:
        return ()
    if isinstance(value, str):
        return (value,)
    if not isinstance(value, list | tuple):
        raise ModelError("must be a list of texts saying where the numbers come from", where)
    for index, item in enumerate(value):
        if not isinstance(item, str):
            raise ModelError(f"must be text, got {item!r:.60}", f"{where}[{index}]")
    return tuple(value)


def _stages(value: Any, where: str) -> int:
    if value is None:
        raise missing_key(where, key_of(_field(LiftSpec, "stages")))
    value = plain(value)
    whole = isinstance(value, int) and not isinstance(value, bool)
    if isinstance(value, float) and value.is_integer():
        value, whole = int(value), True
    if not whole or value < 1:
        raise ModelError(f"must be a whole number >= 1 (the number of stages), got "
                         f"{str(value)[:40]!r}", where)
    if value > MAX_STAGES:
        shown = f"{value}" if value < 10**12 else f"a {len(str(value))}-digit number"
        raise ModelError(f"must be at most {MAX_STAGES} (a lift of n stages has 2n + 2 "
                         f"bodies to derive and compile), got {shown}", where)
    return int(value)


def _force(value: Any, where: str) -> str | None:
    if value is None:
        return None
    value = plain(value)
    if isinstance(value, bool) or not isinstance(value, str | int | float):
        raise ModelError(f"must be an expression of t in N (text), got {value!r:.60}", where)
    if isinstance(value, int | float):
        value = repr(float(value))
    elif is_quantity_text(value):
        value = repr(to_si(value, where, "N"))
    text = value.strip()
    from bondlift.core.expressions import names_in, parse_expression  # (sympy: 0.3 s)

    try:
        unknown = names_in(parse_expression(text, where))
    except BondliftError as exc:
        raise ModelError(exc.message, where) from None
    if unknown:
        raise ModelError(f"the force may use only t (time, s) and numbers, not "
                         f"{', '.join(sorted(unknown))}", where)
    return text


def _attachment(value: Any, where: str) -> Attachment | None:
    """An actuator end; the link's stage is checked against the lift's in LiftSpec."""
    if value is None:
        return None
    return attachment_from_dict(plain(value), where, stages=10**6)


def _attachment_dict(end: Attachment | None) -> dict | None:
    if end is None:
        return None
    if end.kind == "link":
        return {"link": end.link, "at": end.at, "offset": end.offset}
    return {end.kind: [end.x, end.z]}


def _disabled_time(value: Any) -> Any:
    """``inf``, ``.inf``, ``none`` and null disable the integral action (None)."""
    value = plain(value)
    if isinstance(value, float) and math.isinf(value) and value > 0:
        return None
    if isinstance(value, str) and value.strip().lower() == "none":
        return None
    return value


def _no_anti_windup(value: Any) -> Any:
    """``false``, ``none`` and null: no anti-windup (None); ``true``: back-calculation."""
    if value is False or (isinstance(value, str) and value.strip().lower() in ("false", "none")):
        return None
    if value is True or (isinstance(value, str) and value.strip().lower() == "true"):
        return "back_calculation"
    return value


def _field(record: type, name: str) -> Any:
    return next(item for item in fields(record) if item.name == name)


# ------------------------------------------------------------------ the specification
@dataclass(frozen=True, kw_only=True)
class LinkSpec:
    """One link of the scissor (all 2 n links are equal)."""

    length: float = quantity(unit="m", example="4 m", minimum=0, strict=True,
                             parameter="length", alias="link_length", doc="pin-to-pin length L (m)")
    mass: float = quantity(unit="kg", example="45 kg", minimum=0, strict=True,
                           parameter="link_mass", alias="link_mass", doc="mass m (kg)")
    inertia: float | None = quantity(
        unit="kg*m^2", example="60 kg*m^2", default=None, minimum=0, strict=True,
        parameter="link_inertia", when=lambda spec: True,
        # m L L / 12 in the mechanism's own rounding (not the property's m L**2 / 12)
        fallback=lambda spec: spec.link.mass * spec.link.length * spec.link.length / 12.0,
        doc="moment of inertia about the centre J_G (kg m^2); default m L^2 / 12")

    @property
    def centroidal_inertia(self) -> float:
        """J_G (kg m^2): :attr:`inertia`, or m L^2 / 12 when it is not given."""
        if self.inertia is not None:
            return self.inertia
        return self.mass * self.length**2 / 12.0


@dataclass(frozen=True, kw_only=True)
class PlatformSpec:
    """The platform, with its payload."""

    mass: float = quantity(unit="kg", example="550 kg", minimum=0, strict=True,
                           parameter="platform_mass", alias="platform_mass",
                           doc="platform plus payload M_p (kg)")
    load_position: float | None = quantity(
        unit="m", example="2 m", default=None, parameter="platform_load_position",
        when=lambda spec: True, fallback=lambda spec: spec.link.length / 2.0,
        doc="horizontal distance a (m) of the centre of mass of platform plus payload "
            "from the top pin towards the roller, fixed to the platform, 0 <= a <= L; "
            "default L / 2")
    inertia: float | None = quantity(
        unit="kg*m^2", example="700 kg*m^2", default=None, minimum=0, strict=True,
        parameter="platform_inertia", when=lambda spec: True,
        fallback=lambda spec: spec.platform.mass * spec.link.length**2 / 12.0,
        doc="moment of inertia of platform plus payload about its centre of mass "
            "(kg m^2); default M_p L^2 / 12, a uniform deck one link long. The platform "
            "stays level, so it sets only the frequency of its tilt mode with parasitic "
            "pins")


@dataclass(frozen=True, kw_only=True)
class SliderSpec:
    """The base slider (driven along x)."""

    mass: float = quantity(unit="kg", example="15 kg", minimum=0, strict=True,
                           parameter="slider_mass", doc="slider mass m_s (kg)")
    friction: float = quantity(unit="N*s/m", example="0 N*s/m", default=0.0, minimum=0,
                               parameter="slider_friction",
                               doc="viscous friction on its guide (N s/m), default 0")


@dataclass(frozen=True, kw_only=True)
class JointSpec:
    """Parasitic compliance closing every revolute joint, per axis (parasitic pins)."""

    stiffness: float = quantity(unit="N/m", example="1e8 N/m", minimum=0, strict=True,
                                parameter="joint_stiffness", when=_parasitic,
                                doc="pin stiffness k (N/m)")
    damping: float = quantity(unit="N*s/m", example="5e4 N*s/m", minimum=0,
                              parameter="joint_damping", when=_parasitic,
                              doc="pin damping c (N s/m)")


@dataclass(frozen=True, kw_only=True)
class MotorSpec:
    """A permanent-magnet DC motor; the ratings are for the rating checks only."""

    resistance: float = quantity(unit="ohm", example="0.1 ohm", minimum=0, strict=True,
                                 parameter="motor_resistance",
                                 doc="armature resistance R_a (ohm)")
    inductance: float = quantity(unit="H", example="0.5 mH", minimum=0, strict=True,
                                 parameter="motor_inductance",
                                 doc="armature inductance L_a (H)")
    torque_constant: float = quantity(unit="N*m/A", example="0.2 N*m/A", minimum=0,
                                      strict=True, parameter="motor_torque_constant",
                                      doc="torque and back-EMF constant K (N m/A = V s/rad)")
    rotor_inertia: float = quantity(unit="kg*m^2", example="5e-4 kg*m^2", minimum=0,
                                    strict=True, parameter="motor_rotor_inertia",
                                    doc="rotor inertia J_m (kg m^2)")
    viscous_friction: float = quantity(unit="N*m*s/rad", example="1e-4 N*m*s/rad",
                                       default=0.0, minimum=0,
                                       parameter="motor_viscous_friction",
                                       doc="rotor viscous friction b_m (N m s/rad), default 0")
    rated_torque: float | None = quantity(unit="N*m", example="2.9 N*m", default=None,
                                          minimum=0, strict=True,
                                          doc="continuous (rated) torque (N m)")
    rated_speed: float | None = quantity(unit="rad/s", example="2200 rpm", default=None,
                                         minimum=0, strict=True,
                                         doc="rated speed (rad/s; the file accepts rpm)")
    max_speed: float | None = quantity(unit="rad/s", example="3000 rpm", default=None,
                                       minimum=0, strict=True,
                                       doc="highest permissible speed (rad/s)")

    def check(self, where: str) -> None:
        """The speed limit is not below the rated speed."""
        rated, top = self.rated_speed, self.max_speed
        if rated is not None and top is not None and top < rated:
            raise ModelError(f"must not be below rated_speed ({rated:g} rad/s), got "
                             f"{top:g} rad/s", f"{where}.max_speed")


def _hydraulic(spec: LiftSpec) -> bool:
    return spec.drive.type == "hydraulic"


def _rupture(spec: LiftSpec) -> bool:
    return _hydraulic(spec) and spec.drive.hose_rupture is not None


def _double(spec: LiftSpec) -> bool:
    cylinder = spec.drive.cylinder
    return _hydraulic(spec) and cylinder is not None and cylinder.acting == "double"


@dataclass(frozen=True, kw_only=True)
class CylinderSpec:
    """A hydraulic cylinder along the actuator line (single acting: rod side vented)."""

    bore: float = quantity(unit="m", example="63 mm", minimum=0, maximum=1.0, strict=True,
                           symbol="D", note=" m (a plain number is in metres: write e.g. "
                           "'63 mm')", parameter="cylinder_bore",
                           doc="bore diameter D (m), at most 1 m")
    rod: float | None = quantity(unit="m", example="35 mm", default=None, minimum=0,
                                 strict=True, parameter="cylinder_rod", when=_double,
                                 doc="rod diameter d (m): the annulus of a double-acting "
                                     "cylinder (a single-acting one's rod side is vented)")
    closed_length: float = quantity(unit="m", example="0.45 m", minimum=0, strict=True,
                                    parameter="cylinder_closed_length",
                                    doc="pin-to-pin length fully retracted (m)")
    stroke: float = quantity(unit="m", example="0.85 m", minimum=0, strict=True,
                             parameter="cylinder_stroke_length", when=_double,
                             doc="stroke (m): the pin-to-pin length reaches "
                                 "closed_length + stroke")
    dead_volume: float = quantity(unit="m^3", example="0.1 L", default=1e-4, minimum=0,
                                  strict=True, parameter="cylinder_dead_volume",
                                  doc="cap-side volume fully retracted (m^3), default 0.1 L")
    friction: float = quantity(unit="N*s/m", example="200 N*s/m", default=0.0, minimum=0,
                               parameter="cylinder_friction",
                               doc="viscous friction of the seals (N s/m), default 0")
    rod_dead_volume: float | None = quantity(
        unit="m^3", example="0.1 L", default=None, minimum=0, strict=True,
        parameter="cylinder_rod_dead_volume", when=_double,
        fallback=lambda spec: spec.drive.cylinder.dead_volume,
        doc="rod-side volume fully extended (m^3), double acting; default dead_volume")
    acting: str = choice(choices=("single", "double"), example="single", default="single",
                         doc="'single' (rod side vented to the air) or 'double' (the rod "
                             "side a chamber of oil, vented to the tank through the "
                             "directional valve)")

    def check(self, where: str) -> None:
        """A double-acting cylinder has its rod; the rod is thinner than the bore."""
        if self.acting == "double" and self.rod is None:
            raise ModelError("a double-acting cylinder needs its rod diameter for the "
                             "annulus; add e.g. 'rod: 35 mm'", f"{where}.rod")
        if self.rod is not None and not self.rod < self.bore:
            raise ModelError(f"must be thinner than the bore ({self.bore:g} m), got "
                             f"{self.rod:g} m", f"{where}.rod")


@dataclass(frozen=True, kw_only=True)
class FluidSpec:
    """The hydraulic oil."""

    bulk_modulus: float = quantity(unit="Pa", example="1.2 GPa", default=1.2e9, minimum=0,
                                   strict=True, parameter="bulk_modulus",
                                   doc="effective bulk modulus beta (Pa), default 1.2 GPa")
    density: float = quantity(unit="kg/m^3", example="870 kg/m^3", default=870.0, minimum=0,
                              strict=True, parameter="fluid_density",
                              doc="density rho (kg/m^3), default 870")


@dataclass(frozen=True, kw_only=True)
class HoseSpec:
    """The pressure line between the check valve and the cylinder."""

    volume: float = quantity(unit="m^3", example="0.3 L", default=0.0, minimum=0,
                             parameter="hose_volume",
                             doc="oil volume of the line (m^3), adds its compliance to "
                                 "the cylinder's (one pressure)")


@dataclass(frozen=True, kw_only=True)
class PumpSpec:
    """A fixed-flow pump with its relief valve; a level switch stops it at the target."""

    flow: float = quantity(unit="m^3/s", example="6 L/min", minimum=0, strict=True,
                           parameter="pump_delivery", doc="delivery (m^3/s)")
    relief_pressure: float = quantity(unit="Pa", example="250 bar", minimum=0, strict=True,
                                      parameter="relief_pressure",
                                      doc="cracking pressure of the relief valve (Pa)")


@dataclass(frozen=True, kw_only=True)
class ValveSpec:
    """The lowering valve, a sharp-edged orifice opened until the target height."""

    area: float = quantity(unit="m^2", example="2 mm^2", minimum=0, strict=True,
                           parameter="lowering_valve_area", doc="open area (m^2)")
    discharge_coefficient: float = quantity(unit="dimensionless", example="0.62",
                                            default=0.62, minimum=0, maximum=1, strict=True,
                                            parameter="discharge_coefficient",
                                            doc="discharge coefficient Cd, default 0.62")


@dataclass(frozen=True, kw_only=True)
class FlowControlSpec:
    """A pressure compensator on the lowering valve: the lowering flow held to a set value.

    Whatever the load, the lowering flow (and so the descent speed) is the set flow.
    """

    flow: float = quantity(unit="m^3/s", example="10 L/min", minimum=0, strict=True,
                           parameter="lowering_set_flow",
                           doc="the regulated lowering flow Q_set (m^3/s)")


@dataclass(frozen=True, kw_only=True)
class RuptureValveSpec:
    """A hose-rupture valve in the cylinder's port: shuts on an excessive outflow.

    It closes when the flow out of the cylinder exceeds its closing flow (EN 1570-1
    asks for one on lifting tables).
    """

    closing_flow: float = quantity(unit="m^3/s", example="12 L/min", minimum=0, strict=True,
                                   parameter="rupture_closing_flow",
                                   doc="outflow at which it closes (m^3/s), above the "
                                       "lowering flow")
    area: float = quantity(unit="m^2", example="20 mm^2", default=2e-5, minimum=0,
                           strict=True, parameter="rupture_valve_area",
                           doc="open area (m^2), default 20 mm^2")
    closing_band: float = quantity(unit="dimensionless", example="0.2", default=0.2,
                                   minimum=0, strict=True, parameter="rupture_closing_band",
                                   doc="relative band of pressure drop over which it "
                                       "closes, default 0.2")


@dataclass(frozen=True, kw_only=True)
class CheckValveSpec:
    """The check valve between the pump and the cylinder line (it holds the load)."""

    area: float = quantity(unit="m^2", example="20 mm^2", default=2e-5, minimum=0,
                           strict=True, parameter="check_valve_area",
                           doc="open area (m^2), default 20 mm^2")
    cracking_pressure: float = quantity(unit="Pa", example="0.5 bar", default=0.5e5,
                                        minimum=0, parameter="check_cracking_pressure",
                                        doc="pressure drop where it starts to open (Pa), "
                                            "default 0.5 bar")
    opening_pressure: float = quantity(unit="Pa", example="2 bar", default=2e5, minimum=0,
                                       strict=True, parameter="check_opening_pressure",
                                       doc="further drop to open fully (Pa), default 2 bar")
    leakage: float = quantity(unit="m^3/s/Pa", example="1e-14", default=1e-14, minimum=0,
                              parameter="check_leakage",
                              doc="leak conductance of the shut seat (m^3/s/Pa), default "
                                  "1e-14")


@dataclass(frozen=True, kw_only=True)
class DirectionalValveSpec:
    """The directional valve's passage from a double-acting cylinder's rod side to tank.

    Open while raising and while lowering (the rod side vented to the tank).
    """

    area: float = quantity(unit="m^2", example="20 mm^2", default=2e-5, minimum=0,
                           strict=True, parameter="return_area",
                           doc="open area of the rod side's return (m^2), default 20 mm^2")


@dataclass(frozen=True, kw_only=True)
class RuptureSpec:
    """A burst of the pressure line at a time (the EN 1570-1 hose-rupture case)."""

    at: float = quantity(unit="s", example="5 s", minimum=0, parameter="rupture_time",
                         doc="when the line bursts (s)")
    area: float = quantity(unit="m^2", example="50 mm^2", default=5e-5, minimum=0,
                           strict=True, parameter="rupture_area",
                           doc="open area of the burst line (m^2), default 50 mm^2 (an "
                               "8 mm bore)")


@dataclass(frozen=True, kw_only=True)
class DriveSpec:
    """What moves the slider: a motor, gearbox and lead screw, or a prescribed force.

    With both screw efficiencies None the screw is ideal; with one given the other is 1.
    """

    type: str = choice(choices=DRIVE_TYPES, example="motor",
                       doc="'motor' (DC motor, gearbox and lead screw, driven by the "
                           "controller) or 'force' (a prescribed force on the slider)")
    motor: MotorSpec | None = section(MotorSpec, default=None, when=_motor,
                                      doc="the motor (type motor)")
    gear_ratio: float | None = quantity(unit="dimensionless", example="10", default=None,
                                        minimum=0, strict=True, parameter="gear_ratio",
                                        when=_given("gear_ratio"),
                                        doc="gearbox ratio N_g, motor turns per screw turn")
    screw_lead: float | None = quantity(unit="m", example="10 mm", default=None, minimum=0,
                                        strict=True, parameter="screw_lead",
                                        when=_given("screw_lead"),
                                        doc="lead l_s, slider travel per screw turn (m)")
    current_limit: float | None = quantity(
        unit="A", example="40 A", default=None, minimum=0, strict=True,
        parameter="current_limit", when=_given("current_limit"),
        doc="armature current limit I_max (A) of a current-limited amplifier; none: no "
            "amplifier limit")
    gear_efficiency: float | None = quantity(
        unit="dimensionless", example="0.95", default=None, minimum=0, maximum=1,
        strict=True, symbol="eta", note=" (1 is lossless)", parameter="gear_efficiency",
        when=_given("gear_efficiency"), doc="gearbox efficiency, both ways; none: ideal")
    screw_efficiency: float | None = quantity(
        unit="dimensionless", example="0.4", default=None, minimum=0, maximum=1,
        strict=True, symbol="eta", note=" (1 is lossless)", parameter="screw_efficiency",
        when=_lossy_screw, fallback=lambda spec: 1.0,
        doc="lead screw efficiency while the motor drives the load, 0 < eta_f <= 1")
    screw_back_efficiency: float | None = quantity(
        unit="dimensionless", example="-0.2", default=None, minimum=-1, maximum=1,
        symbol="eta", note=" (<= 0 means self-locking)", parameter="screw_back_efficiency",
        when=_lossy_screw, fallback=lambda spec: 1.0,
        doc="lead screw efficiency while the load drives the motor, -1 <= eta_b <= 1 "
            "(<= 0: self-locking)")
    force: str | None = text(example="'-2e4*step(1)'", read=_force, default=None,
                             doc="force (N) as an expression of t (type force): on the "
                                 "slider, +x away from the fixed pin, or along the "
                                 "actuator line, positive pushing its ends apart")
    cylinder: CylinderSpec | None = section(CylinderSpec, default=None, when=_hydraulic,
                                            doc="the cylinder (type hydraulic)")
    fluid: FluidSpec | None = section(FluidSpec, default=None, when=_hydraulic,
                                      doc="the oil (type hydraulic; defaults without it)")
    hose: HoseSpec | None = section(HoseSpec, default=None, when=_hydraulic,
                                    doc="the pressure line (type hydraulic)")
    pump: PumpSpec | None = section(PumpSpec, default=None, when=_hydraulic,
                                    doc="the pump and its relief valve (type hydraulic)")
    lowering_valve: ValveSpec | None = section(ValveSpec, default=None, when=_hydraulic,
                                               doc="the lowering valve (type hydraulic)")
    hose_rupture: RuptureSpec | None = section(RuptureSpec, default=None, when=_rupture,
                                               doc="a burst of the pressure line (optional)")
    flow_control: FlowControlSpec | None = section(
        FlowControlSpec, default=None, when=_hydraulic,
        doc="a pressure-compensated lowering valve (optional)")
    rupture_valve: RuptureValveSpec | None = section(
        RuptureValveSpec, default=None, when=_hydraulic,
        doc="a hose-rupture valve in the cylinder port (optional)")
    check_valve: CheckValveSpec | None = section(
        CheckValveSpec, default=None, when=_hydraulic,
        doc="the check valve's data (optional; defaults without it)")
    directional_valve: DirectionalValveSpec | None = section(
        DirectionalValveSpec, default=None, when=_double,
        doc="a double-acting cylinder's rod-side return to the tank (optional)")
    start: Attachment | None = text(
        example="{ground: [1.5 m, 0.15 m]}", read=_attachment, write=_attachment_dict,
        default=None, name="from",
        doc="where a linear actuator starts: {ground: [x, z]}, {slider: [dx, dz]}, "
            "{link: A1, at: 0.5, offset: 0 m} or {platform: [x, dz]} (m); without from "
            "and to the drive acts on the slider horizontally")
    end: Attachment | None = text(
        example="{link: A1, at: 0.5}", read=_attachment, write=_attachment_dict,
        default=None, name="to", doc="where a linear actuator ends (as from)")

    @property
    def placement(self) -> Placement | None:
        """The actuator line (``from`` to ``to``), or None: the drive acts on the slider."""
        if self.start is None or self.end is None:
            return None
        return Placement(self.start, self.end)

    @property
    def lossy_gearbox(self) -> bool:
        """Whether the gearbox has losses (a gear efficiency is given)."""
        return self.gear_efficiency is not None

    @property
    def lossy_screw(self) -> bool:
        """Whether the lead screw has losses (a forward or back efficiency is given)."""
        return self.screw_efficiency is not None or self.screw_back_efficiency is not None

    def check(self, where: str) -> None:
        """A motor drive has its motor and transmission; a force drive its force."""
        if self.type == "motor":
            if self.motor is None:
                raise ModelError("a motor drive needs 'motor: {resistance, inductance, "
                                 "torque_constant, rotor_inertia, viscous_friction}'",
                                 f"{where}.motor")
            for name in ("gear_ratio", "screw_lead"):
                if getattr(self, name) is None:
                    raise missing_key(f"{where}.{name}", key_of(_field(DriveSpec, name)))
        elif self.type == "hydraulic":
            for name in ("cylinder", "pump", "lowering_valve"):
                if getattr(self, name) is None:
                    example = {"cylinder": "{bore: 63 mm, closed_length: 0.45 m, stroke: "
                               "0.85 m}", "pump": "{flow: 6 L/min, relief_pressure: 250 bar}",
                               "lowering_valve": "{area: 2 mm^2}"}[name]
                    raise ModelError(f"a hydraulic drive needs '{name}: {example}'",
                                     f"{where}.{name}")
            if self.start is None:
                raise ModelError("a hydraulic cylinder needs its attachment points; add "
                                 "'from: {ground: [1.5 m, 0.15 m]}' and 'to: {link: A1, at: "
                                 "0.5}'", f"{where}.from")
        elif self.force is None:
            raise ModelError("a force drive needs 'force: EXPRESSION' (N on the slider, +x "
                             "away from the fixed pin, a function of t), e.g. force: "
                             "'-2e4*step(1)'", f"{where}.force")
        if (self.start is None) != (self.end is None):
            missing = "to" if self.end is None else "from"
            raise ModelError(f"a linear actuator needs both ends; add '{missing}:' (e.g. "
                             "{link: A1, at: 0.5}) or remove the other for the horizontal "
                             "slider drive", f"{where}.{missing}")


CONTROLLER_TYPES = ("pid", "scheduled_pid", "feedforward_pid", "state_feedback")
"""The controllers a motor-driven lift may have (``controller.type``); ``pid`` (the paper's)
is the default."""


def _feedback(spec: LiftSpec) -> bool:
    return spec.controller is not None and spec.controller.type == "state_feedback"


@dataclass(frozen=True)
class GainSchedule:
    """The gains of a scheduled PID at platform heights (SI): linear in between.

    Attributes
    ----------
    heights
        Platform heights H_j (m), increasing.
    kp, ti, td
        kp (V/m), ti (s) and td (s) at each height; ``ti`` and ``td`` empty where the
        controller has no integral or derivative action.
    """

    heights: tuple[float, ...]
    kp: tuple[float, ...]
    ti: tuple[float, ...] = ()
    td: tuple[float, ...] = ()

    def as_dict(self) -> dict[str, list[float]]:
        """The lift file's mapping (SI numbers)."""
        out = {"heights": list(self.heights), "kp": list(self.kp)}
        if self.ti:
            out["ti"] = list(self.ti)
        if self.td:
            out["td"] = list(self.td)
        return out


SCHEDULE_UNITS = {"heights": "m", "kp": "V/m", "ti": "s", "td": "s"}


def _schedule(value: Any, where: str) -> GainSchedule | None:
    """``{heights: [m...], kp: [V/m...], ti: [s...], td: [s...]}`` -> :class:`GainSchedule`."""
    value = plain(value)
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise ModelError("must be a mapping {heights: [...], kp: [...], ti: [...], td: [...]} "
                         "(compute one with 'bondlift tune FILE --method poles --schedule')",
                         where)
    check_keys(value, where, list(SCHEDULE_UNITS))
    tables: dict[str, tuple[float, ...]] = {}
    for key, unit in SCHEDULE_UNITS.items():
        items = plain(value.get(key))
        if items is None:
            if key in ("heights", "kp"):
                raise ModelError(f"missing key {key!r}; add e.g. '{key}: [...]'", where)
            continue
        if not isinstance(items, list | tuple) or not items:
            raise ModelError("must be a non-empty list", f"{where}.{key}")
        numbers_read = []
        for index, item in enumerate(items):
            number = to_si(plain(item), f"{where}.{key}[{index}]", unit)
            if not math.isfinite(number) or not number > 0:
                raise ModelError(f"must be a positive number, got {number!r}",
                                 f"{where}.{key}[{index}]")
            numbers_read.append(float(number))
        tables[key] = tuple(numbers_read)
    count = len(tables["heights"])
    if any(not b > a for a, b in zip(tables["heights"], tables["heights"][1:], strict=False)):
        raise ModelError("must increase", f"{where}.heights")
    for key, items in tables.items():
        if len(items) != count:
            raise ModelError(f"needs one value per height ({count}), got {len(items)}",
                             f"{where}.{key}")
    return GainSchedule(**tables)


@dataclass(frozen=True, kw_only=True)
class ControllerSpec:
    """The height controller: the paper's PID (20-sim form, paper-notes s. 5) or another.

    ``u = kp (e + (1/ti) integral(e) + td D)``, ``D = s / (1 + tameness td s) e``,
    ``|u| <= voltage_limit``. ``type`` selects (:data:`CONTROLLER_TYPES`): ``pid``;
    ``feedforward_pid`` (the PID plus the voltage that moves the lift along the reference,
    :mod:`bondlift.scissor.feedforward`); ``scheduled_pid`` (kp, ti, td interpolated over
    the platform height in ``schedule``); ``state_feedback`` (``u = integral + kp e -
    velocity_gain v - current_gain i``, integral gain kp/ti, no derivative action).
    Gains are designed from the linearisations by :mod:`bondlift.scissor.controllers`.
    """

    type: str = choice(choices=CONTROLLER_TYPES, example="pid", default="pid",
                       doc="'pid' (default), 'feedforward_pid', 'scheduled_pid' or "
                           "'state_feedback'")
    kp: float = quantity(unit="V/m", example="200 V/m", minimum=0, strict=True,
                         parameter="kp", doc="proportional gain (V/m); the height gain of "
                                             "state_feedback")
    ti: float | None = quantity(unit="s", example="5 s", default=None, minimum=0, strict=True,
                                parameter="ti", prepare=_disabled_time,
                                doc="integral time (s); none or inf: no integral action")
    td: float = quantity(unit="s", example="0.5 s", default=0.0, minimum=0, parameter="td",
                         when=_derivative, doc="derivative time (s); 0: no derivative action")
    tameness: float = quantity(unit="dimensionless", example="0.1", default=DEFAULT_TAMENESS,
                               minimum=0, strict=True, parameter="tameness", when=_derivative,
                               doc="derivative filter factor, default 0.1")
    voltage_limit: float | None = quantity(unit="V", example="48 V", default=None, minimum=0,
                                           strict=True, parameter="voltage_limit",
                                           doc="limiter on the motor voltage (V); none: no "
                                               "limit")
    anti_windup: str | None = choice(choices=("false",) + ANTI_WINDUP, example="clamping",
                                     default=None, prepare=_no_anti_windup,
                                     write=lambda value: value or False,
                                     doc="none (false), 'clamping' or 'back_calculation' "
                                         "(true)")
    tracking_time: float | None = quantity(
        unit="s", example="0.7 s", default=None, minimum=0, strict=True,
        parameter="tracking_time",
        doc="back-calculation tracking time (s); default sqrt(ti td) with a derivative "
            "action, else ti")
    velocity_gain: float | None = quantity(
        unit="V*s/m", example="500 V*s/m", default=None, parameter="velocity_gain",
        when=_feedback, fallback=lambda spec: 0.0,
        doc="state_feedback: gain on the platform velocity (V s/m), default 0")
    current_gain: float | None = quantity(
        unit="V/A", example="0.1 V/A", default=None, parameter="current_gain",
        when=_feedback, fallback=lambda spec: 0.0,
        doc="state_feedback: gain on the motor current (V/A), default 0")
    schedule: GainSchedule | None = text(
        example="{heights: [3, 5, 7], kp: [300, 400, 600], ti: [5, 5, 5], td: [0.1, 0.1, 0.1]}",
        read=_schedule, default=None,
        write=lambda value: None if value is None else value.as_dict(),
        doc="scheduled_pid: kp (V/m), ti (s), td (s) at platform heights (m)")

    def check(self, where: str) -> None:
        """The keys of one controller type are not given to another."""
        if self.type == "scheduled_pid" and self.schedule is None:
            raise ModelError("a scheduled_pid needs its gain table; add 'schedule: {heights: "
                             "[...], kp: [...], ti: [...], td: [...]}' (compute one with "
                             "'bondlift tune FILE --method poles --schedule')",
                             f"{where}.schedule")
        if self.schedule is not None:
            if self.type != "scheduled_pid":
                raise ModelError("only a scheduled_pid has a schedule; add 'type: "
                                 "scheduled_pid' or remove it", f"{where}.schedule")
            for key, present in (("ti", self.ti is not None), ("td", self.td > 0)):
                if bool(getattr(self.schedule, key)) != present:
                    raise ModelError(f"give {key} in the schedule exactly when the controller "
                                     f"has {key} (the actions it schedules)",
                                     f"{where}.schedule.{key}")
        if self.tracking_time is not None and self.anti_windup != "back_calculation":
            raise ModelError("is used by anti_windup: back_calculation only; add it or remove "
                             "tracking_time", f"{where}.tracking_time")
        if self.type != "state_feedback":
            for key in ("velocity_gain", "current_gain"):
                if getattr(self, key) is not None:
                    raise ModelError(f"{key} belongs to a state_feedback controller; add "
                                     "'type: state_feedback' or remove it", f"{where}.{key}")
        elif self.td > 0:
            raise ModelError("a state_feedback controller has no derivative action (its "
                             "velocity_gain takes that place); remove td", f"{where}.td")


@dataclass(frozen=True, kw_only=True)
class ScenarioSpec:
    """A run: start at rest at one height, follow a reference to another."""

    initial_height: float = quantity(unit="m", example="5 m", parameter="initial_height",
                                     doc="platform height at t = 0 (m), in static "
                                         "equilibrium")
    target_height: float = quantity(unit="m", example="6 m", parameter="target_height",
                                    when=lambda spec: _motor(spec) or _hydraulic(spec),
                                    doc="final platform height (m)")
    reference: str = choice(choices=REFERENCES, example="step", default="step",
                            doc="'step', 'ramp' (at max_speed) or 'scurve' (speed and "
                                "acceleration limited)")
    max_speed: float | None = quantity(
        unit="m/s", example="0.1 m/s", default=None, minimum=0, strict=True,
        parameter="max_speed",
        when=lambda spec: _motor(spec) and spec.scenario.reference in ("ramp", "scurve"),
        doc="reference speed limit (m/s) for ramp and scurve")
    max_acceleration: float | None = quantity(
        unit="m/s^2", example="0.05 m/s^2", default=None, minimum=0, strict=True,
        parameter="max_acceleration",
        when=lambda spec: _motor(spec) and spec.scenario.reference == "scurve",
        doc="reference acceleration limit (m/s^2) for scurve")
    duration: float = quantity(unit="s", example="30 s", minimum=0, strict=True,
                               doc="simulated time (s)")
    output_step: float = quantity(unit="s", example="0.01 s", minimum=0, strict=True,
                                  default_from=lambda read: min(0.01, read["duration"] / 100),
                                  doc="output interval (s), at most the duration; default "
                                      "min(0.01 s, duration / 100)")
    formulation: str = choice(choices=FORMULATIONS, example=DEFAULT_FORMULATION,
                              default=DEFAULT_FORMULATION,
                              doc="joint formulation: 'parasitic' (pins with stiffness and "
                                  "damping) or 'exact'")
    rtol: float = quantity(unit="dimensionless", example="1e-6", default=1e-6, minimum=0,
                           maximum=0.1, strict=True, symbol="rtol",
                           doc="the solver's relative tolerance, default 1e-6")
    atol: float = quantity(unit="dimensionless", example="1e-8", default=1e-8, minimum=0,
                           strict=True, doc="the solver's absolute tolerance (in the "
                           "states' SI units), default 1e-8")

    def check(self, where: str) -> None:
        """The reference has its limits; the output step fits in the duration."""
        if self.reference in ("ramp", "scurve") and self.max_speed is None:
            raise ModelError(f"a {self.reference} reference needs max_speed (m/s); add e.g. "
                             "'max_speed: 0.1 m/s'", f"{where}.max_speed")
        if self.reference == "scurve" and self.max_acceleration is None:
            raise ModelError("an scurve reference needs max_acceleration (m/s^2); add e.g. "
                             "'max_acceleration: 0.05 m/s^2'", f"{where}.max_acceleration")
        if self.output_step > self.duration:
            raise ModelError(f"must not exceed the duration ({self.duration:g} s), got "
                             f"{self.output_step:g} s", f"{where}.output_step")


@dataclass(frozen=True, kw_only=True)
class LiftSpec:
    """A whole lift file: the lift, its drive and controller, and one scenario.

    The controller is required by a motor drive and ignored by a force drive.
    """

    name: str = text(example="my-lift", read=_name, doc="name of the lift")
    description: str = text(example="free text", read=_description, default="",
                            doc="free text")
    sources: tuple[str, ...] = text(example="['data sheet X', 'assumption: ...']",
                                    read=_sources, default=(),
                                    doc="where the numbers come from")
    application: str = choice(choices=APPLICATIONS, example=DEFAULT_APPLICATION,
                              default=DEFAULT_APPLICATION,
                              doc="'lifting_table' (EN 1570-1 applies), 'mewp' (mobile "
                                  "elevating work platform) or 'other'")
    stages: int = text(example="2", read=_stages, alias="stages",
                       doc="number of stages n (>= 1)")
    gravity: float = quantity(unit="m/s^2", example="9.81 m/s^2", default=STANDARD_GRAVITY,
                              minimum=0, parameter="gravity",
                              doc="gravitational acceleration g (m/s^2)")
    link: LinkSpec = section(LinkSpec, doc="the links")
    platform: PlatformSpec = section(PlatformSpec, doc="the platform")
    slider: SliderSpec = section(SliderSpec, doc="the base slider")
    joints: JointSpec | None = section(JointSpec, default=None,
                                       doc="the pins' parasitic compliance (parasitic pins "
                                           "only; optional with exact pins)")
    drive: DriveSpec = section(DriveSpec, doc="the actuator")
    controller: ControllerSpec | None = section(ControllerSpec, default=None, keep_none=True,
                                                when=_motor, doc="the height controller")
    scenario: ScenarioSpec = section(ScenarioSpec, at_root=True, doc="the run")

    @property
    def max_height(self) -> float:
        """n L (m): the platform height of the fully raised (singular) lift."""
        return self.stages * self.link.length

    def check(self, where: str) -> None:
        """What involves several sections: the load on the platform, the controller of a
        motor drive, the heights below n L."""
        length, position = self.link.length, self.platform.load_position
        if position is not None and not 0.0 <= position <= length:
            raise ModelError(f"must lie in 0 m <= a <= L = {length:g} m (from the top pin "
                             f"towards the roller; the link length), got {position:g} m",
                             f"{where}.platform.load_position")
        if self.drive.type == "motor" and self.controller is None:
            raise ModelError("a motor drive needs a controller to follow the reference; add "
                             "'controller: {kp: 200 V/m, ti: 5 s, td: 0.5 s, voltage_limit: "
                             "48 V}' or use 'drive: {type: force, force: EXPRESSION}'",
                             f"{where}.controller")
        if self.joints is None and self.scenario.formulation == "parasitic":
            raise ModelError("parasitic pins need their compliance; add 'joints: {stiffness: "
                             "1e9 N/m, damping: 2e5 N*s/m}' or use 'formulation: exact'",
                             f"{where}.joints")
        top = self.max_height
        for key in ("initial_height", "target_height"):
            height = getattr(self.scenario, key)
            if not 0 < height < top:
                raise ModelError(f"must lie in 0 m < H < n L = {self.stages} x {length:g} m = "
                                 f"{top:g} m, got {height:g} m", f"scenario.{key}")
        placement = self.drive.placement
        if placement is not None:
            for name, end in (("from", placement.start), ("to", placement.end)):
                if end.kind == "link" and end.link and int(end.link[1:]) > self.stages:
                    raise ModelError(f"no link {end.link!r} in a {self.stages}-stage lift",
                                     f"{where}.drive.{name}.link")
            scenario = self.scenario
            heights = sorted((scenario.initial_height, scenario.target_height))
            cylinder = self.drive.cylinder if self.drive.type == "hydraulic" else None
            stroke = None if cylinder is None else (
                cylinder.closed_length, cylinder.closed_length + cylinder.stroke)
            check_placement(placement, self.stages, length, heights[0], heights[1],
                            where=f"{where}.drive", stroke=stroke,
                            pushes_only=cylinder is not None)
            if cylinder is not None and self.drive.pump is not None:
                self._check_holding_pressure(where, heights)
            if cylinder is not None and self.drive.rupture_valve is not None:
                self._check_rupture_valve(where, heights)

    def _check_holding_pressure(self, where: str, heights: list[float]) -> None:
        """The cylinder can hold the load below the relief valve's pressure."""
        drive = self.drive
        assert drive.cylinder is not None and drive.pump is not None
        assert drive.placement is not None
        area = math.pi * drive.cylinder.bore**2 / 4
        for height in heights:
            theta = math.asin(height / self.max_height)
            force = float(static_actuator_force(drive.placement, self.stages, self.link.length,
                                                self.link.mass, self.platform.mass,
                                                self.gravity, theta))
            pressure = force / area
            if pressure >= drive.pump.relief_pressure:
                raise ModelError(f"the load needs {pressure / 1e5:.4g} bar at H = {height:g} m, "
                                 f"at or above the relief valve's "
                                 f"{drive.pump.relief_pressure / 1e5:g} bar: give a larger "
                                 "bore, a higher relief pressure or other attachment points",
                                 f"{where}.drive.cylinder.bore")


    def _check_rupture_valve(self, where: str, heights: list[float]) -> None:
        """Lowering does not shut the rupture valve: the lowering valve's flow at the
        holding pressures of the height range stays below the closing flow."""
        drive = self.drive
        assert drive.cylinder is not None and drive.rupture_valve is not None
        assert drive.placement is not None and drive.lowering_valve is not None
        fluid = drive.fluid if drive.fluid is not None else FluidSpec()
        valve, area = drive.lowering_valve, math.pi * drive.cylinder.bore**2 / 4
        closing = drive.rupture_valve.closing_flow
        for height in heights:
            theta = math.asin(height / self.max_height)
            force = float(static_actuator_force(drive.placement, self.stages, self.link.length,
                                                self.link.mass, self.platform.mass,
                                                self.gravity, theta))
            flow = valve.discharge_coefficient * valve.area * math.sqrt(
                2 * max(force, 0.0) / area / fluid.density)
            if drive.flow_control is not None:
                set_flow = drive.flow_control.flow
                flow = set_flow * math.tanh(flow / set_flow)
            if flow >= closing:
                raise ModelError(f"lowering at H = {height:g} m passes {flow * 6e4:.3g} L/min, "
                                 f"at or above the rupture valve's closing flow "
                                 f"{closing * 6e4:.3g} L/min, so lowering would shut it: give "
                                 "a larger closing_flow, a smaller lowering_valve.area or a "
                                 "flow_control", f"{where}.drive.rupture_valve.closing_flow")


ROOT = "scissor_lift"
"""The top-level section of the lift file that holds :class:`LiftSpec`."""

SCHEMA: dict[str, tuple[str | None, str]] = schema(LiftSpec, ROOT)
"""Every leaf of the lift file: full key path -> (pint unit or None, example), in file
order."""
_SCHEMA = SCHEMA  # the old name

ALIASES: dict[str, str] = {
    key_of(item).alias: path.removeprefix(f"{ROOT}.")
    for path, item in record_fields(LiftSpec, ROOT) if key_of(item).alias}
"""Short override names accepted by :func:`with_overrides` (design sweeps)."""

DERIVED_PARAMETERS: tuple[tuple[str, Any, Any], ...] = (
    ("current_loop_time", _given("current_limit"), lambda spec: CURRENT_LOOP_TIME),
    ("current_limit_smoothing", _given("current_limit"),
     lambda spec: CURRENT_LIMIT_SMOOTHING),
    ("friction_speed", lambda spec: _motor(spec) and (spec.drive.lossy_gearbox
                                                      or spec.drive.lossy_screw),
     lambda spec: DEFAULT_FRICTION_SPEED),
    ("friction_load_time", lambda spec: _motor(spec) and (spec.drive.lossy_gearbox
                                                          or spec.drive.lossy_screw),
     lambda spec: DEFAULT_LOAD_TIME),
)
"""Compiled-model parameters that are no key of the lift file: (name, whether the lift
has it, its value), for a :class:`LiftSpec`: the current-limited amplifier's loop time
(s) and smoothing (V), and the regularisation speed (rad/s) and load lag (s) of lossy
transmissions."""


def design_parameters(spec: LiftSpec) -> dict[str, float]:
    """The compiled lift's parameter values for ``spec`` (SI), from the field metadata.

    Parameters
    ----------
    spec
        The lift.

    Any lift with the same :func:`~bondlift.scissor.simulation.lift_structure` maps onto
    the same compiled model: ``prepare(base).for_design(spec)`` runs ``spec`` without
    deriving or compiling again, with the numbers ``prepare(spec)`` would have compiled in.

    Returns
    -------
    dict
        Parameter name to value: every field with a ``parameter`` in its metadata that
        the lift has (the mechanism's always; the motor's, controller's and reference's
        for a motor drive; the joints' for parasitic pins), then
        :data:`DERIVED_PARAMETERS`.
    """
    parameters = record_parameters(spec, spec)
    for name, present, value in DERIVED_PARAMETERS:
        if present(spec):
            parameters[name] = float(value(spec))
    return parameters


# ------------------------------------------------------------------ reading
def lift_from_dict(data: Any) -> LiftSpec:
    """Validate a lift-file mapping (as loaded from YAML) into a :class:`LiftSpec`.

    Parameters
    ----------
    data
        The mapping (``{"scissor_lift": ..., "scenario": ...}``).

    Returns
    -------
    LiftSpec

    Raises
    ------
    ModelError, UnitError
        Any problem, with ``where`` the key path (``scissor_lift.link.length``).
    """
    if not isinstance(data, Mapping):
        raise ModelError("a lift file is a mapping with the sections 'scissor_lift:' and "
                         "'scenario:'")
    check_keys(data, "", [ROOT, "scenario"])
    lift = mapping_at(data, ROOT, "", child_names(LiftSpec))
    scenario_data = mapping_at(data, "scenario", "", child_names(ScenarioSpec))
    assert lift is not None and scenario_data is not None
    scenario = read_record(ScenarioSpec, scenario_data, "scenario")
    return read_record(LiftSpec, lift, ROOT, scenario=scenario)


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
        return lift_from_dict(load_yaml(text))
    except BondliftError as exc:
        if source:
            raise exc.located(source) from None
        raise


def load_lift(path: str | Path) -> LiftSpec:
    """Read a lift file.

    Parameters
    ----------
    path
        The YAML file.

    Returns
    -------
    LiftSpec

    Raises
    ------
    ModelError, UnitError
        Any problem, located as ``FILE: scissor_lift.link.length: ...``.
    """
    path = Path(path)
    return parse_lift(read_text(path), source=str(path))


# ------------------------------------------------------------------ writing
def lift_to_dict(spec: LiftSpec) -> dict[str, Any]:
    """The lift-file mapping of ``spec`` (SI numbers); :func:`lift_from_dict` inverts it.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    dict
    """
    return {ROOT: record_to_dict(spec), "scenario": record_to_dict(spec.scenario)}


def save_lift(spec: LiftSpec, path: str | Path) -> None:
    """Write ``spec`` as a lift file (SI numbers), atomically.

    Parameters
    ----------
    spec
        The lift.
    path
        The file to write.
    """
    with atomic_write(path) as handle:
        handle.write(lift_text(spec))


LIFT_FILE_HEADER = "# bondlift lift file; numbers in SI units (m, kg, s, N, V, A, ohm, H)\n"
"""First line of a lift file bondlift writes."""


def lift_text(spec: LiftSpec) -> str:
    """The lift file of ``spec`` as text (SI numbers), as :func:`save_lift` writes it.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    str
        YAML that :func:`parse_lift` reads back to ``spec``.
    """
    body = yaml.safe_dump(lift_to_dict(spec), sort_keys=False, default_flow_style=False,
                          width=100, allow_unicode=True)
    return LIFT_FILE_HEADER + body


# ------------------------------------------------------------------ overrides
def override_keys() -> list[str]:
    """The names :func:`with_overrides` accepts, in file order (short forms)."""
    short = [path.removeprefix(f"{ROOT}.") for path in SCHEMA]
    return short + [alias for alias in ALIASES if alias not in short]


def override_path(key: str) -> str:
    """The full key path of an override name.

    Parameters
    ----------
    key
        A name :func:`with_overrides` accepts.

    Returns
    -------
    str

    Raises
    ------
    ModelError
        An unknown name, with the closest valid one.
    """
    key = str(key)
    key = ALIASES.get(key, key)
    for path in (key, f"{ROOT}.{key}"):
        if path in SCHEMA or _attachment_leaf(path) is not None:
            return path
    valid = override_keys()
    close = closest(key, valid)
    hint = f"; did you mean {close!r}?" if close else f"; valid keys: {', '.join(valid)}"
    raise ModelError(f"unknown parameter {key!r:.60}{hint}", key)


ATTACHMENT_LEAVES = ("x", "z", "at", "offset")
"""What a study may vary of an actuator end: ``drive.from.x`` (the ground, slider or
platform point's first coordinate, m), ``.z`` (its second), ``.at`` and ``.offset`` (a
link point's)."""


def _attachment_leaf(path: str) -> tuple[str, str] | None:
    """``("from" | "to", leaf)`` for ``scissor_lift.drive.from.x`` and the like, else None."""
    parts = path.split(".")
    if len(parts) == 4 and parts[:2] == [ROOT, "drive"] and parts[2] in ("from", "to") \
            and parts[3] in ATTACHMENT_LEAVES:
        return parts[2], parts[3]
    return None


def _set_attachment(data: dict, end: str, leaf: str, value: Any, path: str) -> None:
    point = data.get(ROOT, {}).get("drive", {}).get(end)
    if not isinstance(point, dict):
        raise ModelError(f"the lift has no drive.{end} to vary", path)
    kind = next((k for k in ("ground", "slider", "platform") if k in point), None)
    if leaf in ("x", "z"):
        if kind is None:
            raise ModelError(f"drive.{end} is a link point: vary its at or offset", path)
        coordinates = list(point[kind])
        coordinates[0 if leaf == "x" else 1] = value
        point[kind] = coordinates
    elif kind is not None:
        raise ModelError(f"drive.{end} is a {kind} point: vary its x or z", path)
    else:
        point[leaf] = value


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
        path = override_path(key)
        attachment = _attachment_leaf(path)
        if attachment is not None:
            _set_attachment(data, *attachment, value, path)
            continue
        parts = path.split(".")
        node = data
        for part in parts[:-1]:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
        node[parts[-1]] = list(value) if isinstance(value, tuple) else value
    return lift_from_dict(data)
