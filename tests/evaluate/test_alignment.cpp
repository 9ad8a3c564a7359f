// Trajectory alignment and ATE/RPE (evaluate/alignment.h): Umeyama against hand-computed
// transforms, its optimality against perturbations, the reflection case, degenerate input, the
// scopes and fitted steps, and ATE/RPE against hand-computed values.
#include <gtest/gtest.h>

#include <random>

#include "common/test_util.h"
#include "evaluate/alignment.h"

namespace mrloc {
namespace {

const Mat3 kRz90 = (Mat3() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();

TEST(Alignment, UmeyamaRecoversAHandComputedSimilarity) {
  // y = 2·Rz(90°)·x + (1, 2, 3), worked by hand.
  const std::vector<Vec3> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  const std::vector<Vec3> y = {{1, 2, 3}, {1, 4, 3}, {-1, 2, 3}};
  const Similarity S = Umeyama(x, y, true);
  EXPECT_NEAR((S.R - kRz90).norm(), 0, 1e-12);
  EXPECT_NEAR(S.s, 2, 1e-12);
  EXPECT_NEAR((S.t - Vec3(1, 2, 3)).norm(), 0, 1e-12);
  // Without scale, y = x/2: R = I (Sxy is a multiple of Sxx) and t = mean(y) − mean(x) = −(1/3, 1/3, 0).
  const std::vector<Vec3> half = {{0, 0, 0}, {0.5, 0, 0}, {0, 0.5, 0}};
  const Similarity R = Umeyama(x, half, false);
  EXPECT_NEAR((R.R - Mat3::Identity()).norm(), 0, 1e-12);
  EXPECT_EQ(R.s, 1);
  EXPECT_NEAR((R.t - Vec3(-1.0 / 6, -1.0 / 6, 0)).norm(), 0, 1e-12);
}

double Cost(const Similarity& S, const std::vector<Vec3>& x, const std::vector<Vec3>& y) {
  double c = 0;
  for (std::size_t i = 0; i < x.size(); ++i) c += (y[i] - (S.s * S.R * x[i] + S.t)).squaredNorm();
  return c;
}

TEST(Alignment, UmeyamaIsTheLeastSquaresOptimum) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0, 1);
  std::vector<Vec3> x, y;
  const SO3 R = SO3::Exp(Vec3(0.3, -1.2, 0.7));
  for (int i = 0; i < 40; ++i) {
    x.emplace_back(3 * n(rng), 3 * n(rng), n(rng));
    y.push_back(1.7 * (R * x.back()) + Vec3(1, -2, 0.5) + 0.1 * Vec3(n(rng), n(rng), n(rng)));
  }
  for (const bool scale : {false, true}) {
    const Similarity S = Umeyama(x, y, scale);
    EXPECT_NEAR(S.R.determinant(), 1, 1e-12);
    const double best = Cost(S, x, y);
    for (int trial = 0; trial < 500; ++trial) {
      Similarity P = S;
      const double h = trial < 250 ? 1e-3 : 1e-1;
      P.R = S.R * SO3::Exp(h * Vec3(n(rng), n(rng), n(rng))).matrix();
      P.t += h * Vec3(n(rng), n(rng), n(rng));
      if (scale) P.s *= 1 + h * n(rng);
      EXPECT_GE(Cost(P, x, y), best - 1e-12);
    }
  }
}

TEST(Alignment, AMirroredPatternStillGetsARotation) {
  const std::vector<Vec3> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<Vec3> y;
  for (const Vec3& p : x) y.emplace_back(p.x(), p.y(), -p.z());  // a reflection
  const Similarity S = Umeyama(x, y, false);
  EXPECT_NEAR(S.R.determinant(), 1, 1e-12);
  EXPECT_NEAR((S.R * S.R.transpose() - Mat3::Identity()).norm(), 0, 1e-12);
}

TEST(Alignment, DegenerateInputIsAnError) {
  const std::vector<Vec3> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}};
  EXPECT_NE(test::ErrorOf([&] { Umeyama(line, line, false); }).find("collinear"), std::string::npos);
  const std::vector<Vec3> two = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_NE(test::ErrorOf([&] { Umeyama(two, two, true); }).find("at least 3"), std::string::npos);
}

// Two robots' truth; the estimates are the truth moved by a rigid G (robot 1) and by another
// (robot 2), so scope robot undoes each exactly and scope team does not.
struct Fixture {
  PoseTable truth, est;
  SE3 G1 = SE3(SO3::Exp(Vec3(0, 0, 0.4)), Vec3(1, 2, 0));
  SE3 G2 = SE3(SO3::Exp(Vec3(0.1, 0, -0.2)), Vec3(-1, 0, 3));
  Fixture() {
    for (int k = 0; k < 20; ++k)
      for (const int r : {1, 2}) {
        const SE3 T(SO3::Exp(Vec3(0, 0, 0.1 * k * r)), Vec3(std::cos(0.3 * k) * r, std::sin(0.2 * k), 0.05 * k));
        truth[{r, k}] = T;
        est[{r, k}] = (r == 1 ? G1 : G2) * T;
      }
  }
};

double MaxError(const PoseTable& a, const PoseTable& b) {
  double m = 0;
  for (const auto& [id, T] : a) m = std::max(m, (T.translation() - b.at(id).translation()).norm() + SO3::Distance(T.rotation(), b.at(id).rotation()));
  return m;
}

TEST(Alignment, ScopesFirstAndFittedSteps) {
  const Fixture f;
  PoseTable aligned;
  AlignOptions o;
  o.method = Alignment::kSe3;
  o.scope = AlignScope::kRobot;
  const auto fits = Align(f.truth, f.est, o, &aligned);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].robot, 1);
  EXPECT_EQ(fits[0].poses, 20);
  EXPECT_LT(MaxError(aligned, f.truth), 1e-9);
  // The fitted transform is G1⁻¹.
  const SE3 inv = f.G1.Inverse();
  EXPECT_NEAR((fits[0].S.R - inv.rotation().matrix()).norm(), 0, 1e-9);
  EXPECT_NEAR((fits[0].S.t - inv.translation()).norm(), 0, 1e-9);
  o.scope = AlignScope::kTeam;
  EXPECT_EQ(Align(f.truth, f.est, o, &aligned).size(), 1u);
  EXPECT_GT(MaxError(aligned, f.truth), 0.1);
  // first: robot 1 at k = 0 lands on its truth exactly, and with it all of robot 1.
  o.method = Alignment::kFirst;
  o.scope = AlignScope::kRobot;
  Align(f.truth, f.est, o, &aligned);
  EXPECT_LT(MaxError(aligned, f.truth), 1e-9);
  // Fitted on k < 5 only: later estimates that are off do not move the transform.
  Fixture g;
  for (int k = 5; k < 20; ++k) g.est[{1, k}] = SE3(SO3(), Vec3(100, 0, 0)) * g.est[{1, k}];
  o.method = Alignment::kSe3;
  o.steps = 5;
  const auto fit5 = Align(g.truth, g.est, o, &aligned);
  EXPECT_EQ(fit5[0].poses, 5);
  EXPECT_NEAR((fit5[0].S.t - inv.translation()).norm(), 0, 1e-9);
  // none: the identity, the estimates unchanged.
  o.method = Alignment::kNone;
  Align(f.truth, f.est, o, &aligned);
  EXPECT_EQ(MaxError(aligned, f.est), 0);
}

TEST(Alignment, AteAndRpeMatchHandComputedValues) {
  PoseTable truth, est;
  // Robot 1 along x at 1 m per step; its estimate scaled by 1.1 about the origin: position errors
  // 0.1·k, and every pair Δ = 2 m apart (k, k + 2) is 0.2 m off in translation, 0 in rotation.
  for (int k = 0; k <= 10; ++k) {
    truth[{1, k}] = SE3(SO3(), Vec3(k, 0, 0));
    est[{1, k}] = SE3(SO3(), Vec3(1.1 * k, 0, 0));
  }
  const auto ate = Ate(ComputeErrors(truth, est));
  ASSERT_EQ(ate.size(), 2u);  // all, robot 1
  double sq = 0;
  for (int k = 0; k <= 10; ++k) sq += 0.01 * k * k;
  EXPECT_NEAR(ate[1].rmse, std::sqrt(sq / 11), 1e-12);
  EXPECT_NEAR(ate[1].mean, 0.5, 1e-12);
  EXPECT_NEAR(ate[1].max, 1.0, 1e-12);
  EXPECT_EQ(ate[0].n, 11);
  const auto rpe = Rpe(truth, est, {2, 20});
  ASSERT_EQ(rpe.size(), 1u);  // no pair is 20 m apart
  EXPECT_EQ(rpe[0].n, 9);
  EXPECT_NEAR(rpe[0].trans_rmse, 0.2, 1e-12);
  EXPECT_NEAR(rpe[0].trans_mean, 0.2, 1e-12);
  EXPECT_EQ(rpe[0].rot_rmse, 0);
  // A rotation error of 0.1 rad appearing between k = 4 and 6 shows in the pairs that span it.
  for (int k = 5; k <= 10; ++k) est[{1, k}] = SE3(SO3::Exp(Vec3(0, 0, 0.1)), Vec3(1.1 * k, 0, 0));
  const auto rot = Rpe(truth, est, {2});
  EXPECT_NEAR(rot[0].rot_mean, 0.1 * 2 / 9, 1e-12);  // pairs (3, 5) and (4, 6)
  // sim3 undoes the scale: ATE 0.
  PoseTable aligned;
  AlignOptions o;
  o.method = Alignment::kSim3;
  est.clear();
  for (int k = 0; k <= 10; ++k) est[{1, k}] = SE3(SO3(), Vec3(1.1 * k, 0.01 * k * k, 0));
  for (int k = 0; k <= 10; ++k) truth[{1, k}] = SE3(SO3(), Vec3(k, 0.01 / 1.1 * k * k, 0));
  const auto fit = Align(truth, est, o, &aligned);
  EXPECT_NEAR(fit[0].S.s, 1 / 1.1, 1e-9);
  EXPECT_LT(Ate(ComputeErrors(truth, aligned))[0].rmse, 1e-9);
}

}  // namespace
}  // namespace mrloc
