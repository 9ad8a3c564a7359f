// The minimal simulator: deterministic per seed, noise-free data consistent with the truth,
// the range rule, and trial seeds that do not collide.
#include <gtest/gtest.h>

#include "common/test_util.h"

#include <set>

#include "datasets/io/measurement_io.h"
#include "estimate/common/error.h"
#include "datasets/sim/seed.h"
#include "datasets/sim/simulator.h"
#include "datasets/sim/vmf.h"

namespace mrloc {
namespace {

TEST(Simulator, SameSeedSameDataOtherSeedOtherData) {
  SimOptions o;
  o.steps = 30;
  EXPECT_EQ(FormatInterRobot(Simulate(o, 5).inter_robot),
            FormatInterRobot(Simulate(o, 5).inter_robot));
  EXPECT_NE(FormatInterRobot(Simulate(o, 5).inter_robot),
            FormatInterRobot(Simulate(o, 6).inter_robot));
}

TEST(Simulator, NoiseFreeMeasurementsMatchTruthAndRange) {
  SimOptions o;
  o.steps = 100;
  o.drop_fraction = 0;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  const MeasurementSet s = Simulate(o, 1);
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

TEST(Simulator, DropFractionIsRespected) {
  SimOptions o;
  o.steps = 400;
  o.drop_fraction = 0;
  const double all = static_cast<double>(Simulate(o, 2).inter_robot.size());
  o.drop_fraction = 0.25;
  const double kept = static_cast<double>(Simulate(o, 2).inter_robot.size());
  EXPECT_NEAR(kept / all, 0.75, 0.03);
}

TEST(Simulator, ValidateRejectsBadOptions) {
  SimOptions o;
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

namespace mrloc {
namespace {

SimOptions NoiseFree(const std::string& path, const std::string& type = "pose") {
  SimOptions o;
  o.path = *ParseEnum<SimPath>(path);
  o.type = *ParseMeasurementType(type);
  o.steps = 120;
  o.drop_fraction = 0;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = o.distance_sigma = 0;
  return o;
}

class SimPaths : public ::testing::TestWithParam<std::string> {};

TEST_P(SimPaths, NoiseFreeOdometryComposesToTruthAndSpeedIsRespected) {
  const SimOptions o = NoiseFree(GetParam());
  const MeasurementSet s = Simulate(o, 3);
  const PoseTable& truth = *s.truth;
  for (const auto& r : s.inter_time) {
    EXPECT_TRUE(r.T_prev_curr.IsApprox(truth.at({r.robot, r.k - 1}).Inverse() * truth.at({r.robot, r.k}), 1e-12));
  }
  // Every robot moves about speed·dt per step (set-point walks exactly; curved paths a little
  // less along the chord, the zig-zag's climb a little more).
  for (int i = 1; i <= o.robots; ++i) {
    double travelled = 0;
    for (int k = 1; k <= o.steps; ++k) {
      const double d = (truth.at({i, k}).translation() - truth.at({i, k - 1}).translation()).norm();
      ASSERT_TRUE(std::isfinite(d));
      travelled += d;
    }
    EXPECT_GT(travelled / (o.steps * o.speed * o.dt), 0.7) << GetParam();
    EXPECT_LT(travelled / (o.steps * o.speed * o.dt), 3.0) << GetParam();
  }
  // Body x is along the motion.
  const SE3& a = truth.at({1, 10});
  const Vec3 step = truth.at({1, 11}).translation() - a.translation();
  EXPECT_GT((a.rotation() * Vec3::UnitX()).dot(step.normalized()), 0.5) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Paths, SimPaths,
                         ::testing::Values("loops", "zigzag", "setpoint", "parallel", "sinusoid"));

TEST(Simulator, RobotPathsDoNotDependOnTeamSize) {
  for (const char* path : {"zigzag", "parallel", "sinusoid"}) {
    SimOptions a = NoiseFree(path), b = a;
    b.robots = 2;
    EXPECT_TRUE(SimTrajectory(a, 1).at({1, 77}).IsApprox(SimTrajectory(b, 1).at({1, 77}), 0)) << path;
    EXPECT_TRUE(SimTrajectory(a, 1).at({2, 77}).IsApprox(SimTrajectory(b, 1).at({2, 77}), 0)) << path;
  }
}

TEST(Simulator, ZigzagPathsAreDistinctAndParallelLinesAreParallel) {
  const PoseTable z = SimTrajectory(NoiseFree("zigzag"), 1);
  for (int i = 1; i <= 5; ++i) {
    for (int j = i + 1; j <= 5; ++j) {
      // Not a translated copy: the lateral offsets between i and j vary over time.
      double lo = 1e9, hi = -1e9;
      for (int k = 0; k <= 120; ++k) {
        const double dy = z.at({j, k}).translation().y() - z.at({i, k}).translation().y();
        lo = std::min(lo, dy), hi = std::max(hi, dy);
      }
      EXPECT_GT(hi - lo, 0.5) << i << " " << j;
    }
  }
  const PoseTable p = SimTrajectory(NoiseFree("parallel"), 1);
  const Vec3 d1 = p.at({1, 120}).translation() - p.at({1, 0}).translation();
  const Vec3 d5 = p.at({5, 120}).translation() - p.at({5, 0}).translation();
  EXPECT_GT(d1.normalized().dot(d5.normalized()), std::cos(0.1));
}

class SimType : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(SimType, NoiseFreeMeasurementsArePredictedByTruth) {
  const SimOptions o = NoiseFree("zigzag", std::string(ToString(GetParam())));
  const MeasurementSet s = Simulate(o, 2);
  ASSERT_GT(s.inter_robot.size(), 20u);
  for (const auto& r : s.inter_robot) {
    ASSERT_EQ(TypeOf(r.z), GetParam());
    const Measurement want = Predict(GetParam(), s.truth->at({r.observer, r.k}), s.truth->at({r.target, r.k}));
    // Compare through the projection table: the pose part that this type keeps.
    std::visit(
        [&](const auto& z) {
          using Z = std::decay_t<decltype(z)>;
          const Z& w = std::get<Z>(want);
          if constexpr (std::is_same_v<Z, PoseMeasurement>) EXPECT_TRUE(z.T_ij.IsApprox(w.T_ij, 1e-12));
          else if constexpr (std::is_same_v<Z, OrientationMeasurement>) EXPECT_TRUE(z.R_ij.IsApprox(w.R_ij, 1e-12));
          else if constexpr (std::is_same_v<Z, PositionMeasurement>) EXPECT_LT((z.t_ij - w.t_ij).norm(), 1e-12);
          else if constexpr (std::is_same_v<Z, BearingMeasurement>) EXPECT_LT((z.tau_ij - w.tau_ij).norm(), 1e-12);
          else EXPECT_NEAR(z.d_ij, w.d_ij, 1e-12);
        },
        r.z);
  }
}

INSTANTIATE_TEST_SUITE_P(Types, SimType, ::testing::ValuesIn(kAllMeasurementTypes),
                         [](const auto& p) { return std::string(ToString(p.param)); });

std::vector<std::tuple<int, int, int>> Pattern(const MeasurementSet& s) {
  std::vector<std::tuple<int, int, int>> v;
  for (const auto& r : s.inter_robot) v.emplace_back(r.k, r.observer, r.target);
  return v;
}

TEST(Simulator, NeighbourPatternAndPathsCanBeHeldFixedAcrossTrials) {
  SimOptions o;
  o.path = SimPath::kZigzag;
  o.steps = 100;
  EXPECT_NE(Pattern(Simulate(o, 1)), Pattern(Simulate(o, 2)));  // default: drops vary per trial
  o.neighbour_seed = 7;
  const MeasurementSet a = Simulate(o, 1), b = Simulate(o, 2);
  EXPECT_EQ(Pattern(a), Pattern(b));  // same pattern, different noise
  EXPECT_FALSE(a.inter_time[5].T_prev_curr.IsApprox(b.inter_time[5].T_prev_curr, 1e-9));

  o.path = SimPath::kSetpoint;
  o.neighbour_seed = -1;
  EXPECT_FALSE(SimTrajectory(o, 1).at({1, 50}).IsApprox(SimTrajectory(o, 2).at({1, 50}), 1e-6));
  o.path_seed = 11;
  EXPECT_TRUE(SimTrajectory(o, 1).at({1, 50}).IsApprox(SimTrajectory(o, 2).at({1, 50}), 0));
}

TEST(Simulator, VmfOdometryNoiseHasTheRequestedConcentration) {
  SimOptions o;
  o.rotation_noise = RotationNoiseModel::kVmf;
  o.odom_kappa = 400;
  o.steps = 2000;
  o.robots = 2;
  const MeasurementSet s = Simulate(o, 5);
  double sum_w = 0;
  for (const auto& r : s.inter_time) {
    const SE3 T = s.truth->at({r.robot, r.k - 1}).Inverse() * s.truth->at({r.robot, r.k});
    sum_w += std::abs((T.rotation().Inverse() * r.T_prev_curr.rotation()).ToQuaternion().w());
  }
  const double n = static_cast<double>(s.inter_time.size());
  // E[qw] = A₄(κ) = I₂(κ)/I₁(κ) ≈ 0.99625; its standard error here is ~4e-5.
  EXPECT_NEAR(sum_w / n, VmfMeanResultantLength(400), 2e-4);
}

TEST(Simulator, VelocityAndRangeProportionalNoiseMatchesEachRowsCovariance) {
  // The distributed MAP paper's noise (Nerurkar et al. 2009, Sec. VI): σ_v = 10 % v, σ_ω in
  // rad/s, σ_d = 5 % d, with a bearing and a distance row per measured pair.
  SimOptions o;
  o.robots = 3;
  o.steps = 400;
  o.dt = 0.1;
  o.path = SimPath::kSinusoid;
  o.speed = 2;
  o.climb = 0;
  o.range = 100;
  o.drop_fraction = 0;
  o.type = MeasurementType::kBearing;
  o.with_distance = true;
  o.odom_speed_fraction = 0.1;
  o.odom_yaw_rate_sigma = 0.05;
  o.odom_trans_sigma = 0.002;
  o.odom_rot_sigma = 0.001;
  o.distance_sigma = 0.01;
  o.distance_fraction = 0.05;
  const MeasurementSet s = Simulate(o, 9);
  // Odometry: ξ with T_true = T_meas·Exp(ξ) whitened by the row's covariance: χ² with 6 dof.
  double chi2 = 0, x_var = 0;
  for (const auto& r : s.inter_time) {
    const SE3 T = s.truth->at({r.robot, r.k - 1}).Inverse() * s.truth->at({r.robot, r.k});
    const Vec6 xi = (r.T_prev_curr.Inverse() * T).Log();
    ASSERT_EQ(r.cov.rows(), 6);
    chi2 += xi.dot(Mat6(r.cov).ldlt().solve(xi));
    x_var += r.cov(0, 0);
  }
  const double n = static_cast<double>(s.inter_time.size());
  EXPECT_NEAR(chi2 / n, 6.0, 0.4);  // standard error 3.46/√1200 = 0.1
  // Along-track variance: (0.1 · 2 m/s · 0.1 s)² + 0.002² on average.
  EXPECT_NEAR(x_var / n, 0.02 * 0.02 + 0.002 * 0.002, 0.2 * 0.02 * 0.02);
  // Distances: one after each bearing, of the same pair, with σ² = 0.01² + (0.05 d)².
  double chi2_d = 0;
  long distances = 0;
  for (std::size_t i = 0; i < s.inter_robot.size(); ++i) {
    const InterRobotRow& r = s.inter_robot[i];
    if (i % 2 == 0) {
      EXPECT_EQ(TypeOf(r.z), MeasurementType::kBearing);
      continue;
    }
    ASSERT_EQ(TypeOf(r.z), MeasurementType::kDistance);
    EXPECT_EQ(r.observer, s.inter_robot[i - 1].observer);
    EXPECT_EQ(r.target, s.inter_robot[i - 1].target);
    EXPECT_EQ(r.k, s.inter_robot[i - 1].k);
    const double d = (s.truth->at({r.target, r.k}).translation() - s.truth->at({r.observer, r.k}).translation()).norm();
    EXPECT_NEAR(r.cov(0, 0), 0.01 * 0.01 + 0.05 * d * 0.05 * d, 1e-12);
    const double e = std::get<DistanceMeasurement>(r.z).d_ij - d;
    chi2_d += e * e / r.cov(0, 0);
    ++distances;
  }
  EXPECT_NEAR(chi2_d / static_cast<double>(distances), 1.0, 0.12);  // standard error 1.41/√1203
  o.type = MeasurementType::kDistance;
  EXPECT_THROW(o.Validate(), UsageError);  // with_distance needs bearings
}

TEST(Simulator, ValidateNamesBadValues) {
  // Bad choices (path, type, rotation_noise) cannot be set: they are enums, rejected when read
  // (tests/pipeline/test_config.cpp).
  SimOptions o;
  o.meas_kappa = 0;
  EXPECT_THROW(o.Validate(), UsageError);
}

}  // namespace
}  // namespace mrloc
