name: v06-min-time-deploy
description: The fastest deployment 300 -> 1200 from beta0' = 60 with the reel at |l0'| <= 2000.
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
initial: {spin_rate: 60.0}
tethers:
  - {law: sine, from: 300, to: 1200, orbits: 0.25}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.001, nu_phi: 1.0}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 0.5}
optimize:
  free: [profile, duration]
  objective: {time: 1.0, effort: 1.0e-4}
  constraints: {max_rate: 2000.0}
  duration: {min: 0.01, max: 0.5}
