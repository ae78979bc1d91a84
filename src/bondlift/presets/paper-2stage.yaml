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
    are placeholders, to be tuned: the lift must settle without windup overshoot beyond 2%.
  sources:
    - "stages = 2, initial_height = 5 m, target_height = 6 m, step reference: the paper (Islam et al., IEEE/ASME AIM 2014, doi 10.1109/AIM.2014.6878277), Section IV"
    - "drive type (DC motor + gearbox + lead screw) and PID controller with limiter: the paper's model (paper-notes s. 1 and s. 5)"
    - "link.length = 4 m: assumption, so that 5-6 m platform heights are reachable (n L = 8 m, theta = 39-49 deg)"
    - "link.mass = 45 kg: assumption (paper Table 1 lost)"
    - "link.inertia: not given, uniform rod m L^2 / 12"
    - "platform.mass = 550 kg (platform + payload): assumption (paper Table 1 lost)"
    - "slider.mass = 15 kg, slider.friction = 0: assumptions"
    - "joints.stiffness = 1e8 N/m, joints.damping = 5e4 N*s/m: assumed parasitic pin compliance, stiff enough not to change the slow dynamics"
    - "motor (0.1 ohm, 0.5 mH, 0.2 N*m/A, 5e-4 kg*m^2, 1e-4 N*m*s/rad), gear_ratio = 10, screw_lead = 10 mm: assumptions (a ~600 W 48 V brushed DC motor); holding the load at 5 m takes about 12.5 A and 1.3 V; 48 V then gives about 0.09 m/s at 5 m"
    - "controller kp = 200 V/m, ti = 5 s, td = 0.5 s, tameness = 0.1, voltage_limit = 48 V, no anti-windup (the paper names only a limiter): PLACEHOLDERS, to be tuned: must settle without windup overshoot beyond 2%"
    - "gravity: standard gravity 9.80665 m/s^2 (value used by the paper not known)"
    - "duration = 30 s, output_step = 0.01 s: chosen to cover the motion and settling"
  stages: 2
  gravity: 9.80665 m/s^2
  link: {length: 4 m, mass: 45 kg}
  platform: {mass: 550 kg}
  slider: {mass: 15 kg, friction: 0 N*s/m}
  joints: {stiffness: 1e8 N/m, damping: 5e4 N*s/m}
  drive:
    type: motor
    motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-4 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 10
    screw_lead: 10 mm
  controller: {kp: 200 V/m, ti: 5 s, td: 0.5 s, tameness: 0.1, voltage_limit: 48 V,
               anti_windup: false}
scenario:
  initial_height: 5 m
  target_height: 6 m
  reference: step
  duration: 30 s
  output_step: 0.01 s
  formulation: parasitic
