// `mrloc calibrate noise RUN_DIR --out noise.yaml` (docs/mrclam.md): the noise of each stream of
// a run with ground truth, from its residuals against the truth, by robust statistics (medians,
// so that the few gross errors of real recordings do not inflate them):
// - odometry: over every polling step with truth at both ends (or every span of `horizon`
//   seconds), the along-track error e_s and the heading error e_θ of the integrated odometry
//   against the true increment; k_wheel =
//   median(e_s²/|ds|)/0.4549 (the median of χ²₁), and (k_yaw, k_yaw_per_m) by least squares of
//   e_θ² on (|dθ|, |ds|) over the steps below the 95th percentile of e_θ², each clamped at 0 and
//   divided by 0.7588, the share of a Gaussian variance that such trimming keeps; k_turn =
//   median(|e_xy|²/|dθ|)/1.3863 (the median of χ²₂) over the spans where the odometry turns
//   more than 0.05 rad and moves less than 1 mm per step, e_xy its position error;
// - robot and landmark ranges and bearings: σ = 1.4826·median|e| (the MAD scale about zero,
//   so that a bias counts as noise), of the range error and of the wrapped bearing error against
//   the truth at the sighting's time.
#pragma once

#include <filesystem>
#include <string>

#include "datasets/adapters/mrclam.h"
#include "pipeline/commands.h"

namespace mrloc {

struct CalibrateNoiseRequest {
  std::filesystem::path run_dir;
  std::filesystem::path out;
  // s; the odometry residuals are taken over consecutive spans of round(horizon/dt) steps
  // (at least 1) instead of single steps, so that slowly varying errors (a wheel-radius bias,
  // slip on a turn) count as they accumulate over the estimators' horizon; 0: one step
  double horizon = 0;
};
struct CalibrateNoiseReport {
  MrclamNoise noise;
  long odometry_steps = 0, robot_ranges = 0, robot_bearings = 0, landmark_ranges = 0, landmark_bearings = 0;
  std::string table;  // Markdown: each stream, its samples and its value
};
CalibrateNoiseReport RunCalibrateNoise(const CalibrateNoiseRequest& request, const CommandIo& io);

}  // namespace mrloc
