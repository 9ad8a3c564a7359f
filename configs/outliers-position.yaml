# Outlier breakdown (issue: outlier rejection without ground truth): 5 robots with position
# measurements, a fraction of them replaced by gross errors (outliers.h: a wrong robot, the other
# IPPE branch or reversed direction, a uniform value), and every estimator with no rejection, the
# χ² gate, Huber, Cauchy (rpgo, drpgo) and GNC-TLS; the filters with their gate. The breakdown rate of a method is the first rate at which
# its final error exceeds twice its outlier-free error (docs/reproduction.md).
study:
  title: "Outliers: breakdown by rate, 5 robots, position"  # plot and table title
  trials: 10                      # Monte Carlo runs per rate (mrloc)
  sweep: outlier_fraction         # the fraction of inter-robot rows made outliers (mrloc)
  values: [0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]  # (issue)
  seed: 18                        # master seed; trial t uses TrialSeed(seed, t) (mrloc)
  # dead reckoning, then each estimator plain (the papers' cost) and with each robust loss;
  # not epgo@huber: its IRLS takes up to 200 EPGO solves per step here (up to 128 s a run);
  # docs/reproduction.md has its row from a run with estimators: [dr, epgo@huber]
  estimators: [dr, rpgo, rpgo@gate, rpgo@huber, rpgo@cauchy, rpgo@gnc, drpgo, drpgo@gate, drpgo@huber, drpgo@cauchy, drpgo@gnc, epgo, epgo@gate, epgo@gnc, depgo, depgo@gate, depgo@huber, depgo@gnc, iekf, iekf@gate, ekf, ekf@gate]
  variants: [as-is]               # the simulated rows as they are
  robot: 0                        # the whole team (RMS over robots)
  table_steps: [0, 10, 20, 30, 40]  # steps tabulated in summary.md (mrloc)
  metrics: [rms]                  # position RMS against k (mrloc)
  bootstrap: 200                  # bootstrap replicates for the 95% intervals (mrloc)
  crlb: false                     # the bound assumes no outliers
simulate:
  robots: 5                       # team size (paper)
  steps: 40                       # last step K (mrloc: GNC re-solves G(k) ~30 times per step)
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
  type: position                  # inter-robot measurement type (issue: pose, then position)
  outlier_fraction: 0             # replaced by the sweep
  outlier_kind: mixed             # each outlier a wrong robot, a flip or a uniform value (outliers.h)
  rotation_noise: vmf             # VMF rotation noise (paper)
  odom_kappa: 10000               # κ of inter-time rotation noise (paper)
  meas_kappa: 10000               # κ of inter-robot rotation noise (paper)
  odom_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  meas_trans_sigma: 0.001         # m per axis: covariance 1e-6·I (paper)
  distance_sigma: 0.001           # m, distance noise (mrloc; unused for pose)
rpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (as fig4.yaml)
drpgo:
  epsilon: 1e-8                   # stop when ‖grad f‖ ≤ ε (as fig4.yaml)
# Labelled configurations (docs/formats.md §8): section NAME, then NAME@LABEL over it.
rpgo@gate:
  chi2_gate: 0.999                # χ² gate at the warm start, marginal covariances of G(k−1) (rpgo.h)
rpgo@huber:
  robust_loss: huber              # Huber on inter-robot edges, c̄ = robust_scale (solvers/robust.h)
  robust_scale: 0.1               # m and rad: unit weights, so c̄ is on ‖r‖ (mrloc)
rpgo@cauchy:
  robust_loss: cauchy             # Cauchy, the same c̄
  robust_scale: 0.1               # m and rad (mrloc)
rpgo@gnc:
  robust_loss: gnc_tls            # GNC with truncated least squares (Yang et al. 2020)
  robust_scale: 0.1               # m and rad: the TLS threshold c̄ (mrloc)
  gnc_factor: 1.4                 # μ ← 1.4μ per round (Yang et al. 2020)
drpgo@gate:
  chi2_gate: 0.999                # χ² gate against the neighbours' priors, dead-reckoned covariances (graph/gate.h)
drpgo@huber:
  robust_loss: huber              # inside every local solve G_i(k)
  robust_scale: 0.1               # m and rad (mrloc)
drpgo@cauchy:
  robust_loss: cauchy             # inside every local solve G_i(k)
  robust_scale: 0.1               # m and rad (mrloc)
drpgo@gnc:
  robust_loss: gnc_tls            # GNC-TLS inside every local solve G_i(k)
  robust_scale: 0.1               # m and rad (mrloc)
  gnc_factor: 1.4                 # (Yang et al. 2020)
epgo@gate:
  chi2_gate: 0.999                # χ² gate at the warm start, as rpgo's (warm_start_gate.h)
epgo@huber:
  robust_loss: huber              # Huber on EPGO's error ‖g‖, c̄ = robust_scale (epgo_levenberg_marquardt.h)
  robust_scale: 0.1               # m, and ≈ θ/2 for rotations (epgo_cost.h) (mrloc)
epgo@gnc:
  robust_loss: gnc_tls            # GNC-TLS on EPGO's error (Yang et al. 2020)
  robust_scale: 0.1               # the TLS threshold c̄ (mrloc)
depgo@gate:
  chi2_gate: 0.999                # χ² gate against the neighbours' priors, as drpgo's (graph/gate.h)
depgo@huber:
  robust_loss: huber              # inside every local solve G_i(k), on EPGO's error
  robust_scale: 0.1               # (mrloc)
depgo@gnc:
  robust_loss: gnc_tls            # GNC-TLS inside every local solve G_i(k)
  robust_scale: 0.1               # (mrloc)
iekf@gate:
  chi2_gate: 0.999                # innovation gate, rᵀ(HPHᵀ + I)⁻¹r ≤ χ²_d(p) (joint_filter.h)
ekf@gate:
  chi2_gate: 0.999                # innovation gate at the prediction (joint_filter.h)
