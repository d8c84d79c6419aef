name: retrieve-e005-monte-carlo
description: >
  How robust is the optimal Fig. 5 retrieval (retrieve_e005.yaml: profile and offset
  gains designed for the nominal system) to what is not known before flight? The
  designed profile and gains are replayed, unchanged, on systems whose tether rigidity
  EA is off by up to ±20 %, whose mass ratio is off by up to ±10 % and whose initial
  attitude and libration rates are noisy; the sine law with Table 1's gains is replayed
  on the same samples. Events: a tether goes slack, the spin condition is lost, the
  simulation fails.
base: ../retrieve_e005.yaml
command: replay
designs:
  optimum: {solve: ../retrieve_e005.yaml}   # solved once, into OUTDIR/designs/optimum
  sine law: baseline                        # the file's own sine law and gains
samples:
  count: 100
  seed: 2005
  parameters:
    system.C: {distribution: uniform, low: 0.8, high: 1.2, relative: true}      # EA ±20 %
    system.f: {distribution: uniform, low: 0.9, high: 1.1, relative: true}      # m1/m2 ±10 %
    initial.rates.chi: {distribution: normal, mean: 0.001, std: 0.0005}
    initial.rates.phi: {distribution: normal, mean: 0.001, std: 0.0005}
    initial.rates.gamma: {distribution: normal, mean: 0.001, std: 0.0005}
    initial.rates.eta: {distribution: normal, mean: 0.001, std: 0.0005}
metrics:
  peak_chi_deg: {path: "metrics.satellites[*].max_abs_deg.chi", reduce: max}
  peak_phi_deg: {path: "metrics.satellites[*].max_abs_deg.phi", reduce: max}
  peak_gamma_deg: {path: "metrics.satellites[*].max_abs_deg.gamma", reduce: max}
