# Outlier rejection without ground truth on UTIAS MR.CLAM (docs/mrclam.md, "Outlier rejection"),
# covariance-weighted with the calibrated noise (configs/mrclam/weighted.yaml's setting):
#   mrloc import mrclam MRCLAM_Dataset7 --out m7n --window 60 --noise noise7.yaml
#   mrloc batch m7n/windows/w_* --out m7n/outliers --config configs/mrclam/outliers.yaml \
#     --estimators dr,dr@gate,drpgo,drpgo@gate,drpgo@gnc,drpgo@gate-gnc,rpgo,rpgo@gate,cc-ekf@gate,ekf@gate \
#     --variants ...
# The plain dr and drpgo keep the landmark gate by angle; the labelled ones replace it by the
# χ² gate on every row, robot and landmark alike.
dr:
  landmark_gate: 0.5        # rad: the landmark gate by angle (graph/gate.h)
  weighting: covariance     # unit | covariance: the landmark solves of dead reckoning
drpgo:
  landmark_gate: 0.5        # rad, as for dr
  weighting: covariance     # priors with each agent's dead-reckoned covariance (docs/estimators.md)
rpgo:
  landmark_gate: 0.5        # rad, against the warm start (as configs/mrclam/weighted.yaml)
  weighting: covariance     # every residual whitened by its measurement's covariance
dr@gate:
  landmark_gate: 0          # off: the χ² gate covers landmark rows
  chi2_gate: 0.999          # χ² gate at the prior with its dead-reckoned covariance (graph/gate.h)
drpgo@gate:
  landmark_gate: 0          # off: the χ² gate covers every row
  chi2_gate: 0.999          # χ² gate against the neighbours' priors
drpgo@gnc:
  landmark_gate: 0          # off: GNC decides every row
  robust_loss: gnc_tls      # GNC-TLS inside each local solve, c̄² = χ²_d(robust_quantile)
  robust_quantile: 0.999    # the TLS threshold's quantile
drpgo@gate-gnc:
  landmark_gate: 0          # off
  chi2_gate: 0.999          # the χ² gate first
  robust_loss: gnc_tls      # then GNC-TLS on the rows it kept
  robust_quantile: 0.999    # the TLS threshold's quantile
rpgo@gate:
  landmark_gate: 0          # off: the χ² gate covers every row
  chi2_gate: 0.999          # χ² gate at the warm start, marginals of the weighted G(k−1) (warm_start_gate.h)
cc-ekf@gate:
  landmark_gate: 0.5        # rad: its own landmark updates keep the angle gate
  chi2_gate: 0.999          # χ² innovation gate on every robot row, at the pair's joint prior (cc_ekf.h)
ekf@gate:
  landmark_gate: 0          # off: the χ² gate covers every row
  chi2_gate: 0.999          # χ² innovation gate at the prediction (joint_filter.h)
