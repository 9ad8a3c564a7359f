noise:
  k_wheel: 1e-4
  k_yaw: 1e-4
  robot_range_sigma: 0.05
