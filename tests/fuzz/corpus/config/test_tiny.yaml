# A tiny study for tests/pipeline/test_reproduce.cpp: 3 trials of 2 robots, team size swept.
study:
  title: "tiny"            # plot and table title
  trials: 3                # trials per sweep value
  seed: 2                  # master seed
  sweep: robots            # simulate key varied
  values: [1, 2]           # its values
  estimators: [dr, drpgo]  # estimators run
  robot: 1                 # robot plotted
  table_steps: [0, 10]     # steps tabulated
  metrics: [bias, rms]     # plots drawn
  bootstrap: 20            # bootstrap replicates
simulate:
  steps: 10                # last step
  path: zigzag             # scenario
  rotation_noise: vmf      # VMF rotation noise
drpgo:
  epsilon: 1e-8            # solver tolerance
