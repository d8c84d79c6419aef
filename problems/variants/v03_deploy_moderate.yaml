name: v03-deploy-moderate
description: A moderate deployment 300 -> 1500 in 0.25 orbit from beta0' = 120, the profile only, with Fig. 3's gains.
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
initial: {spin_rate: 120.0}
tethers:
  - {law: sine, from: 300, to: 1500, orbits: 0.25}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.001, nu_phi: 1.0}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 0.5}
optimize:
  free: [profile]
