# GoldenSimulate (tests/pipeline/test_golden.cpp): von Mises–Fisher rotation noise and position
# outliers, pinned so that every compiler simulates the same set (datasets/sim/draw.h).
simulate:
  robots: 3                 # team size r
  steps: 15                 # last step K
  dt: 0.2                   # s per step
  path: loops               # circular loops
  radius: 2.0               # m, loop radius
  spacing: 2.0              # m between loop centres
  range: 7.0                # m; closer robots can measure each other
  drop_fraction: 0.2        # potential inter-robot rows dropped
  type: position            # inter-robot measurement type
  rotation_noise: vmf       # VMF rotation noise (datasets/sim/vmf.h)
  odom_kappa: 1000          # κ of the inter-time rotation noise
  meas_kappa: 1000          # κ of the inter-robot rotation noise
  odom_trans_sigma: 0.02    # m per axis
  meas_trans_sigma: 0.02    # m per axis
  outlier_fraction: 0.5     # half the inter-robot rows gross errors
  outlier_kind: mixed       # a wrong robot, a flip or a uniform value
