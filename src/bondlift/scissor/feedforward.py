"""Model-based feedforward of the motor voltage along the height reference.

The inverse dynamics of the rigid lift (ideal pins, paper-notes s. 6) along the
reference: with the platform height ``H_r(t)`` and its first two derivatives (those the
reference profile gives; a step has none, a ramp no acceleration), the link angle
``theta = asin(H_r / (n L))`` and

- ``theta' = H_r' / (n L cos theta)``,
  ``theta'' = (H_r'' + n L sin(theta) theta'^2) / (n L cos theta)``;
- the generalised inertia ``M(theta)`` of links, platform, slider and rotor and
  ``V'(theta) = g L cos(theta) (M_p n + m n^2)`` (as
  :class:`~bondlift.scissor.reduced.ReducedLift`);
- the motor angle per link angle ``G = 2 pi N_g L sin(theta) / l_s`` (positive motor
  rotation raises), so ``omega_m = G theta'``;
- the motor torque ``tau = (M theta'' + M' theta'^2 / 2 + V') / G + b_m omega_m`` and the
  terminal voltage ``u_ff = R_a tau / K + K omega_m`` (the armature inductance's
  ``L_a di/dt`` is left out: its time constant L_a/R_a is milliseconds against a
  move of seconds).

At rest ``u_ff`` is the holding voltage ``R_a tau_hold / K``: the PID's integral then
needs to supply only what the model misses (friction, a payload the model lacks).
The expressions are in the lift's parameter names
(:func:`~bondlift.scissor.spec.design_parameters`), so a compiled lift serves other
designs by its parameter vector.
"""

from __future__ import annotations

from bondlift.errors import ModelError
from bondlift.scissor.spec import LiftSpec

__all__ = ["feedforward_terms", "holding_voltage_of_height"]


def _inertia_texts(stages: int, angle: str) -> tuple[str, str]:
    """M(theta) (kg m^2) and dM/dtheta (kg m^2/rad) of the rigid lift with its rotor."""
    s, c = f"sin({angle})", f"cos({angle})"
    rotor = "motor_rotor_inertia*(2*pi*gear_ratio*length/screw_lead)^2"
    links = " + ".join(
        f"2*(link_mass*((length/2)^2*{s}^2 + ({i - 0.5!r}*length)^2*{c}^2) + link_inertia)"
        for i in range(1, stages + 1))
    inertia = (f"({links} + platform_mass*({stages}*length*{c})^2 + slider_mass*(length*{s})^2"
               f" + {rotor}*{s}^2)")
    coefficient = " + ".join(
        f"2*link_mass*length^2*({0.25 - (i - 0.5) ** 2!r})" for i in range(1, stages + 1))
    slope = (f"(sin(2*{angle})*({coefficient} - platform_mass*{stages ** 2}*length^2"
             f" + slider_mass*length^2 + {rotor}))")
    return inertia, slope


def holding_voltage_of_height(stages: int, height: str) -> str:
    """Terminal voltage (V) that holds the rigid lift at rest at platform height ``height``.

    ``u = R_a V'(theta) / (K G)``, with ``V'`` and ``G`` of the module notes.

    Parameters
    ----------
    stages
        n.
    height
        Expression of the platform height (m), in the lift's parameter names.

    Returns
    -------
    str
        The expression (V).
    """
    angle = f"asin(({height})/({stages}*length))"
    return (f"(motor_resistance/motor_torque_constant*gravity*cos({angle})"
            f"*(platform_mass*{stages} + link_mass*{stages ** 2})*screw_lead"
            f"/(2*pi*gear_ratio*sin({angle})))")


def feedforward_terms(spec: LiftSpec, reference: str = "reference") -> dict[str, str]:
    """The feedforward's expressions along the reference block ``reference``.

    Parameters
    ----------
    spec
        A lift with the motor on the slider (no ``drive.from``/``drive.to``).
    reference
        Name of the set-point block (signals ``value`` (m) and, as its profile has them,
        ``speed`` (m/s) and ``acceleration`` (m/s^2)).

    Returns
    -------
    dict
        ``angle`` (rad), ``angle_rate`` (rad/s), ``angle_acceleration`` (rad/s^2),
        ``motor_speed`` (rad/s), ``torque`` (N m) and ``voltage`` (V): expressions in
        the lift's parameter names and the reference's signals.

    Raises
    ------
    ModelError
        A drive along an actuator line (its feedforward is not modelled).
    """
    if spec.drive.placement is not None:
        raise ModelError("the feedforward models the motor on the slider; a drive along "
                         "drive.from/drive.to needs type 'pid', 'scheduled_pid' or "
                         "'state_feedback'", "scissor_lift.controller.type")
    n = spec.stages
    profile = spec.scenario.reference
    speed = f"{reference}.speed" if profile in ("ramp", "scurve") else "0"
    acceleration = f"{reference}.acceleration" if profile == "scurve" else "0"
    reach = f"({n}*length)"
    angle = f"asin({reference}.value/{reach})"
    rate = f"({speed})/({reach}*cos({angle}))"
    angle_acceleration = (f"(({acceleration}) + {reach}*sin({angle})*({rate})^2)"
                          f"/({reach}*cos({angle}))")
    inertia, slope = _inertia_texts(n, angle)
    ratio = f"(2*pi*gear_ratio*length*sin({angle})/screw_lead)"
    potential = f"gravity*length*cos({angle})*(platform_mass*{n} + link_mass*{n ** 2})"
    motor_speed = f"{ratio}*({rate})"
    torque = (f"(({inertia}*({angle_acceleration}) + {slope}*({rate})^2/2 + {potential})"
              f"/{ratio} + motor_viscous_friction*{motor_speed})")
    voltage = (f"(motor_resistance*{torque}/motor_torque_constant"
               f" + motor_torque_constant*{motor_speed})")
    return {"angle": angle, "angle_rate": rate, "angle_acceleration": angle_acceleration,
            "motor_speed": motor_speed, "torque": torque, "voltage": voltage}
