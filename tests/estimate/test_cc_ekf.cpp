// The decentralized EKF with pairwise cross-covariance factors (estimate/estimators/cc_ekf.h):
// with 2 robots it is the centralized ekf, step for step; with 5, by Monte Carlo, its third-robot
// approximation is overconfident where the ekf is not, though far less than naive fusion;
// messages go only between the two robots of a measuring pair, with the stated numbers; the joint
// filter's ξ covariance round trip it relies on.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <limits>
#include <set>

#include "common/outlier_sets.h"
#include "common/pair_messages.h"
#include "common/random_poses.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/chi_square.h"
#include "estimate/common/error.h"
#include "estimate/estimators/cc_ekf.h"
#include "estimate/estimators/ci_ekf.h"
#include "estimate/estimators/ekf.h"
#include "estimate/graph/noise.h"

namespace mrloc {
namespace {

using test::RandPose;
using test::RandSpd;

TEST(JointPoseFilter, XiCovarianceRoundTripsWithItsCrossBlocks) {
  const SE3 T1 = RandPose(), T2 = RandPose();
  JointPoseFilter f;
  f.Reset({{{1, T1}, {2, T2}}, {{1, Mat6::Identity()}, {2, Mat6::Identity()}}}, 1);
  const Eigen::MatrixXd S = RandSpd(12);
  f.SetXiCovariance(S);
  EXPECT_LT((f.XiCovariance() - S).norm(), 1e-12 * S.norm());
  EXPECT_LT((f.XiCovarianceOf(2, f.P()) - S.bottomRightCorner<6, 6>()).norm(), 1e-12 * S.norm());
  // The error state is e = diag(R, I) ξ per robot (joint_filter.h).
  const Mat6 A1 = RotationBlockDiag(T1.rotation().matrix()), A2 = RotationBlockDiag(T2.rotation().matrix());
  EXPECT_LT((f.P().topRightCorner<6, 6>() - A1 * S.topRightCorner<6, 6>() * A2.transpose()).norm(), 1e-12 * S.norm());
}

// A cross block that makes the joint prior indefinite is scaled down to the largest canonical
// correlation allowed, along its ray; an admissible one is kept as it is.
TEST(CcEkf, CrossCovarianceIsScaledIntoAnAdmissibleJointPrior) {
  const Mat6 P_a = RandSpd(6), P_b = RandSpd(6);
  auto min_eig = [&](const Mat6& C) {
    Eigen::Matrix<double, 12, 12> J;
    J << P_a, C, C.transpose(), P_b;
    return Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 12, 12>>(J).eigenvalues().minCoeff();
  };
  const Mat6 big = 10 * Mat6(RandSpd(6));
  ASSERT_LT(min_eig(big), 0);
  const Mat6 fixed = AdmissibleCrossCovariance(P_a, P_b, big);
  EXPECT_GT(min_eig(fixed), 0);
  EXPECT_LT(min_eig(fixed / kMaxCrossCorrelation * 1.002), 0);  // not scaled further than needed
  EXPECT_LT((fixed.normalized() - big.normalized()).norm(), 1e-12);
  const Mat6 small = 1e-3 * Mat6(RandSpd(6));
  ASSERT_GT(min_eig(small), 0);
  EXPECT_EQ(AdmissibleCrossCovariance(P_a, P_b, small), small);
}

// Two robots: no third robot to approximate, so every pose and covariance is the ekf's.
TEST(CcEkf, WithTwoRobotsItIsTheCentralizedEkf) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kBearing, MeasurementType::kDistance}) {
    SimOptions so;
    so.robots = 2;
    so.steps = 40;
    so.range = 100;
    so.drop_fraction = 0.3;
    so.type = type;
    const MeasurementSet s = Simulate(so, 5);
    ASSERT_GT(s.inter_robot.size(), 20u);
    CcEkf cc;
    Ekf ekf;
    const RunResult a = RunEstimator(cc, s), b = RunEstimator(ekf, s);
    ASSERT_EQ(a.estimates.size(), b.estimates.size());
    for (const auto& [id, T] : b.estimates) {
      EXPECT_LT((a.estimates.at(id).Inverse() * T).Log().norm(), 1e-9) << NameOf(type) << " k " << id.k;
      const Mat6& P = b.covariances.at(id);
      EXPECT_LT((a.covariances.at(id) - P).norm(), 1e-8 * P.norm()) << NameOf(type) << " k " << id.k;
    }
  }
}

// With the χ² gate on, 2 robots and 20 % planted outliers: the same rows rejected as the ekf's
// gate, which catches the planted rows, and the same estimates.
TEST(CcEkf, WithTwoRobotsItsGateIsTheEkfs) {
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kPosition}) {
    SimOptions so = test::Contaminated(0.2, type);
    so.robots = 2;
    so.steps = 40;
    so.range = 100;
    const MeasurementSet s = Simulate(so, 7);
    ASSERT_GT(s.outliers->size(), 3u);
    CcEkfOptions co;
    co.chi2_gate = 0.999;
    EkfOptions eo;
    eo.chi2_gate = 0.999;
    CcEkf cc(co);
    Ekf ekf(eo);
    const RunResult a = RunEstimator(cc, s), b = RunEstimator(ekf, s);
    const std::set<long> rejected = test::RejectedLines(a);
    EXPECT_EQ(rejected, test::RejectedLines(b)) << NameOf(type);
    for (long line : test::OutlierLines(s)) EXPECT_TRUE(rejected.count(line)) << NameOf(type) << " line " << line;
    for (const auto& [id, T] : b.estimates)
      EXPECT_LT((a.estimates.at(id).Inverse() * T).Log().norm(), 1e-9) << NameOf(type) << " k " << id.k;
  }
}

// Five robots measuring positions, 60 trials, the average NEES of each robot's final pose against
// the two-sided 99.9 % χ² band for 6·trials degrees of freedom (wide enough for 5 robots on any
// compiler's rounding). The centralized ekf lies inside it for every robot. cc-ekf's third-robot
// approximation is not a bound: it lies above the band for some robot, and still far below naive
// fusion (ci-ekf's exchanged estimates taken as independent). docs/estimators.md, "cc-ekf".
TEST(CcEkf, ThirdRobotApproximationIsOverconfidentWhereTheEkfIsNot) {
  SimOptions so;
  so.robots = 5;
  so.steps = 60;
  so.type = MeasurementType::kPosition;
  so.odom_rot_sigma = 0.003;
  so.odom_trans_sigma = 0.003;
  const int trials = 60;
  CiEkfOptions no;
  no.fusion = CiFusion::kNaive;
  std::map<int, double> cc_nees, naive_nees, ekf_nees;  // robot → summed NEES at k = K
  for (int t = 0; t < trials; ++t) {
    const MeasurementSet s = Simulate(so, 100 + static_cast<std::uint64_t>(t));
    const PoseTable truth = SimTrajectory(so, 100 + static_cast<std::uint64_t>(t));
    CcEkf cc;
    CiEkf naive(no);
    Ekf ekf;
    using Run = std::pair<Estimator*, std::map<int, double>*>;
    for (auto [f, sum] : {Run{&cc, &cc_nees}, Run{&naive, &naive_nees}, Run{&ekf, &ekf_nees}}) {
      const RunResult r = RunEstimator(*f, s);
      for (int robot = 1; robot <= so.robots; ++robot) {
        const PoseId id{robot, so.steps};
        const Vec6 err = (r.estimates.at(id).Inverse() * truth.at(id)).Log();  // T = T̂·Exp(ξ)
        (*sum)[robot] += err.dot(r.covariances.at(id).ldlt().solve(err));
      }
    }
  }
  const double lo = ChiSquareQuantile(0.0005, 6.0 * trials) / trials;
  const double hi = ChiSquareQuantile(0.9995, 6.0 * trials) / trials;
  double cc_max = 0, naive_min = std::numeric_limits<double>::infinity();
  for (int robot = 1; robot <= so.robots; ++robot) {
    const double ekf = ekf_nees[robot] / trials;
    EXPECT_GT(ekf, lo) << "robot " << robot;
    EXPECT_LT(ekf, hi) << "robot " << robot;
    cc_max = std::max(cc_max, cc_nees[robot] / trials);
    naive_min = std::min(naive_min, naive_nees[robot] / trials);
    std::printf("robot %d: ekf %.2f, cc-ekf %.2f, naive %.2f (band %.2f-%.2f)\n", robot, ekf,
                cc_nees[robot] / trials, naive_nees[robot] / trials, lo, hi);
  }
  EXPECT_GT(cc_max, hi);
  EXPECT_LT(2 * cc_max, naive_min);
}

// Two messages per measuring pair and step (request and reply), each with 63 numbers for the
// pose, covariance and cross factor; the request adds the lower robot's rows about the other.
TEST(CcEkf, MessagesGoOnlyBetweenMeasuringPairsWithTheStatedNumbers) {
  SimOptions so;
  so.robots = 4;
  so.steps = 20;
  so.type = MeasurementType::kBearing;
  const MeasurementSet s = Simulate(so, 3);
  CcEkf f;
  const RunResult r = RunEstimator(f, s);
  // The request carries the lower robot's rows about the other; b's rows stay with b.
  EXPECT_GT(test::ExpectTwoMessagesPerPair(s, r, 63, [](const InterRobotRow& row) { return row.observer < row.target; }),
            10);
}

TEST(CcEkf, OptionsAndCovariancesAreChecked) {
  CcEkfOptions o;
  o.known_prior_sigma = 0;
  EXPECT_THROW(o.Validate(), UsageError);
  o = {};
  o.chi2_gate = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  const MeasurementSet s = test::SetWithoutCovariances();
  CcEkf f;
  EXPECT_THROW(RunEstimator(f, s), InputError);
}

}  // namespace
}  // namespace mrloc
