# Fig. 11 (Sec. 6.4): D-RPGO on random paths that follow a moving set point, 5 robots, RMS.
study:
  title: "Fig. 11: random set-point paths, 5 robots"  # plot and table title
  trials: 500                     # Monte Carlo runs (paper)
  seed: 11                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo]         # self-localization and D-RPGO (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper: "a single robot")
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [rms, bias, std]       # Fig. 11: RMS (paper); bias and std as well (mrloc)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
simulate:
  robots: 5                       # team size (paper)
  steps: 100                      # last step K (mrloc)
  dt: 1.0                         # s per step (mrloc)
  path: setpoint                  # random walks towards a moving set point (paper; rule: mrloc)
  radius: 5.0                     # m; the set point orbits at twice this radius (mrloc)
  path_seed: -1                   # a new random path every run (mrloc reading of Sec. 6.4)
  speed: 0.5                      # m/s forward (mrloc)
  spacing: 3.0                    # m between neighbouring robots' paths (mrloc)
  amplitude: 2.0                  # m lateral zig-zag amplitude (mrloc)
  period: 20.0                    # s, robot 1's lateral zig-zag period; others longer (mrloc)
  climb: 0.5                      # m vertical zig-zag amplitude (mrloc)
  range: 7.0                      # m measurement range (paper)
  drop_fraction: 0.25             # potential measurements dropped (paper)
  neighbour_seed: -1              # paths differ per run, so the pattern does too
  type: pose                      # inter-robot measurement type (paper)
  rotation_noise: vmf             # VMF rotation noise (paper)
  odom_kappa: 10000               # κ of inter-time rotation noise (paper)
  meas_kappa: 10000               # κ of inter-robot rotation noise (paper)
  odom_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  meas_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  distance_sigma: 0.001           # m, distance noise (mrloc; unused for pose)
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
