name: retrieve-e005-robust-monte-carlo
description: >
  Fig. 5's retrieval with its 1 s offset mechanism and noisy sensors on systems drawn from
  the distributions retrieve_e005_robust.yaml designs for (EA uniform within +-10 %, the
  initial separation rate normal with sigma 0.5 %), plus the reel's speed within +-1 % of
  the commanded and its lag up to 0.05 s. Two designs are replayed, unchanged, on the same
  200 samples: the nominal one (retrieve_e005.yaml) and the robust one. Events: a tether
  goes slack, the spin condition is lost, the simulation fails; their rates come with
  95 % (Clopper-Pearson) intervals.
base: ../retrieve_e005_robust.yaml
command: replay
designs:
  nominal: {solve: ../retrieve_e005.yaml}
  robust: {solve: ../retrieve_e005_robust.yaml}
samples:
  count: 200
  seed: 2005
  parameters:
    system.C: {distribution: uniform, low: 0.9, high: 1.1, relative: true}          # EA ±10 %
    initial.separation_factor: {distribution: normal, mean: 1.0, std: 0.005}
    control.reel.rate_factor: {distribution: uniform, low: 0.99, high: 1.01}        # ±1 %
    control.reel.lag_s: {distribution: uniform, low: 0.0, high: 0.05}
