name: fig5-retrieve-e005      # Kumar & Yasaka (2005) Fig. 5 and Table 1
description: >
  Two-body retrieval from l0 = 1000 to 500 in 0.1 orbit on an orbit of eccentricity
  0.05, from β0' = 2 at perigee, with offset control: "high system performance".
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
orbit: {e: 0.05}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
  tension: {mu_l: 0.0, nu_l: 0.0}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
