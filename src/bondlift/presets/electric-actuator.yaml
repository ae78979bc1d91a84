# A 2-stage lift raised by an electric linear actuator (a DC motor, gearbox and screw
# jack) pinned between the base and link A1, as many light lifting tables and
# platforms are built. Every number is a stated assumption (see sources).
scissor_lift:
  name: electric-actuator
  description: >-
    A 2-stage lift raised from 1.5 m to 2.0 m along a ramp by an electric linear actuator
    (48 V DC motor, gearbox 10, 5 mm screw) between the base and link A1, PID with a
    voltage limiter.
  sources:
    - "stages = 2, link.length = 2 m, link.mass = 30 kg, platform.mass = 800 kg (deck and load): assumptions"
    - "drive.from = ground (2.2 m, 0.1 m), drive.to = A1 at 0.6 of its length: assumption; the actuator lengthens as the platform rises (1.14-1.26 m over the move), with no dead point"
    - "motor (0.1 ohm, 0.5 mH, 0.2 N*m/A, 5e-5 kg*m^2, 1e-4 N*m*s/rad), gear_ratio = 10, screw_lead = 5 mm: assumptions (a 48 V actuator motor); holding the load at 1.5 m takes about 40 kN along the actuator, 16 A"
    - "controller kp = 2000 V/m, ti = 20 s, td = 0.1 s, 48 V limit, back-calculation anti-windup: from a small grid search with bondlift (kp 200-2000 V/m, ti 2-20 s) on the 0.05 m/s ramp: about 1 % overshoot, settled in 10 s"
  stages: 2
  link: {length: 2 m, mass: 30 kg}
  platform: {mass: 800 kg}
  slider: {mass: 10 kg}
  drive:
    type: motor
    from: {ground: [2.2 m, 0.1 m]}
    to: {link: A1, at: 0.6}
    motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 10
    screw_lead: 5 mm
  controller: {kp: 2000 V/m, ti: 20 s, td: 0.1 s, voltage_limit: 48 V,
               anti_windup: back_calculation}
scenario:
  initial_height: 1.5 m
  target_height: 2.0 m
  reference: ramp
  max_speed: 0.05 m/s
  duration: 20 s
  output_step: 0.01 s
  formulation: exact
