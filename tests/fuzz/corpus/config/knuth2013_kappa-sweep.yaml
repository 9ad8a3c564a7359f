# Fig. 7–8 between their two ends (mrloc's study, asked for by the paper's text: "when K is very
# large ... D-EPGO does very well ... when K is small ... D-RPGO outperforms D-EPGO"): the same
# scenario and seed as fig7.yaml and fig8.yaml, κ of the inter-robot rotation noise from 10 to
# 10⁵, bias, std and RMS, to locate the crossover.
study:
  title: "Fig. 7-8: D-RPGO vs D-EPGO over kappa, 5 robots, pose"  # plot and table title
  trials: 100                     # Monte Carlo runs per κ (mrloc; the paper gives none)
  sweep: meas_kappa               # κ of the inter-robot rotation noise (paper)
  values: [10, 100, 1000, 10000, 100000]  # the paper's 10, 100 and 10⁴, and between (mrloc)
  seed: 7                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo, depgo]  # dead reckoning for reference (mrloc), D-RPGO and D-EPGO (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper)
  table_steps: [0, 25, 50, 75, 100]  # steps tabulated in summary.md (mrloc)
  metrics: [bias, std, rms]       # (mrloc)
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
