name: retrieve3                  # optimal three-body retrieval for Fig. 4 (Kumar & Yasaka 2005)
description: >
  Three-body retrieval from l0 = 1000 to 500 (4500 m to 2250 m) on both tethers in
  0.1 orbit, from β0' = 2, with offset control. The paper reports β' 2 -> 10.3
  (eq. 15: 11) and strain 1.5e-4 -> 7.8e-4 (eq. 3: 1e-3).
system:
  bodies: 3
  C: 1.0e8
  f: [1.0, 1.0]
  g: [1.0, 1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
orbit: {e: 0.0}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:                      # one entry applies to both tethers
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
control:
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
  tension: {mu_l: 0.0, nu_l: 0.0}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints: {min_strain: 1.0e-6, spin_margin: 0.1}
  # Narrower than the defaults (10x the paper's gains): with those, the closed-loop pitch and
  # roll modes of three bodies are not resolved by the initial mesh and IPOPT diverges from
  # its first step (measured); 2.5-5x the paper's gains converges in 57 iterations.
  gains: {mu_alpha: [0.05, 0.5], nu_alpha: [0.0, 3.0], mu_phi: [0.01, 0.2], nu_phi: [0.0, 15.0]}
  mesh: {intervals: 100, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 4}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
