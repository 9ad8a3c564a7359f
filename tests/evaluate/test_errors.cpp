// evaluate: errors and the Sec. 6 statistics (bias ‖E[e]‖, std √tr Cov, RMS) against numbers
// computed by hand for 3 trials (tests/data/evaluate/README.md), in the library and the CLI.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/test_util.h"
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "evaluate/errors.h"

namespace mrloc {
namespace {

const ErrorStatistics::Row& Find(const std::vector<ErrorStatistics::Row>& rows, int k, int robot) {
  for (const auto& r : rows) {
    if (r.id.k == k && r.id.robot == robot) return r;
  }
  throw std::runtime_error("no row");
}

TEST(Evaluate, ThreeTrialsByHand) {
  const PoseTable truth = ReadPoseTable(test::TestData("evaluate/truth.csv"));
  ErrorStatistics stats;
  MatchCounts c3;
  for (int t = 1; t <= 3; ++t) {
    const PoseTable est = ReadPoseTable(test::TestData("evaluate/trial" + std::to_string(t) + ".csv"));
    stats.Add(ComputeErrors(truth, est, t == 3 ? &c3 : nullptr));
  }
  EXPECT_EQ(c3.matched, 4);
  EXPECT_EQ(c3.estimates_without_truth, 1);
  EXPECT_EQ(c3.truth_without_estimate, 0);
  const auto rows = stats.Rows();
  ASSERT_EQ(rows.size(), 4u);

  const auto& r11 = Find(rows, 1, 1);
  EXPECT_EQ(r11.n, 3);
  EXPECT_NEAR(r11.bias, 1.0, 1e-15);
  EXPECT_NEAR(r11.std, std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(r11.rms, std::sqrt(7.0 / 3), 1e-15);
  EXPECT_NEAR(r11.mean.y(), 1.0, 1e-15);

  const auto& r12 = Find(rows, 1, 2);
  EXPECT_NEAR(r12.bias, 3.0, 1e-15);
  EXPECT_NEAR(r12.std, 0.0, 1e-15);
  EXPECT_NEAR(r12.rms, 3.0, 1e-15);

  const auto& r02 = Find(rows, 0, 2);
  EXPECT_NEAR(r02.bias, 0.0, 1e-15);
  EXPECT_NEAR(r02.rot_mean, 0.2, 1e-14);
  EXPECT_NEAR(r02.rot_rms, std::sqrt(0.14 / 3), 1e-14);
}

TEST(Evaluate, StdIsUndefinedForOneTrial) {
  ErrorStatistics stats;
  stats.Add(PoseError{{1, 0}, Vec3(1, 0, 0), 0});
  EXPECT_TRUE(std::isnan(stats.Rows()[0].std));
  EXPECT_NEAR(stats.Rows()[0].bias, 1.0, 0);
}

TEST(Evaluate, StreamingMatchesTwoPassOnManyTrials) {
  // Welford's update against the textbook two-pass sample covariance.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(5, 0.01);
  std::vector<Vec3> es;
  ErrorStatistics stats;
  for (int t = 0; t < 1000; ++t) {
    es.emplace_back(n(rng), n(rng), n(rng));
    stats.Add(PoseError{{1, 0}, es.back(), 0});
  }
  Vec3 mean = Vec3::Zero();
  for (const auto& e : es) mean += e / 1000.0;
  double tr = 0;
  for (const auto& e : es) tr += (e - mean).squaredNorm() / 999.0;
  EXPECT_NEAR(stats.Rows()[0].std, std::sqrt(tr), 1e-13);
  EXPECT_NEAR(stats.Rows()[0].bias, mean.norm(), 1e-12);
}

TEST(Evaluate, DefaultTableSteps) {
  EXPECT_EQ(DefaultTableSteps(200), (std::vector<int>{0, 50, 100, 150, 200}));
  EXPECT_EQ(DefaultTableSteps(2), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(DefaultTableSteps(0), (std::vector<int>{0}));
}

}  // namespace
}  // namespace mrloc
