name: deploy-min-time            # the fastest deployment 200 -> 2000 from beta0' = 280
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
  # Table 1's row for Fig. 3 lost its gains in OCR: only mu_phi = 0.001, nu_phi = 1 and a
  # trailing "= 0.002" survive. Our choices: mu_alpha, nu_alpha as in Fig. 4; the trailing
  # 0.002 read as nu_l; mu_l = 10 damps the tether's axial vibration that the sine law's
  # start excites (without it the tether goes slack after deployment, strain -1.2e-4;
  # with mu_l = 1 it stays taut but the vibration still ripples the strain by ±40 %).
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.001, nu_phi: 1.0}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, duration]
  objective: {time: 1.0, effort: 1.0e-4}       # the paper's 0.25 orbit is the reference
  constraints: {min_strain: 1.0e-6, spin_margin: 0.1, max_rate: 5000.0}
  duration: {min: 0.01, max: 0.5}
  mesh: {intervals: 100, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 3}
  guess: smooth
