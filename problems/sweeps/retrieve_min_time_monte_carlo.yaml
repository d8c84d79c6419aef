name: retrieve-min-time-monte-carlo
description: >
  The minimum-time retrieval 1000 -> 500 from beta0' = 2 (|l0'| <= 3000 per rad, no tension
  loop) on systems known as the bundled robust design assumes: EA within +-10 %, the
  initial separation and spin rates within +-1 %, the attitude rates from none to twice
  the nominal, the reel's speed within +-1 % of the commanded and its lag up to 0.05 s.
  Two designs are replayed, unchanged, on the same 200 samples: the nominal
  one (retrieve_min_time.yaml, optimal for the nominal system) and the one
  designed with margins (retrieve_min_time_robust.yaml). Each replay runs 0.3 orbit, past
  the 0.1 orbit after the reel stops. Events: a tether goes slack, the spin condition is
  lost, the simulation fails; their rates come with 95 % (Clopper-Pearson) intervals.
base: ../retrieve_min_time_robust.yaml
command: replay
designs:
  nominal: {solve: ../retrieve_min_time.yaml}
  robust: {solve: ../retrieve_min_time_robust.yaml}
samples:
  count: 200
  seed: 33
  parameters:
    system.C: {distribution: uniform, low: 0.9, high: 1.1, relative: true}          # EA ±10 %
    initial.separation_factor: {distribution: uniform, low: 0.99, high: 1.01}       # ±1 %
    initial.spin_rate: {distribution: uniform, low: 0.99, high: 1.01, relative: true}
    initial.rates.chi: {distribution: uniform, low: 0.0, high: 0.002}
    initial.rates.phi: {distribution: uniform, low: 0.0, high: 0.002}
    initial.rates.gamma: {distribution: uniform, low: 0.0, high: 0.002}
    initial.rates.eta: {distribution: uniform, low: 0.0, high: 0.002}
    control.reel.rate_factor: {distribution: uniform, low: 0.99, high: 1.01}        # ±1 %
    control.reel.lag_s: {distribution: uniform, low: 0.0, high: 0.05}
