# mrloc measurement set (docs/formats.md §2)
generator: mrloc simulate
path: zigzag
robots: 5
steps: 17  # k = 0..16: trial 11 of knuth2013-kappa-sweep at meas_kappa = 10, cut at k = 16 (DrpgoStudy.LevenbergMarquardtEqualsAlgorithm1OnEveryLocalGraph)
dt: 1
seed: 15466746614198067631
type: pose
noise:
  rotation: vmf  # right-multiplied noise rotation
  odom_kappa: 10000
  meas_kappa: 10
  odom_trans_sigma: 0.001
  meas_trans_sigma: 0.001
  distance_sigma: 0.001
  initial_rot_sigma: 0
  initial_trans_sigma: 0
range: 7
drop_fraction: 0.25
neighbour_seed: 1
measurement_every: 1
path_seed: -1
trial: 11
master_seed: 7
