// The streaming Poisson bootstrap: weights with the Poisson(1) moments, intervals that match
// the closed-form standard error of a mean, and independence from the order of the trials.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/test_util.h"
#include "evaluate/bootstrap.h"

namespace mrloc {
namespace {

TEST(Bootstrap, WeightsArePoissonOne) {
  double sum = 0, sum2 = 0, zeros = 0;
  constexpr int n = 200000;
  for (int t = 0; t < n; ++t) {
    const int w = BootstrapStatistics::Weight(5, t, t % 7);
    sum += w, sum2 += w * w, zeros += (w == 0);
  }
  EXPECT_NEAR(sum / n, 1.0, 0.01);                          // mean 1
  EXPECT_NEAR(sum2 / n - (sum / n) * (sum / n), 1.0, 0.02); // variance 1
  EXPECT_NEAR(zeros / n, std::exp(-1.0), 0.005);            // P(0) = 1/e
}

std::vector<PoseError> Trial(double x) { return {PoseError{{1, 3}, Vec3(x, 0, 0), 0}}; }

TEST(Bootstrap, BiasIntervalMatchesTheStandardErrorOfTheMean) {
  // e = (x, 0, 0), x ~ N(2, 0.5²): bias = |mean x| with standard error 0.5/√n.
  std::mt19937_64 rng(1);
  std::normal_distribution<double> x(2, 0.5);
  constexpr int n = 400;
  BootstrapStatistics b(1000, 9);
  for (int t = 0; t < n; ++t) b.AddTrial(t, Trial(x(rng)));
  const auto rows = b.Rows();
  ASSERT_EQ(rows.size(), 1u);
  const auto& r = rows[0];
  EXPECT_EQ(r.point.n, n);
  const double half_width = 1.96 * 0.5 / std::sqrt(n);
  EXPECT_NEAR((r.bias_hi - r.bias_lo) / 2, half_width, 0.15 * half_width);
  EXPECT_LT(r.bias_lo, r.point.bias);
  EXPECT_GT(r.bias_hi, r.point.bias);
  EXPECT_LT(r.std_lo, 0.5);
  EXPECT_GT(r.std_hi, 0.5);
}

TEST(Bootstrap, IndependentOfTrialOrder) {
  BootstrapStatistics a(200, 3), b(200, 3);
  for (int t = 0; t < 50; ++t) a.AddTrial(t, Trial(0.1 * t));
  for (int t = 49; t >= 0; --t) b.AddTrial(t, Trial(0.1 * t));
  EXPECT_NEAR(a.Rows()[0].bias_lo, b.Rows()[0].bias_lo, 1e-12);
  EXPECT_NEAR(a.Rows()[0].std_hi, b.Rows()[0].std_hi, 1e-12);
  BootstrapStatistics none(0, 3);
  none.AddTrial(0, Trial(1));
  EXPECT_TRUE(std::isnan(none.Rows()[0].bias_lo));
}

}  // namespace
}  // namespace mrloc
