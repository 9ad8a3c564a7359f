# The golden sets of tests/pipeline/test_golden.cpp: 3 robots for 15 steps with pose measurements,
# written once by `mrloc simulate --config tests/data/golden/sim.yaml --trials 1 --seed 7` and
# projected to the four other types with `mrloc project`. They are committed, so the golden
# estimates do not depend on the simulator.
simulate:
  robots: 3                 # team size r
  steps: 15                 # last step K
  dt: 0.2                   # seconds per step
  speed: 0.5                # m/s along each robot's loop
  radius: 2.0               # m, loop radius
  spacing: 2.0              # m between neighbouring loop centres
  climb: 0.3                # m, amplitude of the vertical oscillation
  range: 7.0                # m; robots closer than this can measure each other
  drop_fraction: 0.2        # fraction of potential inter-robot measurements dropped
  both_directions: true     # both robots of a pair may measure each other
  odom_rot_sigma: 0.02      # rad per axis, inter-time rotation noise
  odom_trans_sigma: 0.02    # m per axis, inter-time translation noise
  meas_rot_sigma: 0.02      # rad per axis, inter-robot rotation noise
  meas_trans_sigma: 0.02    # m per axis, inter-robot translation noise
