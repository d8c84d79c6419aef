name: v02-retrieve-unequal
description: Retrieval 1000 -> 500 in 0.1 orbit from beta0' = 2 with satellite 1 twice as heavy as satellite 2 (f = 2), profile and offset gains.
system:
  bodies: 2
  C: 1.0e8
  f: [2.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}
orbit: {e: 0.0}
initial: {spin_rate: 2.0}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.5}
optimize:
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}
  constraints: {max_offset_speed_m_s: 0.01, max_offset_stroke_m: 0.1, max_tension_N: 100.0}
