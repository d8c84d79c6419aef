name: min-time-reel
description: >
  How the shortest safe deployment 200 -> 2000 from β0' = 280 (deploy_min_time.yaml:
  tethers taut, β' >= 1.1·√3|cos β|, deploy.yaml's mechanism and gains) depends on the
  reel: its brake's power |T l0'| and its rate |l0'|. The deployment starts paying out at
  the sine law's rate (8.9 m/s against 1183 N: 10.5 kW), so no brake below that can
  start it; with 33 kW the design brakes at 19.5 kW at most (measured), so the limit no
  longer binds. Each point is one `tssopt solve`.
base: ../deploy_min_time.yaml
command: solve
# A wall-time limit per IPOPT call ends a solve that wanders as failed with its last
# iterate written (machine-dependent), and timeout_s stops any point that still runs
# after 10 minutes.
set: ["optimize.solver.max_wall_time=120"]
timeout_s: 600
grid:
  optimize.constraints.max_reel_power_W: [11000, 16500, 22000, 33000]
  optimize.constraints.max_rate: [2500, 5000]
