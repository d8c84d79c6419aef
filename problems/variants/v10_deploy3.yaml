name: v10-deploy3
description: A three-body deployment 400 -> 800 on both tethers in 0.2 orbit from beta0' = 20, the profile only.
system:
  bodies: 3
  C: 1.0e8
  f: [1.0, 1.0]
  g: [1.0, 1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
orbit: {e: 0.0}
initial: {spin_rate: 20.0}
tethers:
  - {law: sine, from: 400, to: 800, orbits: 0.2}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.4}
optimize:
  free: [profile]
