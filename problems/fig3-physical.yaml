name: fig3-physical           # Fig. 3's deployment stated in SI units (Table 1)
description: >
  The system of Table 1 in physical units: 25 kg satellites with Ix = 500 kg m²,
  9 m offsets, EA = 1.4e4 N, Ω = 0.0011 rad/s, deploying 900 m -> 9000 m in 0.25
  orbit. Nondimensionally this is C = 1.035e8, r̂ = 2.012, l0 = 201.2 -> 2012 (the
  paper rounds to 1e8, 2, 200 -> 2000).
system:
  bodies: 2
  physical:
    mass: 25.0                          # kg, every satellite
    inertia: [500.0, 652.173913043478, 304.347826086957]   # kg m²: K1 = -0.5, K2 = 0.3
    offset: 9.0                         # m
    EA: 1.4e4                           # N
    mean_motion: 0.0011                 # rad/s
orbit: {e: 0.0}
initial:
  spin_rate: 280.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:
  - {law: sine, from: 900.0, to: 9000.0, orbits: 0.25}   # metres
control:                                # gains are nondimensional (see fig3.yaml)
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.001, nu_phi: 1.0}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
