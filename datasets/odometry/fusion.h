// Each robot's recorded motion streams → inter-time relative poses T_{i(k-1) i(k)} with their
// covariance at every polling step (docs/run-format.md §Odometry): wheel odometry integrated by
// the exact arc model, then a gyro's yaw change and a visual-odometry increment fused in by
// covariance weighting when the run has them.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "datasets/io/steps.h"
#include "datasets/odometry/diff_drive.h"

namespace mrloc {

// One robot's streams, as run.yaml names them.
struct OdometryStreams {
  int robot = 0;
  std::filesystem::path odometry;          // required
  OdometryKind kind = OdometryKind::kTicks;
  WheelOdometryParams wheel;
  std::filesystem::path gyro;              // optional: t,omega_z
  double gyro_sigma = 0.005;               // rad/s/√Hz: var(∫ω dt over Δt) = gyro_sigma²·Δt
  std::filesystem::path visual_odometry;   // optional: t0,t1,x,y,theta,var_x,var_y,var_theta
};

struct FusedIncrement {
  int k = 0;       // the step the increment ends at, 1..K
  int robot = 0;
  SE3 T_prev_cur;  // T_{i(k-1) i(k)}
  Mat6 cov;        // of ξ in T·Exp(ξ); a near-singular one is raised to eigenvalues >= 1e-10
};

struct FusedOdometry {
  int steps = 0;                       // K + 1
  std::vector<FusedIncrement> rows;    // k-major, robots in the order given
  std::vector<std::string> warnings;   // gaps, a cut step count, VO rows not fused
};

// `steps` = 0: as far as every robot's odometry reaches; more than that is cut, with a warning.
// A stream that starts after step 0 or has fewer than two samples is an InputError.
// A VO row is fused into the step it spans, both ends within clock.tolerance.
FusedOdometry FuseOdometry(const std::vector<OdometryStreams>& robots, const StepClock& clock, int steps);

}  // namespace mrloc
