name: retrieve-min-time-robust   # the fastest retrieval that survives the real tether and state
description: >
  The minimum-time retrieval of problems/variants/v05_min_time_retrieval.yaml (two Table 1
  satellites, 1000 -> 500 from beta0' = 2, |l0'| <= 3000 per rad, no tension loop), designed
  with margins: optimize.uncertainty states the default errors (EA +-10 %, the initial
  separation and spin rates +-1 %, the attitude rates from none to twice the nominal), and
  the design keeps every constraint at each corner, through the default settle of 0.1 orbit
  after the reel stops. Its nominal design (retrieve_min_time.yaml) goes slack at the
  corners of EA, the separation rate and the reel's speed
  (sweeps/retrieve_min_time_monte_carlo.yaml).
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1
orbit: {e: 0.0}
initial: {spin_rate: 2.0}
tethers:
  - {law: sine, from: 1000, to: 500, orbits: 0.1}
control:
  offset: {mu_alpha: 0.2, nu_alpha: 1.0, mu_phi: 0.05, nu_phi: 5.0}
simulate: {orbits: 0.3}
optimize:
  free: [profile, duration]
  objective: {time: 1.0, effort: 1.0e-4}
  constraints: {max_rate: 3000.0}
  boundary: {initial_rate: step}   # the reel steps its speed at the start (as the nominal)
  duration: {min: 0.01, max: 0.5}
  uncertainty: {}             # the defaults (docs/optimize.md, "Robust designs and margins")
