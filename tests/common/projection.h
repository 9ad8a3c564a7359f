// A noise-free simulated set and the check that a projected row equals the quantity computed
// from the true poses (docs/formats.md §2 table); shared by tests/estimate/test_project.cpp and
// the CLI test tests/pipeline/test_module_cli.cpp.
#pragma once

#include <gtest/gtest.h>

#include "datasets/sim/simulator.h"

namespace mrloc::test {

inline MeasurementSet NoiseFree() {
  SimOptions o;
  o.steps = 60;
  o.drop_fraction = 0;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  return Simulate(o, 3);
}

// The quantity of `type` computed from the true poses, as in the spec's table.
inline void ExpectMatchesTruth(const InterRobotRow& row, const PoseTable& truth, double tol) {
  const SE3& Ti = truth.at({row.observer, row.k});
  const SE3& Tj = truth.at({row.target, row.k});
  const Mat3 RiT = Ti.rotation().matrix().transpose();
  const Vec3 dt = Tj.translation() - Ti.translation();
  std::visit(
      [&](const auto& z) {
        using Z = std::decay_t<decltype(z)>;
        if constexpr (std::is_same_v<Z, OrientationMeasurement>) {
          EXPECT_LT((z.R_ij.matrix() - RiT * Tj.rotation().matrix()).norm(), tol);
        } else if constexpr (std::is_same_v<Z, PositionMeasurement>) {
          EXPECT_LT((z.t_ij - RiT * dt).norm(), tol);
        } else if constexpr (std::is_same_v<Z, BearingMeasurement>) {
          EXPECT_LT((z.tau_ij - RiT * dt / dt.norm()).norm(), tol);
        } else if constexpr (std::is_same_v<Z, DistanceMeasurement>) {
          EXPECT_NEAR(z.d_ij, dt.norm(), tol);
        } else {
          ADD_FAILURE() << "pose row left after projection";
        }
      },
      row.z);
}

}  // namespace mrloc::test
