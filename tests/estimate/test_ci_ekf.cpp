// The decentralized EKF with covariance intersection (estimate/estimators/ci_ekf.h): naive fusion
// equals the exact joint update for independent priors; the CI posterior is consistent, by Monte
// Carlo, when the two priors are correlated in a way nobody records, and naive fusion is not; the
// ω search finds the grid's minimum and never does worse than the prior; messages go only between
// the two robots of a measurement, with the stated numbers.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <Eigen/Eigenvalues>
#include <random>
#include <set>

#include "common/pair_messages.h"
#include "common/random_poses.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/ci_ekf.h"
#include "estimate/estimators/iekf.h"
#include "estimate/graph/noise.h"

namespace mrloc {
namespace {

using test::RandPose;
using test::RandSpd;

// A pose row from robot 1 to robot 2 with covariance Sz, measured from the true poses.
InterRobotRow PoseRow(const SE3& T1, const SE3& T2, const Mat6& Sz) {
  return {0, 1, 2, PoseMeasurement{T1.Inverse() * T2}, 0, Covariance(Sz)};
}

std::vector<FilterRow> RowsOf(const InterRobotRow& r) {
  return {MakeFilterRow(r.observer, r.target, r.z, false, 0, Vec3::Zero(), r.cov)};
}

// Independent priors (no common past): the naive joint update is the exact one, the iekf's.
TEST(CiEkf, NaiveFusionIsTheExactUpdateForIndependentPriors) {
  for (int trial = 0; trial < 5; ++trial) {
    const SE3 T1 = RandPose(), T2 = RandPose();
    const Mat6 S1 = RandSpd(6), S2 = RandSpd(6), Sz = RandSpd(6);
    const InterRobotRow row = PoseRow(T1 * SE3::Exp(0.05 * Vec6::Random()), T2, Sz);
    Iekf exact;
    exact.Reset({{{1, T1}, {2, T2}}, {{1, S1}, {2, S2}}});
    StepInput in;
    const std::vector<InterRobotRow> rows{row};
    in.rows.inter_robot = rows;
    const StepOutput e = exact.Step(in);
    CiEkfOptions o;
    o.fusion = CiFusion::kNaive;
    for (int u : {1, 2}) {
      const int v = 3 - u;
      const PoseBelief b = CiPairUpdate(u, {u == 1 ? T1 : T2, u == 1 ? S1 : S2}, v, {v == 1 ? T1 : T2, v == 1 ? S1 : S2},
                                        RowsOf(row), o);
      EXPECT_LT((b.T.Inverse() * e.T_0i.at(u)).Log().norm(), 1e-12) << "robot " << u;
      EXPECT_LT((b.P - e.cov.at(u)).norm(), 1e-12 * e.cov.at(u).norm()) << "robot " << u;
    }
  }
}

// Two robots whose errors are strongly correlated (a common past nobody records): ε_2 = ε_1 + a
// small independent part. A pose row between them then says little, and naive fusion, which takes
// the priors as independent, is overconfident. The CI posterior is not: over 3,000 draws of the
// truth its average NEES (6 dof) stays below the χ² band's upper end, naive fusion's well above.
TEST(CiEkf, CovarianceIntersectionStaysConsistentWhereNaiveFusionDoesNot) {
  std::mt19937_64 rng(11);
  auto draw = [&](const Mat6& S) { return test::DrawGaussian(rng, S); };
  const SE3 T1 = RandPose(), T2 = T1 * SE3(SO3::Exp(Vec3(0, 0, 0.3)), Vec3(2, 0.5, 0));
  const Mat6 common = Mat6::Identity() * 1e-4;  // 1 cm and 10 mrad
  const Mat6 own = Mat6::Identity() * 1e-6, Sz = Mat6::Identity() * 1e-6;
  const Mat6 P1 = common, P2 = common + own;  // what each robot reports
  CiEkfOptions ci, naive;
  naive.fusion = CiFusion::kNaive;
  const int draws = 3000;
  double nees_ci = 0, nees_naive = 0;
  for (int t = 0; t < draws; ++t) {
    const Vec6 e1 = draw(common), e2 = e1 + draw(own);  // ε in T̂ = T·Exp(−ε)
    const SE3 E1 = T1 * SE3::Exp(-e1), E2 = T2 * SE3::Exp(-e2);  // the estimates
    const InterRobotRow row{0, 1, 2, PoseMeasurement{T1.Inverse() * T2 * SE3::Exp(draw(Sz))}, 0, Covariance(Sz)};
    for (auto [o, sum] : {std::pair{&ci, &nees_ci}, std::pair{&naive, &nees_naive}}) {
      const PoseBelief b = CiPairUpdate(1, {E1, P1}, 2, {E2, P2}, RowsOf(row), *o);
      const Vec6 err = (b.T.Inverse() * T1).Log();  // T = T̂·Exp(ξ)
      *sum += err.dot(b.P.ldlt().solve(err));
    }
  }
  nees_ci /= draws;
  nees_naive /= draws;
  const double hi = 6 + 3 * std::sqrt(12.0 / draws);  // mean of χ²_6 over the draws, +3σ
  EXPECT_LT(nees_ci, hi) << nees_ci;
  EXPECT_GT(nees_naive, 1.5 * hi) << nees_naive;  // 9.83 here, CI 5.16
}

// Two robots whose errors have some cross-covariance C that nobody records: for every admissible
// C (canonical correlations up to 0.95, and C = 0), the CI posterior at the chosen ω and at fixed
// ω dominates the exact posterior from the joint prior [P_1 C; Cᵀ P_2] in the Loewner order;
// naive fusion does not. The row is noise-free at the estimates, so every update injects nothing
// and all share one linearization.
TEST(CiEkf, FusedCovarianceDominatesTheExactOneForEveryCrossCovariance) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01;
  CiEkfOptions no;
  no.fusion = CiFusion::kNaive;
  int naive_below = 0;  // cases where naive fusion is below the exact posterior: the check can fail
  for (int trial = 0; trial < 10; ++trial) {
    const SE3 T1 = RandPose(), T2 = RandPose();
    const Mat6 P1 = RandSpd(6), P2 = RandSpd(6), Sz = 0.1 * Mat6(RandSpd(6));
    const std::vector<FilterRow> rows = RowsOf(PoseRow(T1, T2, Sz));
    std::vector<PoseBelief> ci = {CiPairUpdate(1, {T1, P1}, 2, {T2, P2}, rows, {})};
    for (double w : {0.2, 0.5, 0.8}) ci.push_back(CiPairUpdateAt(1, {T1, P1}, 2, {T2, P2}, rows, w));
    const Mat6 L1 = Eigen::LLT<Mat6>(P1).matrixL(), L2 = Eigen::LLT<Mat6>(P2).matrixL();
    for (int c = 0; c < 6; ++c) {
      Mat6 W = Mat6::Zero();
      if (c > 0) {
        for (int i = 0; i < 36; ++i) W(i) = n01(rng);
        W *= 0.95 / Eigen::JacobiSVD<Mat6>(W).singularValues()(0);
      }
      JointPoseFilter f;
      f.Reset({{{1, T1}, {2, T2}}, {{1, P1}, {2, P2}}}, 1);
      Eigen::MatrixXd S = f.XiCovariance();
      S.topRightCorner<6, 6>() = L1 * W * L2.transpose();
      S.bottomLeftCorner<6, 6>() = S.topRightCorner<6, 6>().transpose();
      f.SetXiCovariance(S);
      f.Update(rows);
      const Mat6 exact = f.XiCovariance().topLeftCorner<6, 6>();
      const Mat6 naive = CiPairUpdate(1, {T1, P1}, 2, {T2, P2}, rows, no).P;
      naive_below += Eigen::SelfAdjointEigenSolver<Mat6>(naive - exact).eigenvalues().minCoeff() < -1e-6 * exact.norm();
      for (const PoseBelief& b : ci) {
        const double gap = Eigen::SelfAdjointEigenSolver<Mat6>(b.P - exact).eigenvalues().minCoeff();
        EXPECT_GT(gap, -1e-10 * exact.norm()) << "trial " << trial << " C " << c;
      }
    }
  }
  EXPECT_GT(naive_below, 10);
}

// The golden-section ω is the minimum of the objective over a fine grid (to the grid's spacing),
// and the posterior is never worse than the prior; with a worthless neighbour the prior is kept.
TEST(CiEkf, OmegaSearchFindsTheMinimumAndNeverLosesToThePrior) {
  for (CiObjective objective : {CiObjective::kTrace, CiObjective::kDeterminant}) {
    CiEkfOptions o;
    o.omega_objective = objective;
    auto f = [&](const Mat6& P) { return objective == CiObjective::kTrace ? P.trace() : std::log(P.determinant()); };
    for (int trial = 0; trial < 5; ++trial) {
      const SE3 T1 = RandPose(), T2 = RandPose();
      const PoseBelief b1{T1, RandSpd(6)}, b2{T2, RandSpd(6)};
      const std::vector<FilterRow> rows = RowsOf(PoseRow(T1, T2, RandSpd(6)));
      double omega = 0;
      const PoseBelief best = CiPairUpdate(1, b1, 2, b2, rows, o, &omega);
      double grid = f(b1.P);
      for (double w = 0.001; w < 1; w += 0.001) grid = std::min(grid, f(CiPairUpdateAt(1, b1, 2, b2, rows, w).P));
      EXPECT_LE(f(best.P), grid + 1e-6 * std::abs(grid)) << NameOf(objective) << " ω " << omega;
      EXPECT_LE(f(best.P), f(b1.P)) << NameOf(objective);
    }
    // A neighbour known a million times worse than the robot itself adds nothing.
    const SE3 T1 = RandPose(), T2 = RandPose();
    double omega = 0;
    CiPairUpdate(1, {T1, Mat6::Identity() * 1e-6}, 2, {T2, Mat6::Identity() * 1e6}, RowsOf(PoseRow(T1, T2, Mat6::Identity())),
                 o, &omega);
    EXPECT_GT(omega, 0.99) << NameOf(objective);
  }
}

// Only the two robots of a measurement talk: one message each way per pair and step, each with 27
// numbers for the belief and, per row, its numbers and its covariance's triangle.
TEST(CiEkf, MessagesGoOnlyBetweenMeasuringPairsWithTheStatedNumbers) {
  SimOptions so;
  so.robots = 4;
  so.steps = 20;
  so.type = MeasurementType::kPosition;
  const MeasurementSet s = Simulate(so, 3);
  CiEkf f;
  const RunResult r = RunEstimator(f, s);
  EXPECT_GT(test::ExpectTwoMessagesPerPair(s, r, 27, [](const InterRobotRow&) { return true; }), 10);
}

TEST(CiEkf, OptionsAndCovariancesAreChecked) {
  CiEkfOptions o;
  o.omega_tolerance = 0.6;
  EXPECT_THROW(o.Validate(), UsageError);
  const MeasurementSet s = test::SetWithoutCovariances();
  CiEkf f;
  EXPECT_THROW(RunEstimator(f, s), InputError);
}

}  // namespace
}  // namespace mrloc
