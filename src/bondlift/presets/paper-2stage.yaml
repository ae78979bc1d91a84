# The experiment of Islam, Yin, Jian and Rolland, "Dynamic Analysis of Scissor Lift
# Mechanism through Bond Graph Modeling", IEEE/ASME AIM 2014 (doi 10.1109/AIM.2014.6878277):
# a 2-stage lift raised from 5 m to 6 m by a PID-controlled DC motor.
# The paper's Table 1 (its parameter values) is lost, so every number below except the
# stage count and the heights is a stated assumption (see sources).
scissor_lift:
  name: paper-2stage
  description: >-
    The paper's 2-stage experiment (platform 5 m -> 6 m, DC motor, gearbox and lead screw,
    PID with a voltage limiter). Stages and heights are from the paper; Table 1 of the
    paper is lost, so all other numbers are assumptions listed in sources. The PID gains
    were tuned with bondlift so that both of the paper's moves (5 -> 6 m, 5 -> 4 m) settle
    within 2% in about 16 s with under 0.5% overshoot and no windup.
  sources:
    - "stages = 2, initial_height = 5 m, target_height = 6 m, step reference: the paper (Islam et al., IEEE/ASME AIM 2014, doi 10.1109/AIM.2014.6878277), its simulations (paper-notes s. 1)"
    - "drive type (DC motor + gearbox + lead screw) and PID controller with limiter: the paper's model (paper-notes s. 1 and s. 5)"
    - "link.length = 4 m: assumption, so that 5-6 m platform heights are reachable (n L = 8 m, theta = 39-49 deg)"
    - "link.mass = 45 kg: assumption (paper Table 1 lost)"
    - "link.inertia: not given, uniform rod m L^2 / 12"
    - "platform.mass = 550 kg (platform + payload): assumption (paper Table 1 lost)"
    - "slider.mass = 15 kg, slider.friction = 0: assumptions"
    - "joints.stiffness = 1e9 N/m, joints.damping = 2e5 N*s/m: assumed parasitic pin compliance (order of a 20-30 mm steel pin in shear); with 1e8 N/m the pins ring visibly against the drive's reflected rotor inertia (~2000 kg at the slider)"
    - "motor (0.1 ohm, 0.5 mH, 0.2 N*m/A, 5e-5 kg*m^2, 1e-4 N*m*s/rad), gear_ratio = 10, screw_lead = 10 mm: assumptions (a ~600 W 48 V brushed DC motor); holding the load at 5 m takes about 12.5 A and 1.3 V; 48 V then gives about 0.09 m/s at 5 m"
    - "controller kp = 400 V/m, ti = 5 s, td = 0.1 s, tameness = 0.1 (20-sim default), voltage_limit = 48 V (the supply), back-calculation anti-windup: tuned by a grid search over kp 200-800 V/m, ti 5-30 s, td 0.1-0.5 s on both paper moves (the paper found its gains by guess-and-check; without anti-windup a 1 m step winds up to 50% overshoot at this voltage limit)"
    - "gravity: standard gravity 9.80665 m/s^2 (value used by the paper not known)"
    - "duration = 30 s, output_step = 0.01 s: chosen to cover the motion and settling"
  stages: 2
  gravity: 9.80665 m/s^2
  link: {length: 4 m, mass: 45 kg}
  platform: {mass: 550 kg}
  slider: {mass: 15 kg, friction: 0 N*s/m}
  joints: {stiffness: 1e9 N/m, damping: 2e5 N*s/m}
  drive:
    type: motor
    motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 10
    screw_lead: 10 mm
  controller: {kp: 400 V/m, ti: 5 s, td: 0.1 s, tameness: 0.1, voltage_limit: 48 V,
               anti_windup: back_calculation}
scenario:
  initial_height: 5 m
  target_height: 6 m
  reference: step
  duration: 30 s
  output_step: 0.01 s
  formulation: exact
