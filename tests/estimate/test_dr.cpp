// Dead reckoning equals a hand-composed chain (Knuth & Barooah Sec. 2, Assumption 1).
#include <gtest/gtest.h>

#include <numbers>

#include "common/test_util.h"
#include "estimate/common/error.h"
#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/dr.h"

namespace mrloc {
namespace {

SE3 Rz(double deg, Vec3 t) {
  return SE3(SO3::FromAxisAngle(Vec3::UnitZ(), deg * std::numbers::pi / 180), t);
}

TEST(DeadReckoning, EqualsHandComposedChain) {
  const MeasurementSet set = ReadMeasurementSet(test::TestData("tiny"));
  DeadReckoning dr;
  const RunResult r = RunEstimator(dr, set);
  ASSERT_EQ(r.estimates.size(), 6u);
  // tests/data/tiny/README.md, composed by hand.
  const std::map<PoseId, SE3> expected = {
      {{1, 0}, Rz(0, {0, 0, 0})},  {{2, 0}, Rz(90, {0, 1, 0})},
      {{1, 1}, Rz(0, {1, 0, 0})},  {{2, 1}, Rz(180, {0, 2, 0})},
      {{1, 2}, Rz(90, {2, 0, 0})}, {{2, 2}, Rz(180, {0, 2, 1})},
  };
  for (const auto& [id, T] : expected) {
    EXPECT_TRUE(r.estimates.at(id).IsApprox(T, 1e-15)) << id.robot << "," << id.k;
  }
  EXPECT_FALSE(r.smoothed.has_value());
  for (const auto& s : r.steps) {
    EXPECT_TRUE(s.solves.empty());
    EXPECT_TRUE(s.sent.empty());
  }
}

TEST(DeadReckoning, NoiseFreeSimulationIsExact) {
  SimOptions o;
  o.steps = 500;
  o.odom_rot_sigma = o.odom_trans_sigma = 0;
  const MeasurementSet set = Simulate(o, 7);
  DeadReckoning dr;
  const RunResult r = RunEstimator(dr, set);
  ASSERT_EQ(r.estimates.size(), set.truth->size());
  for (const auto& [id, T] : *set.truth) {
    EXPECT_TRUE(r.estimates.at(id).IsApprox(T, 1e-9)) << id.robot << "," << id.k;
  }
}

TEST(DeadReckoning, RejectsStepsOutOfOrder) {
  DeadReckoning dr;
  dr.Reset({{{1, SE3()}}, {}});
  EXPECT_THROW(dr.Step({1, {}}), InternalError);
}

}  // namespace
}  // namespace mrloc
