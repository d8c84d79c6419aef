name: fig3-uncontrolled       # Kumar & Yasaka (2005) Fig. 3 without control
description: >
  Two-body deployment from l0 = 200 to 2000 (900 m to 9000 m) in 0.25 orbit by the
  sine law (eq. 2), from β0' = 280, without control: the attitude grows large
  during the deployment, which is why the paper introduces eq. (17).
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
control:                      # all gains zero: "the system amplitudes become quite high"
  offset: {mu_alpha: 0.0, nu_alpha: 0.0, mu_phi: 0.0, nu_phi: 0.0}
  tension: {mu_l: 0.0, nu_l: 0.0}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
