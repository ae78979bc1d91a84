"""The motor-driven 2-stage lift file the CLI and study tests run (not a test module)."""

_MOTOR_LIFT = """\
scissor_lift:
  name: {name}
  stages: 2
  gravity: 9.81 m/s^2
  link: {{length: 4 m, mass: 45 kg}}
  platform: {{mass: 550 kg}}
  slider: {{mass: 15 kg, friction: 0 N*s/m}}
  joints: {{stiffness: 1e9 N/m, damping: 2e5 N*s/m}}
  drive:
    type: motor
    motor: {{resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}}
    gear_ratio: 10
    screw_lead: 10 mm
  controller: {{kp: 400 V/m, ti: 5 s, td: 0.1 s, tameness: 0.1, voltage_limit: 48 V,
               anti_windup: back_calculation}}
scenario:
  initial_height: 5 m
  target_height: 5.3 m
  reference: step
  duration: {duration}
  output_step: 0.01 s
  formulation: parasitic
"""


def motor_lift_text(name: str, duration: str) -> str:
    """The paper-sized lift (preset gains), 5 m -> 5.3 m step, as lift-file text."""
    return _MOTOR_LIFT.format(name=name, duration=duration)
