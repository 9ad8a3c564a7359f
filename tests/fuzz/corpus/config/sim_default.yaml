# The README's default job: a small simulated team for dead reckoning and evaluation.
# Every key of the `simulate` section (datasets/sim/simple_sim.h); omitted keys keep defaults.
simulate:
  robots: 5                 # team size r
  steps: 200                # last step K (steps 0..K)
  dt: 0.2                   # seconds per step (recorded in meta.yaml)
  speed: 0.5                # m/s along each robot's loop
  radius: 4.0               # m, loop radius
  spacing: 3.0              # m between neighbouring loop centres, along x
  climb: 0.5                # m, amplitude of the vertical oscillation
  range: 7.0                # m; robots closer than this can measure each other (paper Sec. 6.1)
  drop_fraction: 0.25       # fraction of potential inter-robot measurements dropped (Sec. 6.1)
  both_directions: false    # one potential measurement per pair per step (i < j observes j)
  odom_rot_sigma: 0.01      # rad per axis, inter-time rotation noise (right-multiplied Exp)
  odom_trans_sigma: 0.01    # m per axis, inter-time translation noise (additive)
  meas_rot_sigma: 0.01      # rad per axis, inter-robot rotation noise
  meas_trans_sigma: 0.01    # m per axis, inter-robot translation noise
  initial_rot_sigma: 0.0    # rad per axis, noise of initial.csv (0: Assumption 1 exactly)
  initial_trans_sigma: 0.0  # m per axis, noise of initial.csv
