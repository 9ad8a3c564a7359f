# Covariance-weighted estimators for UTIAS MR.CLAM runs imported with a calibrated noise file
# (docs/mrclam.md, "Weighted"):
#   mrloc calibrate noise mrclam7 --out noise7.yaml
#   mrloc import mrclam MRCLAM_Dataset7 --out mrclam7w --window 60 --noise noise7.yaml
#   mrloc batch mrclam7w/windows/w_* --out mrclam7w/batch --config configs/mrclam/weighted.yaml ...
# The landmark gate of configs/mrclam/estimators.yaml stays: a misread barcode is an outlier, not
# noise, whatever its weight.
dr:
  landmark_gate: 0.5        # rad: leave out a landmark direction > 0.5 rad from the prior's
  weighting: covariance     # unit | covariance: the landmark solves of dead reckoning
drpgo:
  landmark_gate: 0.5        # rad, as for dr
  weighting: covariance     # priors with each agent's dead-reckoned covariance (docs/estimators.md)
rpgo:
  landmark_gate: 0.5        # rad, against the warm start
  weighting: covariance     # every residual whitened by its measurement's covariance
dmap:
  landmark_gate: 0.5        # rad, against the dead-reckoned new pose
  cg_preconditioner: block_jacobi  # the same converged DCG solution in fewer iterations (docs/estimators.md)
  cg_tolerance: 1e-8        # DCG to ||g|| <= 1e-8 ||e||
dmap-approx:
  landmark_gate: 0.5        # rad, as for dmap; the DCG stops after N iterations (the paper's approach 3)
ekf:
  landmark_gate: 0.5        # rad, against the prediction
ci-ekf:
  landmark_gate: 0.5        # rad, against the robot's own prediction
sci-ekf:
  landmark_gate: 0.5        # rad, as for ci-ekf
cc-ekf:
  landmark_gate: 0.5        # rad, as for ci-ekf
drpgo-cov:
  landmark_gate: 0.5        # rad, as for drpgo (weighting: covariance is drpgo-cov's default)
