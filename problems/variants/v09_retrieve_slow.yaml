name: v09-retrieve-slow
description: A slow retrieval 1500 -> 800 in 0.3 orbit from beta0' = 3, profile and offset gains with the default gain bounds.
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
initial: {spin_rate: 3.0}
tethers:
  - {law: sine, from: 1500, to: 800, orbits: 0.3}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.6}
optimize:
  free: [profile, offset_gains]
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}
