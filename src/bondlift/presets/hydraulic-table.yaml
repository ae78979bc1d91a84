# A 2-stage hydraulic lifting table: one single-acting cylinder pinned to the base and to
# the lower inner link, a fixed-flow pump with a relief valve, a check valve and an
# orifice lowering valve. Every number is a stated assumption (see sources); the
# layout follows common double-scissor lifting tables.
scissor_lift:
  name: hydraulic-table
  description: >-
    A 2-stage hydraulic lifting table raised from 1.5 m to 2.5 m by a single-acting
    80 mm cylinder between the base and link A1 (issue 13's example), pump 5 L/min,
    relief at 250 bar (the load needs 147 bar at the bottom), lowering through a
    0.5 mm^2 valve.
  sources:
    - "stages = 2, link.length = 2 m (n L = 4 m), link.mass = 30 kg: assumption (a steel double-scissor table of 1.5-2.5 m working range)"
    - "platform.mass = 1500 kg (deck and rated load): assumption"
    - "drive.from = ground (2.2 m, 0.1 m), drive.to = A1 at 0.6 of its length: assumption, chosen so that the cylinder extends while raising, with no dead point between 1.5 and 2.5 m"
    - "cylinder bore 80 mm, rod 45 mm, closed length 0.9 m, stroke 0.85 m, dead volume 0.1 L: a standard 80/45 cylinder (assumption); the table needs 1.14-1.42 m. Holding pressure 147 bar at 1.5 m: with the seals' drag and the start-up surge the raise peaks below 90 % of the relief (a 63 mm bore would hold 237 bar there and open the relief on every start)"
    - "cylinder.friction = 1.6e5 N*s/m: assumed lumped viscous seal and valve damping, giving the oil-spring mode (about 3 Hz) a damping ratio near 0.2; with the seals' 200 N*s/m alone the platform rings for tens of seconds"
    - "fluid: bulk modulus 1.2 GPa (mineral oil with little air), density 870 kg/m^3"
    - "hose.volume = 0.3 L, pump 5 L/min (the platform rises at 0.08 m/s near the bottom, 0.05 m/s near the top, the start-up surge briefly 0.14 m/s: below EN 1570-1's 0.15 m/s), relief 250 bar, lowering valve 0.5 mm^2 with Cd 0.62: assumptions (a small power pack)"
  stages: 2
  link: {length: 2 m, mass: 30 kg}
  platform: {mass: 1500 kg}
  slider: {mass: 10 kg}
  drive:
    type: hydraulic
    from: {ground: [2.2 m, 0.1 m]}
    to: {link: A1, at: 0.6}
    cylinder: {bore: 80 mm, rod: 45 mm, closed_length: 0.9 m, stroke: 0.85 m,
               dead_volume: 0.1 L, friction: 1.6e5 N*s/m}
    fluid: {bulk_modulus: 1.2 GPa, density: 870 kg/m^3}
    hose: {volume: 0.3 L}
    pump: {flow: 5 L/min, relief_pressure: 250 bar}
    lowering_valve: {area: 0.5 mm^2, discharge_coefficient: 0.62}
scenario:
  initial_height: 1.5 m
  target_height: 2.5 m
  duration: 20 s
  output_step: 0.01 s
  formulation: exact
