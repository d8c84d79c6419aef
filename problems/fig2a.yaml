name: fig2a-spin2             # Kumar & Yasaka (2005) Fig. 2a and Table 1
description: >
  Two-body array on a circular orbit spinning at β0' = 2 with fixed tethers
  (l0 = 200, i.e. 900 m), no control. The paper reports max |χ|, |φ|, |γ| of
  0.12, 0.019, 0.068 deg, strain 1.12e-5 and an attitude period of 0.686 orbits.
system:                       # nondimensional, the paper's notation (Table 1)
  bodies: 2
  C: 1.0e8                    # EA / (m2 Lref Ω²); 1.4e4 N gives 1.035e8, the paper rounds
  f: [1.0]                    # m1 / m2
  g: [1.0]                    # Ix1 / Ix2
  K1: -0.5                    # (Ix - Iy)/Iz, every satellite
  K2: 0.3                     # (Ix - Iz)/Iy
  offset: 2.0                 # r̂ = 9 m / Lref
orbit: {e: 0.0}
initial:
  spin_rate: 2.0              # β0'
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:
  - {law: constant, length: 200}
control:
  offset: {mu_alpha: 0.0, nu_alpha: 0.0, mu_phi: 0.0, nu_phi: 0.0}
  tension: {mu_l: 0.0, nu_l: 0.0}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
