name: retrieve-dyneema         # Fig. 5's optimal retrieval on a Dyneema-class tether with mass
description: >
  retrieve_e005.yaml (Fig. 5: 4.47 km -> 2.24 km in 0.1 orbit on e = 0.05 from β0' = 2,
  noisy sensors, the reel's tension loop) designed on a tether with mass: a Dyneema-class
  line (UHMWPE, E = 105 GPa, 975 kg/m³) of Table 1's EA = 1.4e4 N is a 0.41 mm line of
  0.13 kg/km, 0.58 kg for the whole 4.47 km, all deployed at the start and taken onto
  satellite 1's reel; 4 elements (3 beads) per tether. The retrieval bows the line (8 m) and pumps its
  transverse modes (about 15 times the spin rate), which the offsets see through the
  tether's end angle: Fig. 5's 1 cm/s lead screw with a 1 s lag cannot hold its
  satellites on it (IPOPT's restoration failed after 118 iterations), so this file flies
  deploy.yaml's 0.1 s voice-coil stage (0.1 m/s). Two collocation rounds, the mesh capped
  at 220 intervals: refinement of the tether's vibration does not reach its tolerance in
  useful time (docs/design-notes.md, "Tethers with mass"), so the design stands on its
  replay on the full model; μα ends on the edge of its round's trust region (a third
  round took it below the damping requirement).
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
  # 0.13 kg/km in units of m2 / L_ref = 25 kg / 4.472 m; the whole tether is deployed at the
  # start (tether_length defaults to the largest l0, 1000), its reel on satellite 1.
  tether_density: 2.3255e-5
orbit: {e: 0.05}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
model: {tether: beads, elements: 4}   # transverse frequencies within 3.6 % of the string's
control:
  # A voice-coil stage (deploy.yaml's): a first-order lag of 0.1 s, 0.1 m/s over ±0.1 m.
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0, time_constant_s: 0.1}
  # The reel's tension loop, stated, not designed (as in retrieve_e005.yaml): it damps
  # the tether's axial vibration that the retrieval excites.
  tension: {mu_l: 60.0, nu_l: 0.002}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # The mechanism and the tether: the voice-coil stage above; the 0.41 mm line breaks
    # near 490 N (3.5 % of EA), so 100 N keeps a safety factor of 4.9; the sensors of
    # retrieve_e005.yaml.
    max_offset_speed_m_s: 0.1
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
    # What the law feeds back (1 sigma): a small-satellite star tracker's 18 arcsec, and a
    # fibre-optic gyro's angle random walk of 0.003 deg/sqrt(h) read at 1 Hz (5e-5 deg/s).
    attitude_noise_deg: 0.005
    rate_noise_deg_s: 5.0e-5
    min_damping: 0.1            # a pitch or roll mode less damped is not a design
  mesh: {intervals: 150, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 1, max_intervals: 220}   # two rounds (description)
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
