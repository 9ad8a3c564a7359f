# Fig. 8 (Sec. 6.3): D-RPGO vs D-EPGO, 5 robots, pose measurements, inter-robot rotation noise
# from VMF with κ = 10⁴ and κ = 100 (the standard deviation of robot 1's position error). Fig. 7 and Fig. 8
# are the same runs: both configs have the same seed and scenario, and differ only in the metric.
study:
  title: "Fig. 8: D-RPGO vs D-EPGO, std, 5 robots, pose"  # plot and table title
  trials: 100                     # Monte Carlo runs per κ (mrloc; the paper gives none)
  sweep: meas_kappa               # κ of the inter-robot rotation noise (paper)
  values: [10000, 100]            # Fig. 8(a) and (b) (paper)
  seed: 7                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo, depgo]  # dead reckoning for reference (mrloc), D-RPGO and D-EPGO (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper)
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [std]                  # Fig. 8: standard deviation (paper)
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
depgo:
  epsilon: 1e-8                   # stop when ‖Jᵀr‖ ≤ ε (mrloc)
