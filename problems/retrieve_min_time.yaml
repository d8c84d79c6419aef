name: retrieve-min-time          # the fastest retrieval for the nominal system
description: >
  The minimum-time retrieval of two Table 1 satellites, 1000 -> 500 from beta0' = 2, with
  the reel at |l0'| <= 3000 per rad and no tension loop, designed for the nominal system
  (the reel steps its speed at the start, boundary.initial_rate: step), through the
  default settle of 0.1 orbit after the reel stops. retrieve_min_time_robust.yaml is the
  same designed with margins; sweeps/retrieve_min_time_monte_carlo.yaml replays both.
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1
orbit: {e: 0.0}
initial: {spin_rate: 2.0}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.3}
optimize:
  free: [profile, duration]
  objective: {time: 1.0, effort: 1.0e-4}
  constraints: {max_rate: 3000.0}
  boundary: {initial_rate: step}   # the reel steps its speed at the start
  duration: {min: 0.01, max: 0.5}
