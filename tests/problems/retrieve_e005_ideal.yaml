# A test fixture, not a bundled design: Fig. 5's retrieval with the ideal mechanism of
# eq. (17) (no lag, exact measurements), as problems/retrieve_e005.yaml was before it
# stated its mechanism's lag and sensor noise (CHANGELOG). Its free gains να, νφ end on
# their bounds (warned): nothing in an ideal mechanism makes stiffer feedback costly.
# The default suite uses it as a fast, well-known two-body design.
name: retrieve-e005-ideal       # Fig. 5's retrieval, ideal mechanism (test fixture)
description: >
  Two-body retrieval from l0 = 1000 to 500 in 0.1 orbit on an orbit of eccentricity
  0.05, from β0' = 2 at perigee, with offset control: "high system performance".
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
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
  # The reel's tension loop, stated, not designed (as in deploy.yaml): Q_l = -mu_l (l' - l0')
  # - nu_l (l - l0 - d) damps the tether's axial vibration that the retrieval excites,
  # zeta ~ 0.02 at its 460 rad per rad. Without it (the paper's Fig. 5) that vibration
  # rings to the window's end, which no mesh of this size resolves: refinement stopped
  # at 2.7e-4 against its 1e-4 tolerance; with it, 8.0e-5 (measured, CHANGELOG).
  tension: {mu_l: 10.0, nu_l: 0.002}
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
    # 3. The speed limit binds at the first instant and sets mu_alpha and mu_phi; the
    # stroke (9 mm used) and the tension (5.4 N) do not bind here.
    max_offset_speed_m_s: 0.01
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
  mesh: {intervals: 100, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 4}
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
