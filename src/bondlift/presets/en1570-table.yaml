# A one-stage scissor lifting table within the scope of EN 1570-1 (vertical speed at most
# 0.15 m/s). All numbers other than the speed limit are stated assumptions (see sources).
scissor_lift:
  name: en1570-table
  description: >-
    A single-stage scissor lifting table for 1000 kg (platform + payload) with 1.2 m links,
    raised from 0.4 m to 0.9 m along an S-curve limited to 0.15 m/s, the upper speed of
    EN 1570-1's scope. Masses, drive and controller are assumptions listed in sources; the
    PID gains are placeholders to be tuned.
  sources:
    - "reference = scurve with max_speed = 0.15 m/s: EN 1570-1 (safety of lifting tables) covers tables with vertical speed up to 0.15 m/s (paper-notes s. 7)"
    - "stages = 1, link.length = 1.2 m: assumption (a typical single scissor table)"
    - "platform.mass = 1000 kg (platform + payload): assumption"
    - "link.mass = 26.4 kg: estimate; each planar link lumps the left and right arms, two steel rectangular tubes 100 x 50 x 5 mm, (0.100*0.050 - 0.090*0.040) m^2 * 7850 kg/m^3 * 1.2 m = 13.2 kg each"
    - "link.inertia: not given, uniform rod m L^2 / 12"
    - "slider.mass = 8 kg, slider.friction = 0: assumptions"
    - "joints.stiffness = 1e8 N/m, joints.damping = 5e4 N*s/m: assumed parasitic pin compliance (as paper-2stage)"
    - "motor (0.5 ohm, 5 mH, 0.54 N*m/A, 4e-3 kg*m^2, 1e-3 N*m*s/rad), gear_ratio = 2.5, screw_lead = 10 mm: assumptions (a ~2.2 kW 180 V brushed DC motor on a ball screw); about 34 A at 0.4 m, about 150 V at 0.15 m/s near 0.9 m"
    - "controller kp = 1000 V/m, ti = 2 s, td = 0.2 s, tameness = 0.1, voltage_limit = 180 V, clamping anti-windup: PLACEHOLDERS, to be tuned"
    - "max_acceleration = 0.1 m/s^2, initial_height = 0.4 m, target_height = 0.9 m: assumptions (theta = 19-49 deg)"
    - "gravity: standard gravity 9.80665 m/s^2"
    - "duration = 15 s, output_step = 0.01 s: the ~5 s S-curve plus settling"
  stages: 1
  gravity: 9.80665 m/s^2
  link: {length: 1.2 m, mass: 26.4 kg}
  platform: {mass: 1000 kg}
  slider: {mass: 8 kg, friction: 0 N*s/m}
  joints: {stiffness: 1e8 N/m, damping: 5e4 N*s/m}
  drive:
    type: motor
    motor: {resistance: 0.5 ohm, inductance: 5 mH, torque_constant: 0.54 N*m/A,
            rotor_inertia: 4e-3 kg*m^2, viscous_friction: 1e-3 N*m*s/rad}
    gear_ratio: 2.5
    screw_lead: 10 mm
  controller: {kp: 1000 V/m, ti: 2 s, td: 0.2 s, tameness: 0.1, voltage_limit: 180 V,
               anti_windup: clamping}
scenario:
  initial_height: 0.4 m
  target_height: 0.9 m
  reference: scurve
  max_speed: 0.15 m/s
  max_acceleration: 0.1 m/s^2
  duration: 15 s
  output_step: 0.01 s
  formulation: parasitic
