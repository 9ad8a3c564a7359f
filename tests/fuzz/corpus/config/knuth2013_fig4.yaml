# Fig. 4 (Sec. 6.1): centralized RPGO vs distributed D-RPGO, 5 robots, pose measurements.
study:
  title: "Fig. 4: RPGO vs D-RPGO, 5 robots, pose"  # plot and table title
  trials: 100                     # Monte Carlo runs (paper)
  seed: 4                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, rpgo, drpgo]   # dead reckoning for reference (mrloc), RPGO and D-RPGO (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper: "a single robot")
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [bias, std]            # Fig. 4(a) bias, 4(b) standard deviation (paper)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
simulate:
  robots: 5                       # team size (paper)
  steps: 100                      # last step K (mrloc)
  dt: 1.0                         # s per step (mrloc)
  path: zigzag                    # distinct 3D zig-zags, Fig. 3(a) (paper; shape: mrloc)
  speed: 0.5                      # m/s forward (mrloc)
  spacing: 3.0                    # m between neighbouring robots' paths (mrloc)
  amplitude: 2.0                  # m lateral zig-zag amplitude (mrloc)
  period: 20.0                    # s, robot 1's lateral zig-zag period; others longer (mrloc)
  climb: 0.5                      # m vertical zig-zag amplitude (mrloc)
  range: 7.0                      # m measurement range (paper)
  drop_fraction: 0.25             # potential measurements dropped (paper)
  neighbour_seed: 1               # drop pattern fixed across runs (paper: pattern fixed)
  type: pose                      # inter-robot measurement type (paper)
  rotation_noise: vmf             # VMF rotation noise (paper)
  odom_kappa: 10000               # κ of inter-time rotation noise (paper)
  meas_kappa: 10000               # κ of inter-robot rotation noise (paper)
  odom_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  meas_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  distance_sigma: 0.001           # m, distance noise (mrloc; unused for pose)
rpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
