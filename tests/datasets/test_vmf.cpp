// Wood's VMF sampler on S³ against closed forms: E[qw] = I₂(κ)/I₁(κ), an isotropic vector part,
// and the large-κ rotation-vector covariance (4/κ)·I₃.
#include <gtest/gtest.h>

#include <cmath>

#include "common/test_util.h"
#include "datasets/sim/vmf.h"

namespace mrloc {
namespace {

class Vmf : public ::testing::TestWithParam<double> {};

TEST_P(Vmf, MomentsMatchClosedForms) {
  const double kappa = GetParam();
  std::mt19937_64 rng(77);
  constexpr int n = 100000;
  double sum_w = 0, sum_w2 = 0;
  Vec3 sum_v = Vec3::Zero();
  Mat3 sum_phi = Mat3::Zero();
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond q = SampleVmfQuaternion(kappa, rng);
    ASSERT_NEAR(q.norm(), 1.0, 1e-12);
    sum_w += q.w();
    sum_w2 += q.w() * q.w();
    sum_v += q.vec();
    const Vec3 phi = SO3::FromQuaternion(q).Log();
    sum_phi += phi * phi.transpose();
  }
  const double mean_w = sum_w / n;
  const double sd_w = std::sqrt(sum_w2 / n - mean_w * mean_w);
  // E[w] within 5 standard errors.
  EXPECT_NEAR(mean_w, VmfMeanResultantLength(kappa), 5 * sd_w / std::sqrt(n)) << kappa;
  // The vector part is isotropic: mean zero.
  EXPECT_LT(sum_v.norm() / n, 5 * std::sqrt(1 - mean_w * mean_w) / std::sqrt(n));
  if (kappa >= 100) {
    // Rotation vector ≈ N(0, 4/κ I) for large κ (the density ∝ exp(−κθ²/8)).
    const Mat3 cov = sum_phi / n;
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(cov(a, a) * kappa / 4, 1.0, 0.05) << kappa;
    EXPECT_NEAR(cov(0, 1) * kappa / 4, 0.0, 0.03);
  }
}

INSTANTIATE_TEST_SUITE_P(Kappas, Vmf, ::testing::Values(1.0, 10.0, 100.0, 1e4, 1e6));

TEST(Vmf, MeanResultantLengthIsContinuousAcrossItsTwoForms) {
  // Across the switch at κ = 500 (slope dA/dκ ≈ 3/(2κ²) = 6e-6 there).
  EXPECT_NEAR(VmfMeanResultantLength(500 - 1e-6), VmfMeanResultantLength(500 + 1e-6), 1e-10);
  EXPECT_NEAR(VmfMeanResultantLength(1e4), 1 - 3.0 / (2 * 1e4), 1e-7);  // A₄(κ) ≈ 1 − 3/(2κ)
  std::mt19937_64 rng(1);
  EXPECT_THROW(SampleVmfQuaternion(0, rng), InternalError);
}

}  // namespace
}  // namespace mrloc
