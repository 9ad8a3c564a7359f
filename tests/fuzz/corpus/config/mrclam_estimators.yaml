# Estimator options for UTIAS MR.CLAM runs (docs/mrclam.md):
#   mrloc batch mrclam7/windows/w_* --out mrclam7/batch --config configs/mrclam/estimators.yaml ...
# Real barcode readings are sometimes wrong: in Dataset 7, 8 of 16,067 landmark bearings are off by
# more than 0.5 rad, some by π. With the paper's unweighted cost one such sighting moves a robot
# by about its range, so landmark sightings are gated (estimate/graph/gate.h). The other keys keep
# the estimators' defaults (docs/estimators.md).
dr:
  landmark_gate: 0.5      # rad: leave out a landmark direction > 0.5 rad from the one predicted by the prior
drpgo:
  landmark_gate: 0.5      # rad, as for dr
rpgo:
  landmark_gate: 0.5      # rad, against the warm start
