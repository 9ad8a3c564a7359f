# Fig. 5 (Sec. 6.1): robot 1 with D-RPGO in teams of 1 to 5 robots, pose measurements.
study:
  title: "Fig. 5: D-RPGO, team size 1 to 5, pose"  # plot and table title
  trials: 1000                    # Monte Carlo runs per team size (paper)
  sweep: robots                   # team size varied across runs (paper)
  values: [1, 2, 3, 4, 5]         # team sizes (paper)
  seed: 5                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [drpgo]             # D-RPGO (paper); with 1 robot it is dead reckoning
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # robot 1 (paper)
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [bias, std]            # Fig. 5(a) bias, 5(b) standard deviation (paper)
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
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
