name: retrieve3                  # optimal three-body retrieval for Fig. 4 (Kumar & Yasaka 2005)
description: >
  Three-body retrieval from l0 = 1000 to 500 (4500 m to 2250 m) on both tethers in
  0.1 orbit, from β0' = 2, with offset control through a 1 cm/s mechanism that lags its
  command by 1 s and feeds back noisy measurements, and the reel's tension loop; tssopt
  solve designs the profile and the offset gains together, within the default gain
  bounds. The paper reports β' 2 -> 10.3 (eq. 15: 11) and strain 1.5e-4 -> 7.8e-4
  (eq. 3: 1e-3).
system:
  bodies: 3
  C: 1.0e8
  f: [1.0, 1.0]
  g: [1.0, 1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
orbit: {e: 0.0}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:                      # one entry applies to both tethers
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
control:
  # Where the design starts: the paper's gains (Table 1). The stage below (1 cm/s over
  # ±0.1 m) is a lead screw driven by a stepper with its own position loop: about 0.16 Hz
  # of bandwidth, a first-order lag of 1 s (as in retrieve_e005.yaml).
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0, time_constant_s: 1.0}
  # The reel's tension loop, stated, not designed: Q_l = -mu_l (l' - l0') - nu_l (l - l0 -
  # d), 1.6 N per m/s at Table 1's scales. It damps the two tethers' axial vibration that
  # the retrieval excites (775 and 448 rad per rad; zeta 0.12 and 0.07 with mu_l = 60).
  # Measured with the mechanism below (and monotone warm rounds, since replaced): refinement
  # ended at 1.7e-4 with mu_l = 30 (159 IPOPT iterations, its tolerance 1e-4 not reached:
  # the ringing after the reel stops) and at 9.9e-5 with mu_l = 60 (145; 106 now), to the
  # same gains within 1 %.
  tension: {mu_l: 60.0, nu_l: 0.002}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # The mechanism and the tethers, as in retrieve_e005.yaml: the attachment point rides a
    # lead-screw stage at the tip of each 9 m arm (~1 cm/s over ±0.1 m), and each tether is
    # a 1 mm aramid or UHMWPE line (break ~300 N) worked at 100 N, a safety factor of 3.
    # The speed, with the noise's reserve, binds and sets nu_alpha, mu_phi and nu_phi; the
    # damping requirement sets mu_alpha (rate feedback, the noisiest): with min_damping
    # stated the derivative gains have no default floor. The stroke (3.6 mm used) and the
    # tension (8.8 N) do not bind here.
    max_offset_speed_m_s: 0.01
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
    # What the law feeds back (1 sigma): a small-satellite star tracker's 18 arcsec, and a
    # fibre-optic gyro's angle random walk of 0.003 deg/sqrt(h) read at 1 Hz (5e-5 deg/s).
    attitude_noise_deg: 0.005
    rate_noise_deg_s: 5.0e-5
    min_damping: 0.1            # a pitch or roll mode less damped is not a design
  mesh: {intervals: 100, degree: 3}
  # Six rounds: after the start layer and the damping conditions (rounds 1-3) the ringing
  # where the reel stops takes one more round each time it moves on (docs/optimize.md).
  refine: {tolerance: 1.0e-4, rounds: 6}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
