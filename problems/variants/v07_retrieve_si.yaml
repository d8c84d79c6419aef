name: v07-retrieve-si
description: A retrieval stated in SI units - Table 1's 25 kg satellites with 9 m arms, 4500 m -> 2700 m in 0.1 orbit from beta0' = 2, profile and offset gains, the mechanism and tether in SI.
system:
  bodies: 2
  physical:
    mass: 25.0
    inertia: [500.0, 652.173913043478, 304.347826086957]
    offset: 9.0
    EA: 1.4e4
    mean_motion: 0.0011
orbit: {e: 0.0}
initial: {spin_rate: 2.0}
tethers:
  - {law: sine, from: 4500.0, to: 2700.0, orbits: 0.1}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.5}
optimize:
  free: [profile, offset_gains]
  objective: {attitude: 1.0, effort: 1.0e-2}
  attitude_weights: {chi: 1.0, phi: 1.0, gamma: 0.0, eta: 0.0}
  constraints: {max_offset_speed_m_s: 0.01, max_offset_stroke_m: 0.1, max_tension_N: 100.0}
