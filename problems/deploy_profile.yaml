name: deploy-profile             # Fig. 3's optimal deployment profile for deploy.yaml's controller
description: >
  Two-body deployment from l0 = 200 to 2000 (900 m to 9000 m) in 0.25 orbit by the
  sine law (eq. 2), from β0' = 280, with offset and tension control (eq. 17) through
  deploy.yaml's mechanism and with its designed gains; tssopt solve designs the profile.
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
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
orbit: {e: 0.0}
initial:
  spin_rate: 280.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
  separation_rate: law        # l' starts at the commanded rate (l'_j0 = l'_je)
tethers:
  - {law: sine, from: 200, to: 2000, orbits: 0.25, start: 0.0}
control:
  # The gains deploy.yaml designs with the profile for its mechanism (below), fixed here:
  # this file asks what the deployment profile alone adds to that controller (the baseline
  # is the sine law with the same gains). The reel's tension loop as in deploy.yaml.
  offset: {mu_alpha: 0.006791, nu_alpha: 4.665776, mu_phi: 0.002617, nu_phi: 0.090247, time_constant_s: 0.1}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # deploy.yaml's mechanism and tether: a voice-coil stage at the tip of each 9 m arm
    # (±25 mm at 0.1 m/s, a 0.1 s lag) and a nylon line worked at 1300 N (break ~3.5 kN).
    # With the noise's reserve the offsets use 99.9 % of the speed at the start, as in
    # deploy.yaml (the gains are its design, and the profile cannot move that instant).
    max_offset_speed_m_s: 0.1
    max_offset_stroke_m: 0.025
    max_tension_N: 1300.0
    attitude_noise_deg: 0.005   # as deploy.yaml: a star tracker and a fibre-optic gyro
    rate_noise_deg_s: 5.0e-5
    min_damping: 0.1
  mesh: {intervals: 150, degree: 3}
  refine: {tolerance: 1.0e-3, rounds: 6}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
