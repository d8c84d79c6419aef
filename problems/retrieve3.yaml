name: retrieve3                  # optimal three-body retrieval for Fig. 4 (Kumar & Yasaka 2005)
description: >
  Three-body retrieval from l0 = 1000 to 500 (4500 m to 2250 m) on both tethers in
  0.1 orbit, from β0' = 2, with offset control through a 1 cm/s mechanism and the reel's
  tension loop; tssopt solve designs the profile and the offset gains together, within the
  default gain bounds. The paper reports β' 2 -> 10.3 (eq. 15: 11) and strain
  1.5e-4 -> 7.8e-4 (eq. 3: 1e-3).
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
  offset: {mu_alpha: 0.1, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
  # The reel's tension loop, stated, not designed (as in retrieve_e005.yaml): Q_l = -mu_l
  # (l' - l0') - nu_l (l - l0 - d), 0.8 N per m/s at Table 1's scales. It damps the two
  # tethers' axial vibration that the retrieval excites (775 and 448 rad per rad, zeta 0.058
  # and 0.034 with mu_l = 30). Measured with the mechanism below and 6 rounds, refinement
  # ends at 9.2e-4 without the loop (139 IPOPT iterations), 3.5e-4 with mu_l = 10 (zeta
  # 0.019 and 0.011; 146) and 8.1e-5 with mu_l = 30, within its 1e-4 tolerance (126), to
  # the same objective, 0.0439.
  tension: {mu_l: 30.0, nu_l: 0.002}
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
    # The speed limit binds at the first instant and sets mu_alpha and mu_phi; nu_alpha
    # and nu_phi end on their default upper bounds (warned): the angles are too small for
    # an ideal mechanism's stroke or speed to bind them (a lagged mechanism with noisy
    # sensors is what sets them: retrieve_e005_mechanism.yaml, docs/optimize.md). The stroke
    # (3.6 mm used) and the tension (8.9 N) do not bind here.
    max_offset_speed_m_s: 0.01
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
  mesh: {intervals: 100, degree: 3}
  # Six rounds: after the start layer (rounds 1-2) the ringing where the reel stops takes
  # one more round each time it moves on to the next interval (docs/optimize.md).
  refine: {tolerance: 1.0e-4, rounds: 6}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
