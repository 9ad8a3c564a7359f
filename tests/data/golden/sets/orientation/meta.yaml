# mrloc measurement set (docs/formats.md §2)
generator: mrloc simulate
path: loops
robots: 3
steps: 16  # k = 0..15
dt: 0.2
seed: 13309476754707697221
type: pose
noise:
  rotation: gaussian  # right-multiplied noise rotation
  odom_rot_sigma: 0.02
  meas_rot_sigma: 0.02
  odom_trans_sigma: 0.02
  meas_trans_sigma: 0.02
  distance_sigma: 0.01
  initial_rot_sigma: 0
  initial_trans_sigma: 0
range: 7
drop_fraction: 0.2
neighbour_seed: -1
path_seed: -1
trial: 0
master_seed: 7
