# The simulated study of docs/estimators.md, "Covariance, consistency and the bound": Gaussian
# noise at a low level, one fixed measurement pattern in every trial (so that one Cramér–Rao
# bound holds for all), weighted against unit-weighted rpgo and drpgo.
#   mrloc simulate --config configs/sim/crlb_study.yaml --trials 200 --seed 1 --out study
#   mrloc batch study/trial_* --out study/weighted --estimators dr,drpgo,rpgo \
#         --config configs/estimators/weighted.yaml --steps 0,10,20,30,40,50,60
#   mrloc batch study/trial_* --out study/unit --estimators dr,drpgo,rpgo --steps 0,10,20,30,40,50,60
# Every key not set here keeps its default (datasets/sim/simulator.h).
simulate:
  robots: 5                 # team size r
  steps: 60                 # last step K (steps 0..K, 12 s at dt = 0.2 s)
  range: 100.0              # m: every pair is within range, so only the drop pattern decides
  drop_fraction: 0.3        # fraction of the potential inter-robot measurements dropped
  neighbour_seed: 4         # >= 0: the same drop pattern in every trial
  rotation_noise: gaussian  # gaussian | vmf: Gaussian, so that the covariances are exact
  odom_rot_sigma: 0.001     # rad per axis, inter-time rotation noise
  odom_trans_sigma: 0.002   # m per axis, inter-time translation noise
  meas_rot_sigma: 0.001     # rad per axis, inter-robot rotation noise
  meas_trans_sigma: 0.005   # m per axis, inter-robot translation noise
