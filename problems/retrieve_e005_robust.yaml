name: retrieve-e005-robust      # Fig. 5's retrieval, one design for five sampled systems
description: >
  retrieve_e005.yaml (Fig. 5: 1000 -> 500 in 0.1 orbit on e = 0.05 from beta0' = 2, the
  1 cm/s offset mechanism with a 1 s lag, noisy sensors, min_damping 0.1) designed for five
  systems sampled beside the nominal: EA uniform within +-10 %, the initial separation
  rate normal about the nominal with sigma 0.5 %. One profile and one gain set; every
  constraint holds in every scenario; the objective is their mean
  (sweeps/retrieve_e005_robust_monte_carlo.yaml replays both designs on 200 samples).
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
orbit: {e: 0.05}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
control:
  # The stage below (1 cm/s over ±0.1 m) is a lead screw driven by a stepper with its own
  # position loop: about 0.16 Hz of bandwidth, a first-order lag of 1 s.
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0, time_constant_s: 1.0}
  # The reel's tension loop, stated, not designed: Q_l = -mu_l (l' - l0') - nu_l (l - l0 -
  # d), 1.6 N per m/s at Table 1's scales (as in retrieve3.yaml). It damps the tether's
  # axial vibration that the retrieval excites (583 rad per rad near the end; zeta 0.015
  # with mu_l = 10, 0.09 with 60). Measured with the mechanism below: after 4 rounds
  # refinement stopped at 1.7e-3 with mu_l = 10 and 4.0e-4 with 30; with 60 it reaches
  # its 1e-4 tolerance in 6 (9.9e-5, 53 IPOPT iterations), to the same gains within 1 %.
  tension: {mu_l: 60.0, nu_l: 0.002}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # The mechanism and the tether. The attachment point rides a small stage at the tip
    # of each 9 m arm: a lead-screw stage of this size moves ~1 cm/s over ±0.1 m, and a
    # 1 mm aramid or UHMWPE tether (break ~300 N) works at 100 N with a safety factor of
    # 3. The speed, with the noise's reserve (noise over the lag: 1.8 of the 2.03 allowed,
    # L_ref Ω units), binds and sets nu_alpha, mu_phi and nu_phi; the damping requirement
    # sets mu_alpha (rate feedback, the noisiest): with min_damping stated the derivative
    # gains have no default floor (with the old floor of 0.05 it ended there, warned).
    # The stroke (7.5 mm used) and the tension (5.4 N) do not bind here.
    max_offset_speed_m_s: 0.01
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
    # What the law feeds back (1 sigma): a small-satellite star tracker's 18 arcsec, and a
    # fibre-optic gyro's angle random walk of 0.003 deg/sqrt(h) read at 1 Hz (5e-5 deg/s).
    attitude_noise_deg: 0.005
    rate_noise_deg_s: 5.0e-5
    min_damping: 0.1            # a pitch or roll mode less damped is not a design
  mesh: {intervals: 100, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 6}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
  scenarios:
    samples:
      count: 5
      seed: 33
      parameters:
        EA: {distribution: uniform, low: 0.9, high: 1.1}
        separation_rate: {distribution: normal, mean: 1.0, std: 0.005}
    objective: mean
