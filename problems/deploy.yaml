name: deploy                     # optimal deployment for Fig. 3 (Kumar & Yasaka 2005)
description: >
  Two-body deployment from l0 = 200 to 2000 (900 m to 9000 m) in 0.25 orbit by the
  sine law (eq. 2), from β0' = 280, with offset and tension control (eq. 17). tssopt solve
  designs the profile and the offset gains together, for an offset mechanism with a lag,
  a stroke and a speed, noisy sensors and a tether with a working limit.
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
  # Table 1's row for Fig. 3 lost its gains in OCR: only mu_phi = 0.001, nu_phi = 1 and a
  # trailing "= 0.002" survive (problems/fig3.yaml reproduces the paper with them). Here
  # the offset gains are where the design starts (the paper's nu's, mu's of 0.01) and the
  # offsets move through a mechanism with a 0.1 s lag (below). The tension gains are the
  # reel's loop, stated, not designed: the trailing 0.002 read as nu_l, and mu_l = 10 damps
  # the tether's axial vibration that the sine law's start excites (without it the tether
  # goes slack after deployment, strain -1.2e-4; with mu_l = 1 it stays taut but the
  # vibration still ripples the strain by ±40 %). Set free, mu_l went to 0 and left that
  # vibration (404 rad per rad) to the mesh, which cannot resolve it (measured).
  offset: {mu_alpha: 0.01, nu_alpha: 1.0, mu_phi: 0.01, nu_phi: 1.0, time_constant_s: 0.1}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # The mechanism and the tether. At β0' = 280 the tether starts at 1183 N (strain
    # 8.7 %), and the tension makes the pitch and roll loop fast: 0.1-0.3 s periods at the
    # start. A 1 s lead-screw stage (retrieve_e005.yaml's) cannot damp that (no
    # gains found do better than 0.02-0.03, and tssopt solve warns); a voice-coil stage at
    # the tip of each 9 m arm can: ±25 mm of stroke at 0.1 m/s, with a position loop of
    # ~1.6 Hz (a 0.1 s lag). The speed, with the noise's reserve, binds and sets the gains.
    # Table 1's EA = 1.4e4 N is an elastic line, e.g. 2.5 mm of nylon (break ~3.5 kN):
    # 1300 N is a safety factor of 2.7 and leaves room for the start's 1183 N.
    max_offset_speed_m_s: 0.1
    max_offset_stroke_m: 0.025
    max_tension_N: 1300.0
    # What the law feeds back (1 sigma): a small-satellite star tracker's 18 arcsec, and a
    # fibre-optic gyro's angle random walk of 0.003 deg/sqrt(h) read at 1 Hz (5e-5 deg/s).
    attitude_noise_deg: 0.005
    rate_noise_deg_s: 5.0e-5
    min_damping: 0.1            # a pitch or roll mode less damped is not a design
  # The loop at 1183 N needs derivative gains below the default floors (0.05, 0.01).
  gains: {mu_alpha: [0.0003, 2.0], mu_phi: [0.0003, 0.5]}
  mesh: {intervals: 150, degree: 3}
  refine: {tolerance: 1.0e-3, rounds: 4}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
