# Fig. 9 with 100 times less rotation noise (mrloc's check, docs/reproduction.md): fig9.yaml with κ = 10⁶
study:
  title: "Fig. 9, kappa = 1e6: D-RPGO vs IEKF, 2 robots"  # plot and table title
  trials: 40                      # Monte Carlo runs per ΔT (mrloc)
  sweep: measurement_every        # ΔT = measurement_every · dt between inter-robot measurements (paper)
  values: [1, 300]                # ΔT = 0.1 s and 30 s (paper)
  seed: 9                         # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo, iekf]   # dead reckoning for reference (mrloc), D-RPGO and the IEKF (paper)
  variants: [as-is]               # the simulated pose measurements as they are
  robot: 1                        # the robot plotted (paper)
  table_steps: [0, 300, 600, 900, 1200]  # steps tabulated in summary.md (mrloc)
  metrics: [bias, std, rms]      # (paper: bias)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
simulate:
  robots: 2                       # a pair of robots (paper)
  steps: 1200                     # last step K: 120 s (mrloc)
  dt: 0.1                         # s per step: inter-time measurements at 10 Hz (mrloc; ΔT = 0.1 s is one step)
  path: sinusoid                  # distinct sinusoidal paths in 3D (paper; shape: mrloc)
  speed: 0.5                      # m/s forward (mrloc)
  spacing: 3.0                    # m between the two paths (mrloc)
  amplitude: 2.0                  # m lateral amplitude (mrloc)
  period: 20.0                    # s, robot 1's lateral period; robot 2's longer (mrloc)
  climb: 0.5                      # m vertical amplitude (mrloc)
  range: 100.0                    # m: always in range, so only ΔT decides (mrloc)
  drop_fraction: 0                # every scheduled measurement is made (mrloc)
  type: pose                      # inter-robot relative poses (paper)
  rotation_noise: vmf             # VMF rotation noise (paper, Sec. 6.2)
  odom_kappa: 1000000             # κ of inter-time rotation noise: 100 × the paper's (mrloc)
  meas_kappa: 1000000             # κ of inter-robot rotation noise: 100 × the paper's (mrloc)
  odom_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  meas_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (mrloc)
