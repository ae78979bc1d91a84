bondgraph: msd                      # a mass-spring-damper pushed by a step force
parameters: {m: 2.0 kg, k: "50 N/m", c: "1.5 N*s/m"}
elements:
  force:  {type: Se, effort: "10*step(0.5)"}
  j:      {type: "1"}
  mass:   {type: I, inertia: m}             # f = p / inertia
  spring: {type: C, stiffness: k}           # e = k q
  damper: {type: R, resistance: c}          # e = resistance * f
bonds: [[force, j], [j, mass], [j, spring], [j, damper]]
initial: {mass: 0.0, spring: 0.0}
outputs: [mass.f, spring.e, spring.q, damper.power]
simulate: {t_end: 5.0, dt_out: 0.01}
