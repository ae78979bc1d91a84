# After the MathWorks Simscape Multibody scissor-lift example (MATLAB Central File
# Exchange 36553, github.com/mathworks/Simscape-Scissor-Lift): 3 stages of 2.40 m links,
# lift speed 0.225 m/s. Everything else is a stated assumption (see sources).
scissor_lift:
  name: simscape-3stage
  description: >-
    A 3-stage mobile elevating work platform after the MathWorks Simscape scissor-lift
    example (3 stages, 2.40 m links, lifting at 0.225 m/s, here a ramp reference from
    3 m to 6 m). Masses, drive and controller are assumptions listed in sources. The PID
    gains were tuned with bondlift so that the move up (3 -> 6 m) and the reverse move
    (6 -> 3 m) both settle within 2% as the 13.3 s ramp ends (about 13.1 s) with under
    0.8% overshoot, a final error under 0.1 mm and a peak speed within 7% of the ramp's.
  sources:
    - "stages = 3, link.length = 2.40 m: MathWorks Simscape Multibody scissor-lift example (File Exchange 36553, github.com/mathworks/Simscape-Scissor-Lift), via paper-notes s. 7"
    - "reference = ramp at max_speed = 0.225 m/s: the lift speed of the same example"
    - "platform.mass = 450 kg (platform + payload): assumption, top of the 230-450 kg typical for MEWP platforms (paper-notes s. 7)"
    - "link.mass = 42.8 kg: estimate; each planar link lumps the left and right arms, two steel rectangular tubes 100 x 50 x 4 mm, (0.100*0.050 - 0.092*0.042) m^2 * 7850 kg/m^3 * 2.40 m = 21.4 kg each (corner radii and pin bosses neglected)"
    - "link.inertia: not given, uniform rod m L^2 / 12"
    - "slider.mass = 10 kg, slider.friction = 0: assumptions"
    - "joints.stiffness = 1e9 N/m, joints.damping = 2e5 N*s/m: assumed parasitic pin compliance (order of a 20-30 mm steel pin in shear, as paper-2stage); with 1e8 N/m and 5e4 N*s/m the pins ring visibly against the drive's reflected rotor inertia (~7100 kg at the slider): the platform reaches 0.30 m/s on the 0.225 m/s ramp at kp = 400 V/m, and from kp = 700 V/m the loop is unstable at a pin mode near 5 Hz"
    - "motor (0.05 ohm, 0.2 mH, 0.15 N*m/A, 2e-3 kg*m^2, 1e-4 N*m*s/rad), gear_ratio = 3, screw_lead = 10 mm: assumptions (a ~3 kW 48 V brushed DC motor driving a ball screw); holding at 3 m takes about 130 A and 7 V, lifting at 0.225 m/s takes about 16 V at 3 m and 34 V near 6 m"
    - "controller kp = 1000 V/m, ti = 2 s, td = 0.01 s, tameness = 0.1 (20-sim default), voltage_limit = 48 V (the battery), back-calculation anti-windup: tuned by grid searches over kp 400-3000 V/m, ti 0.7-80 s, td 0.005-0.1 s on the move up (3 -> 6 m) and the reverse move (6 -> 3 m). Result: up, settled within 2% at 13.09 s, overshoot 0.77%, final error 0.06 mm, peak speed 0.229 m/s; down, 13.06 s, 0.40%, 0.03 mm, 0.240 m/s; peak motor voltage 34 V, so the limiter never acts on these ramps. A larger kp lags the ramp less but kicks the pins harder at the ramp's corners; td above about 0.03 s destabilises the pin modes (clamping anti-windup makes the solver chatter)"
    - "initial_height = 3 m, target_height = 6 m: assumption (n L = 7.2 m; theta = 25-56 deg keeps clear of the flat singularity)"
    - "gravity: standard gravity 9.80665 m/s^2"
    - "duration = 25 s, output_step = 0.01 s: the 13.3 s ramp plus settling"
  stages: 3
  gravity: 9.80665 m/s^2
  link: {length: 2.40 m, mass: 42.8 kg}
  platform: {mass: 450 kg}
  slider: {mass: 10 kg, friction: 0 N*s/m}
  joints: {stiffness: 1e9 N/m, damping: 2e5 N*s/m}
  drive:
    type: motor
    motor: {resistance: 0.05 ohm, inductance: 0.2 mH, torque_constant: 0.15 N*m/A,
            rotor_inertia: 2e-3 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 3
    screw_lead: 10 mm
  controller: {kp: 1000 V/m, ti: 2 s, td: 0.01 s, tameness: 0.1, voltage_limit: 48 V,
               anti_windup: back_calculation}
scenario:
  initial_height: 3 m
  target_height: 6 m
  reference: ramp
  max_speed: 0.225 m/s
  duration: 25 s
  output_step: 0.01 s
  formulation: exact
