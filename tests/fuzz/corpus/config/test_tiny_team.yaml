# A tiny whole-team study for tests/pipeline/test_reproduce.cpp: 4 trials of 3 robots, the team's
# RMS position and orientation error, as nerurkar2009-fig5/fig6 plot them.
study:
  title: "tiny team"         # plot and table title
  trials: 4                  # trials
  seed: 3                    # master seed
  estimators: [dr, ekf, dmap-approx]  # estimators run
  robot: 0                   # the whole team
  table_steps: [0, 12]       # steps tabulated
  metrics: [rms, rot_rms]    # plots drawn
  plot_every: 3              # every third step
  crlb: false                # no bound
  bootstrap: 20              # bootstrap replicates
simulate:
  robots: 3                  # team size
  steps: 12                  # last step
  path: sinusoid             # scenario
  type: bearing              # bearings ...
  with_distance: true        # ... and distances
  range: 100                 # every pair in range
  drop_fraction: 0           # none dropped
  odom_speed_fraction: 0.02  # sigma_v = 2 % v
  distance_fraction: 0.02    # sigma_d = 2 % d
