# GoldenSimulate (tests/pipeline/test_golden.cpp): the draws of the Gaussian noise streams, the
# setpoint paths, noisy initial poses and pose outliers, pinned so that every compiler simulates
# the same set (datasets/sim/draw.h).
simulate:
  robots: 3                 # team size r
  steps: 15                 # last step K
  dt: 0.2                   # s per step
  path: setpoint            # random walks towards a moving set point (its random directions)
  radius: 2.0               # m, the set point's orbit
  range: 7.0                # m; closer robots can measure each other
  drop_fraction: 0.2        # potential inter-robot rows dropped
  type: pose                # inter-robot measurement type
  rotation_noise: gaussian  # SO3::Exp of a Gaussian vector
  odom_rot_sigma: 0.02      # rad per axis
  odom_trans_sigma: 0.02    # m per axis
  meas_rot_sigma: 0.02      # rad per axis
  meas_trans_sigma: 0.02    # m per axis
  initial_rot_sigma: 0.05   # rad per axis, noise of initial.csv
  initial_trans_sigma: 0.1  # m per axis, noise of initial.csv
  outlier_fraction: 0.5     # half the inter-robot rows gross errors
  outlier_kind: mixed       # a wrong robot, a flip or a uniform value
