name: min-time-reel-spin
description: >
  How the shortest safe deployment 200 -> 2000 (deploy_min_time.yaml: tethers taut,
  β' >= 1.1·√3|cos β|) depends on the reel-rate limit |l0'| and on the initial spin
  rate β0'. Below β0' ≈ 280 no deployment to 2000 keeps the spin condition (eq. 10), so
  the grid starts there. Each point is one `tssopt solve`.
base: ../deploy_min_time.yaml
command: solve
# Some of these minimum-time problems make IPOPT wander for many minutes (measured: at
# |l0'| <= 3500 and β0' = 350 it was still at inf_du 3e10 after 40 iterations, 45 s).
# A wall-time limit per IPOPT call ends such a solve as failed with its last iterate
# written (machine-dependent: the converged points here took 20-72 s on 2 cores), and
# timeout_s stops any point that still runs after 10 minutes.
set: ["optimize.solver.max_wall_time=120"]
timeout_s: 600
grid:
  # (A 10000 column was measured too: none of its three points converged, 14 minutes of
  # the 26 the 12 points took on 2 workers.)
  optimize.constraints.max_rate: [2500, 3500, 5000]
  initial.spin_rate: [280, 350, 450]
