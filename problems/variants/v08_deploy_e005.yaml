name: v08-deploy-e005
description: A deployment 500 -> 1000 in 0.2 orbit from beta0' = 20 on an orbit of e = 0.05, the profile only.
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1

orbit: {e: 0.05}
initial: {spin_rate: 20.0}
tethers:
  - {law: sine, from: 500, to: 1000, orbits: 0.2}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.5}
optimize:
  free: [profile]
