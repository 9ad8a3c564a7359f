// The minimal simulator: deterministic per seed, noise-free data consistent with the truth,
// the range rule, and trial seeds that do not collide.
#include <gtest/gtest.h>

#include "common/test_util.h"

#include <set>

#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "datasets/sim/seed.h"
#include "datasets/sim/simple_sim.h"

namespace mrloc {
namespace {

TEST(SimpleSim, SameSeedSameDataOtherSeedOtherData) {
  SimpleSimOptions o;
  o.steps = 30;
  EXPECT_EQ(FormatInterRobot(SimulateSimple(o, 5).inter_robot),
            FormatInterRobot(SimulateSimple(o, 5).inter_robot));
  EXPECT_NE(FormatInterRobot(SimulateSimple(o, 5).inter_robot),
            FormatInterRobot(SimulateSimple(o, 6).inter_robot));
}

TEST(SimpleSim, NoiseFreeMeasurementsMatchTruthAndRange) {
  SimpleSimOptions o;
  o.steps = 100;
  o.drop_fraction = 0;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  const MeasurementSet s = SimulateSimple(o, 1);
  const PoseTable& truth = *s.truth;
  EXPECT_EQ(s.inter_time.size(), static_cast<std::size_t>(o.robots * o.steps));
  for (const auto& r : s.inter_time) {
    const SE3 expected = truth.at({r.robot, r.k - 1}).Inverse() * truth.at({r.robot, r.k});
    EXPECT_TRUE(r.T_prev_curr.IsApprox(expected, 1e-12));
  }
  // With no drops, exactly the pairs within range appear, once per step (i < j).
  long in_range = 0;
  for (int k = 0; k <= o.steps; ++k) {
    for (int i = 1; i <= o.robots; ++i) {
      for (int j = i + 1; j <= o.robots; ++j) {
        in_range += (truth.at({i, k}).translation() - truth.at({j, k}).translation()).norm() < o.range;
      }
    }
  }
  EXPECT_EQ(static_cast<long>(s.inter_robot.size()), in_range);
  EXPECT_GT(in_range, 0);
  for (const auto& r : s.inter_robot) {
    const SE3 expected = truth.at({r.observer, r.k}).Inverse() * truth.at({r.target, r.k});
    EXPECT_TRUE(std::get<PoseMeasurement>(r.z).T_ij.IsApprox(expected, 1e-12));
  }
}

TEST(SimpleSim, DropFractionIsRespected) {
  SimpleSimOptions o;
  o.steps = 400;
  o.drop_fraction = 0;
  const double all = static_cast<double>(SimulateSimple(o, 2).inter_robot.size());
  o.drop_fraction = 0.25;
  const double kept = static_cast<double>(SimulateSimple(o, 2).inter_robot.size());
  EXPECT_NEAR(kept / all, 0.75, 0.03);
}

TEST(SimpleSim, ValidateRejectsBadOptions) {
  SimpleSimOptions o;
  o.robots = 0;
  EXPECT_THROW(o.Validate(), UsageError);
  o = {};
  o.drop_fraction = 1.5;
  EXPECT_THROW(o.Validate(), UsageError);
  o = {};
  o.odom_rot_sigma = -1;
  EXPECT_THROW(o.Validate(), UsageError);
}

TEST(TrialSeed, DistinctAcrossTrialsAndMasters) {
  std::set<std::uint64_t> seeds;
  for (std::uint64_t m = 0; m < 10; ++m) {
    for (std::uint64_t t = 0; t < 1000; ++t) seeds.insert(TrialSeed(m, t));
  }
  EXPECT_EQ(seeds.size(), 10000u);
}

}  // namespace
}  // namespace mrloc
