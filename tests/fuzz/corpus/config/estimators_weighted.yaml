# Covariance-weighted estimation (docs/estimators.md, "Weighted estimation"): every residual is
# whitened by its measurement's covariance (docs/formats.md §2.1), instead of the papers' unit
# weights. Every measurement of the set then needs a covariance (mrloc simulate and mrloc
# process write them). Use with --config on mrloc estimate, batch or process.
rpgo:
  weighting: covariance     # unit | covariance
  known_prior_sigma: 1e-6   # m and rad: the prior of an initial pose without a covariance (known)
drpgo:
  weighting: covariance     # the priors carry each agent's dead-reckoned covariance
  local_solver: levenberg_marquardt  # the default; gradient descent is slow on weighted graphs
dr:
  weighting: covariance     # affects only the landmark solves of dead reckoning with landmarks
