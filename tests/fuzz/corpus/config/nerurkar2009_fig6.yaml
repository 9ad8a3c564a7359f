# Fig. 6 of Nerurkar, Roumeliotis & Martinelli (ICRA 2009), Sec. VI: the RMS error of the robots'
# orientation estimates over 30 runs, for the centralized EKF, dMAP with the DCG to convergence and
# dMAP with the DCG stopped after N iterations. 18 robots on phase-shifted sinusoids, measuring
# v and ω and the distance and bearing to every other robot. The motion is planar; the
# estimators are mrloc's 3-D ones. Fig. 5 (nerurkar2009-fig5) is the same study in position: run both
# with one --out to share the runs (docs/reproduction.md).
study:
  title: "Nerurkar 2009 Fig. 6: RMS orientation, 18 robots"  # plot and table title
  trials: 30                      # runs (paper)
  seed: 2009                      # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, ekf, dmap, dmap-approx]  # approaches 1-3 of Sec. VI (paper), dead reckoning for reference (mrloc)
  variants: [as-is]               # the distance and bearing rows as simulated
  robot: 0                        # 0: the RMS over every robot of the team (paper)
  table_steps: [0, 100, 200, 300, 400, 449]  # steps tabulated in summary.md (mrloc)
  plot_every: 10                  # plot every 10th step (paper)
  metrics: [rot_rms]              # RMS orientation error, the angle of R_hat^T R in rad (paper: the heading)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
  crlb: false                     # no filtering CRLB: it bounds one robot's std, these figures plot the team's RMS (mrloc)
simulate:
  robots: 18                      # team size (paper)
  steps: 449                      # 450 time steps, k = 0..449 (paper)
  dt: 0.05                        # s per step (paper)
  path: sinusoid                  # phase-shifted sinusoids (paper; shape: mrloc)
  speed: 4.0                      # m/s along x: 90 m in 22.5 s (the paper's 90 m; speed: mrloc)
  spacing: 1.2                    # m between neighbouring robots' centre lines: 18 robots in ~25 m (mrloc)
  amplitude: 2.0                  # m, lateral amplitude (mrloc)
  period: 10.0                    # s, lateral period (mrloc)
  climb: 0.0                      # planar motion (paper)
  range: 1000.0                   # every robot sees every other (paper)
  drop_fraction: 0                # no measurement dropped (paper)
  both_directions: true           # each robot measures every other: N(N-1) per step (paper)
  type: bearing                   # bearing to every other robot (paper) ...
  with_distance: true             # ... and the distance (paper)
  rotation_noise: gaussian        # Gaussian noise (paper)
  odom_speed_fraction: 0.02       # sigma_v = 2% v (paper)
  odom_yaw_rate_sigma: 0.0174533  # sigma_omega = 1 deg/s (paper)
  odom_trans_sigma: 0.001         # m per axis and step: slip, so that Cov is full rank; at 0.0001 ekf diverges (mrloc, docs/reproduction.md)
  odom_rot_sigma: 0.0001          # rad per axis and step: the same floor for roll, pitch and yaw (mrloc)
  meas_rot_sigma: 0.0174533       # rad: sigma_theta = 1 deg, in azimuth and elevation (paper; elevation: mrloc)
  distance_sigma: 0.0             # m: no absolute floor (paper)
  distance_fraction: 0.02         # sigma_d = 2% d (paper)
  initial_trans_sigma: 0.0        # initial poses known (paper: a prior on x_0; mrloc: known exactly)
  initial_rot_sigma: 0.0
dmap:
  window: 10                      # K = 10 (paper)
  solve_every: 5                  # solve every 5 steps (paper)
  marginalize_every: 5            # marginalize every 5 steps (paper)
  cg_preconditioner: block_jacobi # the same converged DCG solution in 11-16x fewer iterations (mrloc; paper: none)
  cg_tolerance: 1e-8              # DCG to ||g|| <= 1e-8 ||e|| (mrloc: "to convergence")
dmap-approx:
  window: 10                      # K = 10 (paper)
  solve_every: 5                  # (paper)
  marginalize_every: 5            # (paper)
  cg_iterations: -1               # N = 18 DCG iterations (paper's approach 3)
