name: v04-retrieve3-short
description: A short three-body retrieval 800 -> 600 on both tethers in 0.05 orbit from beta0' = 3, the profile only.
system:
  bodies: 3
  C: 1.0e8
  f: [1.0, 1.0]
  g: [1.0, 1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
orbit: {e: 0.0}
initial: {spin_rate: 3.0}
tethers:
  - {law: sine, from: 800, to: 600, orbits: 0.05}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.3}
optimize:
  free: [profile]
