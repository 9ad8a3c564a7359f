// NEES and χ² bounds (evaluate/consistency.h): quantiles against tabulated values, and the NEES
// of errors drawn from the covariance itself (consistent by construction) inside its bounds,
// while an overconfident covariance is flagged.
#include <gtest/gtest.h>

#include <random>

#include "evaluate/consistency.h"

namespace mrloc {
namespace {

TEST(ChiSquare, QuantilesMatchTables) {
  // Abramowitz & Stegun Table 26.8 / standard χ² tables.
  EXPECT_NEAR(ChiSquareQuantile(0.975, 6), 14.4494, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 6), 1.23734, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 3), 9.34840, 1e-4);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 3), 0.215795, 1e-5);
  EXPECT_NEAR(ChiSquareQuantile(0.975, 120), 152.211, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.025, 120), 91.5726, 1e-3);
  EXPECT_NEAR(ChiSquareQuantile(0.5, 2), 2 * std::log(2.0), 1e-10);  // χ²(2) is exponential
}

Mat6 Spd(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Mat6 A;
  for (int i = 0; i < 36; ++i) A(i) = n(rng);
  return A * A.transpose() * 1e-4 + Mat6::Identity() * 1e-5;
}

TEST(Nees, ErrorsDrawnFromTheCovarianceAreConsistentAndOverconfidenceIsNot) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0, 1);
  NeesStatistics good, over;
  const int trials = 400;
  std::vector<Mat6> P;
  for (int k = 0; k < 3; ++k) P.push_back(Spd(rng));
  for (int t = 0; t < trials; ++t) {
    PoseTable truth, est;
    CovarianceTable cov, small;
    for (int k = 0; k < 3; ++k) {
      const PoseId id{1, k};
      const SE3 T_hat(SO3::Exp(Vec3(0.1 * k, 0.2, -0.3)), Vec3(k, 2, 0.5));
      Vec6 z;
      for (int i = 0; i < 6; ++i) z[i] = n(rng);
      const Mat6 L = P[k].llt().matrixL();
      truth[id] = T_hat * SE3::Exp(L * z);  // T = T̂·Exp(ξ), ξ ~ N(0, P)
      est[id] = T_hat;
      cov[id] = P[k];
      small[id] = P[k] / 4;  // claims twice the accuracy it has
    }
    good.AddTrial(truth, est, cov);
    over.AddTrial(truth, est, small);
  }
  for (const auto& r : good.Rows()) {
    EXPECT_EQ(r.n, trials);
    EXPECT_GT(r.pose, r.pose_lo);
    EXPECT_LT(r.pose, r.pose_hi);
    EXPECT_NEAR(r.pose, 6, 0.6);
    EXPECT_NEAR(r.position, 3, 0.4);
  }
  for (const auto& r : over.Rows()) EXPECT_GT(r.pose, r.pose_hi);
  const auto avg = good.AverageOverSteps();
  ASSERT_EQ(avg.size(), 1u);
  EXPECT_EQ(avg[0].n, trials);  // the bounds of one step's trials
  EXPECT_DOUBLE_EQ(avg[0].pose_hi, good.Rows()[0].pose_hi);
  double mean = 0;  // the mean of the three steps' means
  for (const auto& r : good.Rows()) mean += r.pose / 3;
  EXPECT_NEAR(avg[0].pose, mean, 1e-12);
  EXPECT_GT(avg[0].pose, avg[0].pose_lo);
  EXPECT_LT(avg[0].pose, avg[0].pose_hi);
  const std::string csv = NeesCsv(avg, "variant,", "pose,");
  EXPECT_EQ(csv.rfind("variant,k,robot,n,nees", 0), 0u) << csv;
  EXPECT_NE(csv.find("\npose,all,1,400,"), std::string::npos) << csv;
}

}  // namespace
}  // namespace mrloc
