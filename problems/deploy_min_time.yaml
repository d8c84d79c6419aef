name: deploy-min-time            # the fastest deployment 200 -> 2000 from beta0' = 280
description: >
  Two-body deployment from l0 = 200 to 2000 (900 m to 9000 m) in 0.25 orbit by the
  sine law (eq. 2), from β0' = 280, with offset and tension control (eq. 17) through
  deploy.yaml's mechanism and designed gains, and a reel whose brake and speed have limits.
  The paper reports β' 280 -> 2.12, strain 0.0875 -> 8.7e-4 and steady-state
  |χ|, |φ|, |γ|, |η| of 2.5e-3, 1.5e-4, 3.5e-3, 2.2e-4 deg.
system:
  bodies: 2
  C: 1.0e8
  f: [1.0]
  g: [1.0]
  K1: -0.5
  K2: 0.3
  offset: 2.0
  scales: {mass: 25.0, length: 4.47213595, rate: 0.0011}   # Table 1: m2, L_ref = sqrt(Ix/m2), Ω
orbit: {e: 0.0}
initial:
  spin_rate: 280.0
  rates: {chi: 0.001, phi: 0.001, gamma: 0.001, eta: 0.001}
  separation_rate: law        # l' starts at the commanded rate (l'_j0 = l'_je)
tethers:
  - {law: sine, from: 200, to: 2000, orbits: 0.25, start: 0.0}
control:
  # deploy.yaml's designed gains and its 0.1 s voice-coil stage, fixed here (as in
  # deploy_profile.yaml): the fastest deployment that controller and mechanism allow.
  offset: {mu_alpha: 0.006791, nu_alpha: 4.665776, mu_phi: 0.002617, nu_phi: 0.090247, time_constant_s: 0.1}
  tension: {mu_l: 10.0, nu_l: 0.002}
simulate: {orbits: 1.0, samples_per_orbit: 2000, rtol: 1.0e-8, atol: 1.0e-10}
optimize:                     # tssopt solve (docs/optimize.md)
  free: [profile, duration]
  objective: {time: 1.0, effort: 1.0e-4}       # the paper's 0.25 orbit is the reference
  constraints:
    min_strain: 1.0e-6
    spin_margin: 0.1
    # The reel: |l0'| <= 5000 per rad (24.6 m/s at Table 1's scales), and a brake sized
    # for the paper's sine law, which starts at 10.5 kW (1183 N at 8.9 m/s), with 5 %
    # margin. Either deployment takes 0.61 MJ out through it (∫|T l0'| dt, measured).
    # The paper's gains with an ideal mechanism and no power limit braked at up to 29 kW
    # (0.0713 orbit); a 33 kW limit here no longer binds (19.5 kW used, 0.0825 orbit:
    # the objective's effort term takes some of the time back; sweeps/min_time_reel.yaml).
    max_rate: 5000.0
    max_reel_power_W: 11000.0
    # deploy.yaml's mechanism and tether: a voice-coil stage at the tip of each 9 m arm
    # (±25 mm at 0.1 m/s, a 0.1 s lag) and a nylon line worked at 1300 N (break ~3.5 kN).
    # With the noise's reserve the offsets use all of the speed at the start.
    max_offset_speed_m_s: 0.1
    max_offset_stroke_m: 0.025
    max_tension_N: 1300.0
    attitude_noise_deg: 0.005   # as deploy.yaml: a star tracker and a fibre-optic gyro
    rate_noise_deg_s: 5.0e-5
    # No min_damping: with the gains fixed it is a check, not a condition. The least damped
    # roll mode after this deployment has 0.099 (deploy.yaml designed the gains for 0.1 on
    # its own profile), reported with a warning; to ask more, free the gains.
  # The reel steps its speed at the start (its inertia neglected; within |l0'| <= 5000
  # and the brake's power): the design chooses the rate it leaves at, the satellites
  # start at the law's. Held to the law's rate (initial_rate: law) this deployment takes
  # 0.186 orbit, objective 0.744 (measured 2026-12-22).
  boundary: {initial_rate: step}
  duration: {min: 0.01, max: 0.5}
  mesh: {intervals: 150, degree: 3}
  refine: {tolerance: 1.0e-3, rounds: 6}
  guess: smooth
