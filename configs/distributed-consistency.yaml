# Distributed estimators that carry covariance (issue: distributed estimators that stay
# consistent): 5 robots, every inter-robot type, measurement periods ΔT = 0.1 s, 1 s and 30 s.
# dr, drpgo and drpgo-cov, ci-ekf and sci-ekf, cc-ekf (pairwise cross-covariance factors, Luft
# 2018), naive fusion (ci-ekf@naive, the overconfident reference), the centralized ekf and
# weighted rpgo. batch reports the RMS, the average NEES
# (nees.csv, nees.png) and the numbers each robot sends (counts.csv); docs/estimators.md, "ci-ekf".
study:
  title: "Distributed consistency: 5 robots, every type, dT = 0.1, 1 and 30 s"  # plot and table title
  trials: 10                      # Monte Carlo runs per ΔT (mrloc)
  sweep: measurement_every        # ΔT = measurement_every · dt between inter-robot measurements
  values: [1, 10, 300]            # ΔT = 0.1 s, 1 s and 30 s (issue)
  seed: 21                        # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  estimators: [dr, drpgo, drpgo-cov, ci-ekf, sci-ekf, cc-ekf, ci-ekf@naive, ekf, rpgo@w]  # (issue; cc-ekf mrloc's)
  variants: [pose, orientation, position, bearing, distance]  # every inter-robot type (issue)
  robot: 0                        # the whole team: RMS over the 5 robots (mrloc)
  table_steps: [0, 150, 300, 450, 600]  # steps tabulated in summary.md (mrloc)
  metrics: [rms]                  # position RMS against k (mrloc)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
  crlb: false                     # the bound is drawn in the CRLB study (mrloc)
  gap_from: drpgo                 # share of the gap from drpgo ... (issue)
  gap_to: [ekf, rpgo@w]           # ... to the best centralized estimator, per ΔT and type (issue)
simulate:
  robots: 5                       # team size (issue)
  steps: 600                      # last step K: 60 s (mrloc)
  dt: 0.1                         # s per step: odometry at 10 Hz (as knuth2013/fig9.yaml)
  path: zigzag                    # distinct 3D zig-zags (as outliers.yaml)
  speed: 0.5                      # m/s forward (mrloc)
  spacing: 3.0                    # m between neighbouring robots' paths (mrloc)
  amplitude: 2.0                  # m lateral zig-zag amplitude (mrloc)
  period: 20.0                    # s, robot 1's lateral zig-zag period; others longer (mrloc)
  climb: 0.5                      # m vertical zig-zag amplitude (mrloc)
  range: 7.0                      # m measurement range (paper)
  drop_fraction: 0.25             # potential measurements dropped (paper)
  neighbour_seed: 1               # drop pattern fixed across runs (paper)
  type: pose                      # simulated as poses, projected to every type (variants)
  rotation_noise: gaussian        # Gaussian rotation noise: the covariances are exact (mrloc)
  odom_rot_sigma: 0.003           # rad per axis per 0.1 s step (mrloc)
  meas_rot_sigma: 0.01            # rad per axis (mrloc)
  odom_trans_sigma: 0.003         # m per axis per step (mrloc)
  meas_trans_sigma: 0.01          # m per axis (mrloc)
  distance_sigma: 0.01            # m (mrloc)
ci-ekf@naive:
  fusion: naive                   # the exchanged estimates taken as independent: overconfident
rpgo@w:
  weighting: covariance           # weighted rpgo, the best centralized estimator (estimators.md)
  solver: incremental             # flat cost per step over 600 steps (solvers/incremental_chain.h)
