# A one-stage scissor lifting table within the scope of EN 1570-1 (vertical speed at most
# 0.15 m/s). All numbers other than the speed limit are stated assumptions (see sources).
scissor_lift:
  name: en1570-table
  description: >-
    A single-stage scissor lifting table for 1000 kg (platform + payload) with 1.2 m links,
    raised from 0.4 m to 0.9 m along an S-curve limited to 0.15 m/s, the upper speed of
    EN 1570-1's scope. Masses, drive and controller are assumptions listed in sources. The
    PID gains were tuned with bondlift so that the move settles within 2% (10 mm) about
    4.5 s after the start, as the 4.8 s S-curve ends, with about 1.5% overshoot, a final
    error of about 2 mm and the platform below 0.15 m/s.
  sources:
    - "reference = scurve with max_speed = 0.15 m/s: EN 1570-1 (safety of lifting tables) covers tables with vertical speed up to 0.15 m/s (paper-notes s. 7)"
    - "stages = 1, link.length = 1.2 m: assumption (a typical single scissor table)"
    - "platform.mass = 1000 kg (platform + payload): assumption"
    - "link.mass = 26.4 kg: estimate; each planar link lumps the left and right arms, two steel rectangular tubes 100 x 50 x 5 mm, (0.100*0.050 - 0.090*0.040) m^2 * 7850 kg/m^3 * 1.2 m = 13.2 kg each"
    - "link.inertia: not given, uniform rod m L^2 / 12"
    - "slider.mass = 8 kg, slider.friction = 0: assumptions"
    - "joints.stiffness = 1e8 N/m, joints.damping = 5e4 N*s/m: assumed parasitic pin compliance (paper-2stage's first value; it now uses 1e9 N/m). At the tuned gains the pins do not ring visibly (the platform speed stays within 1 mm/s of the rigid-link kinematics), but their mode limits the loop gain: the loop goes unstable above about kp = 7000 V/m on the lowering move, or with td = 0.02 s at kp = 6000 V/m"
    - "motor (0.5 ohm, 5 mH, 0.54 N*m/A, 4e-3 kg*m^2, 1e-3 N*m*s/rad), gear_ratio = 2.5, screw_lead = 10 mm: assumptions (a ~2.2 kW 180 V brushed DC motor on a ball screw); about 34 A at 0.4 m, about 150 V at 0.15 m/s near 0.9 m"
    - "controller kp = 4500 V/m, ti = 8 s, td = 0.01 s, tameness = 0.1 (20-sim default), voltage_limit = 180 V (the motor's rating), back-calculation anti-windup: tuned by grid searches over kp 500-10000 V/m, ti 1-40 s, td 0.005-0.2 s on the scenario (0.4 -> 0.9 m) and its reverse (0.9 -> 0.4 m). Result: up, settled within 2% at 4.47 s, overshoot 1.53%, final error 2.3 mm (above the target, still creeping back at 15 s), peak speed 0.147 m/s; down, 4.31 s, 1.56%, 2.2 mm, but 0.161 m/s, above 0.15 m/s. The motor needs over 100 V at speed, so a small kp lags far behind the S-curve and the integral then overshoots (kp = 1000 V/m: about 10%); a shorter ti cuts the final error but raises the overshoot above 2%; the derivative action is kept small because it destabilises the pin modes (clamping anti-windup makes the solver chatter)"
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
  controller: {kp: 4500 V/m, ti: 8 s, td: 0.01 s, tameness: 0.1, voltage_limit: 180 V,
               anti_windup: back_calculation}
scenario:
  initial_height: 0.4 m
  target_height: 0.9 m
  reference: scurve
  max_speed: 0.15 m/s
  max_acceleration: 0.1 m/s^2
  duration: 15 s
  output_step: 0.01 s
  formulation: exact
