// Noise models (estimate/graph/noise.h): the bearing basis, the projected covariances against
// finite differences of each part's tangent coordinates, the checks, the square-root information.
#include <gtest/gtest.h>

#include <limits>
#include <random>

#include "estimate/graph/noise.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

Mat6 RandomSpd(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  Mat6 A;
  for (int i = 0; i < 36; ++i) A(i) = n(rng);
  return A * A.transpose() * 0.01 + Mat6::Identity() * 1e-3;
}

TEST(Noise, BearingBasisIsOrthonormalRightHandedAndTangent) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0, 1);
  std::vector<Vec3> taus{Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ(), Vec3(1, 1, 1).normalized()};
  for (int i = 0; i < 20; ++i) taus.push_back(Vec3(n(rng), n(rng), n(rng)).normalized());
  for (const Vec3& tau : taus) {
    const auto B = BearingBasis(tau);
    EXPECT_NEAR((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 0, 1e-14);
    EXPECT_NEAR((B.transpose() * tau).norm(), 0, 1e-14);
    EXPECT_NEAR((B.col(0).cross(B.col(1)) - tau).norm(), 0, 1e-14);
  }
}

// The tangent coordinates of part `to` of z·Exp(ξ) relative to part `to` of z (formats.md §2.1).
Eigen::VectorXd PartTangent(const PoseMeasurement& z, const Vec6& xi, MeasurementType to) {
  const SE3 T = z.T_ij * SE3::Exp(xi);
  const Vec3 t0 = z.T_ij.translation(), t = T.translation();
  switch (to) {
    case MeasurementType::kOrientation: return (z.T_ij.rotation().Inverse() * T.rotation()).Log();
    case MeasurementType::kPosition: return t - t0;
    case MeasurementType::kBearing: {
      // β with (τ0 + Bβ)/‖·‖ = τ: β = Bᵀτ / (τ0·τ).
      const Vec3 tau0 = t0.normalized(), tau = t.normalized();
      return BearingBasis(tau0).transpose() * tau / tau0.dot(tau);
    }
    case MeasurementType::kDistance: return Eigen::VectorXd::Constant(1, t.norm() - t0.norm());
    case MeasurementType::kPose: break;
  }
  return (z.T_ij.Inverse() * T).Log();
}

TEST(Noise, ProjectedCovarianceIsJSigmaJtWithTheJacobianByFiniteDifferences) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n(0, 1);
  for (int trial = 0; trial < 10; ++trial) {
    Vec6 x;
    for (int i = 0; i < 6; ++i) x[i] = n(rng);
    const PoseMeasurement z{SE3::Exp(x)};
    const Mat6 S = RandomSpd(rng);
    for (MeasurementType to : {MeasurementType::kOrientation, MeasurementType::kPosition, MeasurementType::kBearing,
                               MeasurementType::kDistance}) {
      const int m = TangentDim(to);
      Eigen::MatrixXd J(m, 6);
      const double h = 1e-6;
      for (int a = 0; a < 6; ++a) {
        const Vec6 e = Vec6::Unit(a) * h;
        J.col(a) = (PartTangent(z, e, to) - PartTangent(z, -e, to)) / (2 * h);
      }
      const Eigen::MatrixXd expected = J * S * J.transpose();
      const auto got = ProjectPoseCovariance(z, S, to);
      ASSERT_TRUE(got);
      ASSERT_EQ(got->rows(), m);
      EXPECT_LT((Eigen::MatrixXd(*got) - expected).norm(), 1e-7 * expected.norm()) << ToString(to);
    }
  }
  // No bearing of a zero translation.
  EXPECT_FALSE(ProjectPoseCovariance(PoseMeasurement{SE3()}, Mat6::Identity(), MeasurementType::kBearing));
}

TEST(Noise, ProjectionCarriesEachRowsCovariance) {
  MeasurementSet set;
  set.initial[1] = SE3();
  set.initial[2] = SE3();
  const PoseMeasurement z{SE3(SO3::FromAxisAngle(Vec3::UnitZ(), 0.3), Vec3(2, 1, 0))};
  std::mt19937_64 rng(1);
  const Mat6 S = RandomSpd(rng);
  set.inter_robot.push_back({0, 1, 2, z, 3, Covariance(S)});
  set.inter_robot.push_back({0, 2, 1, z, 4, Covariance()});  // none: stays none
  const MeasurementSet b = ProjectMeasurementSet(set, MeasurementType::kBearing);
  EXPECT_LT((Eigen::MatrixXd(b.inter_robot[0].cov) - Eigen::MatrixXd(*ProjectPoseCovariance(z, S, MeasurementType::kBearing))).norm(), 1e-15);
  EXPECT_EQ(b.inter_robot[1].cov.size(), 0);
}

TEST(Noise, CovarianceProblemNamesWhatIsWrong) {
  Covariance ok = Covariance::Identity(3, 3);
  EXPECT_EQ(CovarianceProblem(ok, 3), "");
  EXPECT_NE(CovarianceProblem(ok, 2).find("not 2x2"), std::string::npos);
  Covariance asym = ok;
  asym(0, 1) = 0.5;
  EXPECT_NE(CovarianceProblem(asym, 3).find("not symmetric"), std::string::npos);
  Covariance indefinite = ok;
  indefinite(2, 2) = -1;
  EXPECT_NE(CovarianceProblem(indefinite, 3).find("not positive definite"), std::string::npos);
  Covariance singular = ok;
  singular(2, 2) = 0;
  EXPECT_NE(CovarianceProblem(singular, 3).find("not positive definite"), std::string::npos);
  Covariance nan = ok;
  nan(1, 1) = std::nan("");
  EXPECT_NE(CovarianceProblem(nan, 3).find("NaN"), std::string::npos);
  Covariance inf = ok;
  inf(0, 0) = std::numeric_limits<double>::infinity();
  EXPECT_NE(CovarianceProblem(inf, 3).find("infinite"), std::string::npos);
  // Denormal-tiny: a subnormal entry, and a variance so small its information overflows a cost.
  Covariance subnormal = ok;
  subnormal(0, 1) = subnormal(1, 0) = std::numeric_limits<double>::denorm_min();
  EXPECT_NE(CovarianceProblem(subnormal, 3).find("subnormal"), std::string::npos);
  Covariance tiny = ok * 1e-30;
  EXPECT_NE(CovarianceProblem(tiny, 3).find("below 1e-24"), std::string::npos);
  Covariance at_floor = ok * kMinCovarianceEigenvalue;
  EXPECT_EQ(CovarianceProblem(at_floor, 3), "");
  // Positive pivots, yet singular in double precision: λ = 1e-20 beside 1.
  Covariance ill = ok;
  ill(2, 2) = 1e-20;
  EXPECT_NE(CovarianceProblem(ill, 3).find("numerically singular"), std::string::npos);
  // Indefinite with every diagonal entry positive: only the factorization sees it.
  Covariance hidden = ok;
  hidden(0, 1) = hidden(1, 0) = 1.5;
  EXPECT_NE(CovarianceProblem(hidden, 3).find("not positive definite"), std::string::npos);
}

TEST(Noise, UpperTriangleRoundTripAndSquareRootInformation) {
  std::mt19937_64 rng(9);
  const Covariance S = RandomSpd(rng);
  const std::vector<double> cells = UpperTriangle(S);
  EXPECT_EQ(cells.size(), 21u);
  EXPECT_EQ(cells[1], S(0, 1));
  EXPECT_EQ(cells[6], S(1, 1));
  EXPECT_EQ(Eigen::MatrixXd(FromUpperTriangle(cells, 6)), Eigen::MatrixXd(S));
  const Eigen::MatrixXd L = SqrtInformation(S);
  EXPECT_LT((L.transpose() * L * Eigen::MatrixXd(S) - Eigen::MatrixXd::Identity(6, 6)).norm(), 1e-9);
}

}  // namespace
}  // namespace mrloc
