# mrloc recorded run (docs/run-format.md), written by mrloc simulate (recorded_run).
run:
  dt: 0.2          # polling period, s
  t0: 0                # time of step 0, s
  steps: 61          # K + 1
  targets: calib/targets.yaml
ground_truth:
  source: overhead
  camera: calib/overhead_cam.yaml
  pose: calib/overhead.yaml
  images: overhead/images.csv
  body_z: 0
robots:
  - id: 1
    camera: calib/onboard_cam.yaml
    images: robots/1/images.csv
    odometry: robots/1/odometry.csv
    odometry_type: ticks
    wheel_radius: 0.0975   # m, as configured (the true radii differ)
    track_width: 0.381
    ticks_per_rev: 500
    k_wheel: 1e-04   # m²/m slip variance
  - id: 2
    camera: calib/onboard_cam.yaml
    images: robots/2/images.csv
    odometry: robots/2/odometry.csv
    odometry_type: ticks
    wheel_radius: 0.0975   # m, as configured (the true radii differ)
    track_width: 0.381
    ticks_per_rev: 500
    k_wheel: 1e-04   # m²/m slip variance
