name: deploy-profile             # optimal deployment profile for Fig. 3 (Kumar & Yasaka 2005)
description: >
  Two-body deployment from l0 = 200 to 2000 (900 m to 9000 m) in 0.25 orbit by the
  sine law (eq. 2), from β0' = 280, with offset and tension control (eq. 17).
  The paper reports β' 280 -> 2.12, strain 0.0875 -> 8.7e-4 and steady-state
  |χ|, |φ|, |γ|, |η| of 2.5e-3, 1.5e-4, 3.5e-3, 2.2e-4 deg.
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
orbit: {e: 0.0}
initial:
  spin_rate: 280.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
  separation_rate: law        # l' starts at the commanded rate (l'_j0 = l'_je)
tethers:
  - {law: sine, from: 200, to: 2000, orbits: 0.25, start: 0.0}
control:
  # The gains-only optimum of Fig. 3 for the ideal mechanism (what deploy.yaml designed
  # before it had a mechanism: every gain on a bound of optimize.gains; the baseline of
  # this file is therefore the sine law with these gains):
  offset: {mu_alpha: 2.0, nu_alpha: 10.0, mu_phi: 0.5, nu_phi: 50.0}
  tension: {mu_l: 100.0, nu_l: 0.0}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  # The deployment profile alone for those gains (deploy.yaml designs profile and gains
  # together, for a real mechanism).
  free: [profile]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}
  constraints: {min_strain: 1.0e-6, spin_margin: 0.1}
  mesh: {intervals: 150, degree: 3}
  refine: {tolerance: 1.0e-3, rounds: 2}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
