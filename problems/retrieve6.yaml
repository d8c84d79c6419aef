name: retrieve6                  # optimal six-body retrieval: Fig. 4's manoeuvre on a longer chain
description: >
  Six-body retrieval from l0 = 1000 to 500 (4500 m to 2250 m) on all five tethers in
  0.1 orbit, from β0' = 2: the manoeuvre of Fig. 4 (retrieve3.yaml) on six equal
  satellites. tssopt solve designs the length profile for offset gains stated for six
  bodies; the mechanism is ideal (no lag, no sensor noise), within retrieve3.yaml's
  speed, stroke and tension limits. Measured (2026-12-21): 23 IPOPT iterations over 4
  rounds to 157 intervals (error 8.8e-5), objective 0.994 of the sine law's, least
  damping 0.32, replay within 6.2e-4; 121-139 s warm.
system:
  bodies: 6
  C: 1.0e8
  f: [1.0, 1.0, 1.0, 1.0, 1.0]
  g: [1.0, 1.0, 1.0, 1.0, 1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
orbit: {e: 0.0}
initial:
  spin_rate: 2.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
tethers:                      # one entry applies to all five tethers
  - {law: sine, from: 1000, to: 500, orbits: 0.1, start: 0.0}
control:
  # Fig. 4's gains (retrieve3.yaml's start) leave six bodies with an unstable pitch/roll
  # mode. These came from a grid over the four gains on this chain (least damping 0.26
  # there, with the reel's loop at 30); with the loop below the replay's least damped mode
  # has ζ = 0.34 under the sine law and 0.32 under the optimum.
  offset: {mu_alpha: 0.01, nu_alpha: 1.0, mu_phi: 0.005, nu_phi: 0.5, time_constant_s: 0.0}
  # The reel's tension loop, 8.3 N per m/s at Table 1's scales. It damps the tethers'
  # axial vibration the retrieval excites (232 rad per rad, ζ 0.07 with mu_l = 120), whose
  # ringing sets the mesh. Measured, 50 intervals and refinement to 1e-4: with mu_l = 120
  # four rounds ended at 1.8e-4 (25 IPOPT iterations, 171 intervals, about 150 s warm);
  # with mu_l = 300 four rounds reach 8.8e-5 on 157 intervals.
  tension: {mu_l: 300.0, nu_l: 0.002}
simulate: {orbits: 0.5, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile]
  objective: {attitude: 1.0, effort: 1.0e-2}   # each term relative to its reference
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}   # offsets torque pitch and roll only
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # retrieve3.yaml's mechanism and tethers: a ~1 cm/s lead-screw stage over ±0.1 m at
    # each arm's tip, 1 mm lines worked at 100 N. None binds: the offsets use 4 % of the
    # speed and 1 % of the stroke, the tethers 39 % of the tension.
    max_offset_speed_m_s: 0.01
    max_offset_stroke_m: 0.1
    max_tension_N: 100.0
    min_damping: 0.1            # checked on the stated gains
  # 50 intervals, then refinement. Starting on 150 intervals cost more (first round 10
  # iterations in 69 s, then two rounds: 186 s in all).
  mesh: {intervals: 50, degree: 3}
  refine: {tolerance: 1.0e-4, rounds: 3}
  # MUMPS orders this chain's KKT matrix by nested dissection (METIS: tssopt's default
  # from four bodies, the quasi-dense AMD below; docs/optimize.md). Measured here, two
  # pairs of warm runs, the same 23 iterations: IPOPT 59.5 and 67.2 s against 84.7 and
  # 87.2 s with AMD, the first round's 9 iterations 9.6-10.1 s against 17.3-19.6 s.
  guess: smooth               # the sine law ends with an acceleration jump (see docs/optimize.md)
