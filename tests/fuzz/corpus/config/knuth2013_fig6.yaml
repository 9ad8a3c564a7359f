# Fig. 6 (Sec. 6.2): D-RPGO with each inter-robot measurement type, 5 robots.
study:
  title: "Fig. 6: D-RPGO by measurement type, 5 robots"  # plot and table title
  trials: 200                     # Monte Carlo runs per type (mrloc; the paper gives none)
  sweep: type                     # the inter-robot measurement type varied (paper)
  values: [pose, orientation, position, bearing, distance]  # (paper)
  seed: 6                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo]         # self-localization and D-RPGO (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper: "a single robot")
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [bias, std]            # Fig. 6(a) bias, 6(b) standard deviation (paper)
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
  type: pose                      # replaced by the sweep
  rotation_noise: vmf             # VMF rotation noise (paper)
  odom_kappa: 10000               # κ of inter-time rotation noise (paper)
  meas_kappa: 10000               # κ of inter-robot rotation noise (paper)
  odom_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  meas_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  distance_sigma: 0.001           # m, Gaussian distance noise (paper: normal; σ mrloc)
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
