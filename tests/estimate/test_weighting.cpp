// Covariance weighting (graph.h CostOptions) and the angle bearing residual: gradients and
// Jacobians of whitened edges against finite differences, the whitened cost against rᵀΣ⁻¹r,
// dead-reckoning covariance propagation against finite differences, exact recovery of noise-free
// sets with arbitrary covariances, the inverse-variance mean in closed form, and drpgo's counts.
#include <gtest/gtest.h>

#include <random>

#include "common/random_poses.h"

#include "datasets/sim/simulator.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

using test::RandMeasurement;
using test::RandPose;
using test::RandSpd;
using test::RandVec;
using test::Rng;

// The CostEdge BuildCost makes of a measurement with covariance S under covariance weighting.
CostEdge Weighted(int u, int v, const Measurement& z, const Covariance& S) {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({1, 0});
  g.AddNode({2, 0});
  g.AddEdge({{1, 0}, {2, 0}, z, EdgeKind::kInterRobot, 0, Vec3::Zero(), S});
  CostOptions o;
  o.weighting = Weighting::kCovariance;
  CostEdge e = BuildCost(g, o).cost.edges()[0];
  e.u = u;
  e.v = v;
  return e;
}

class WeightedEdge : public ::testing::TestWithParam<MeasurementType> {};

TEST_P(WeightedEdge, GradientAndJacobiansMatchFiniteDifferences) {
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<SE3> x{RandPose(), RandPose()};
    const MeasurementType t = GetParam();
    const PoseGraphCost cost(2, {Weighted(0, 1, RandMeasurement(t), RandSpd(TangentDim(t))),
                                 Weighted(kGroundedIndex, 1, RandMeasurement(t), RandSpd(TangentDim(t))),
                                 Weighted(1, 0, RandMeasurement(t), RandSpd(TangentDim(t)))});
    std::vector<Vec6> grad;
    const double f = cost.CostAndGradient(x, &grad);
    EXPECT_NEAR(f, cost.Cost(x), 1e-10 * std::max(1.0, f));
    const double h = 1e-5;
    for (int u = 0; u < 2; ++u) {
      Vec6 numeric;
      for (int j = 0; j < 6; ++j) {
        auto f_at = [&](double s) {
          std::vector<SE3> y = x;
          y[u] = Retract(x[u], s * Vec6::Unit(j));
          return cost.Cost(y);
        };
        numeric[j] = (-f_at(2 * h) + 8 * f_at(h) - 8 * f_at(-h) + f_at(-2 * h)) / (12 * h);
      }
      EXPECT_LT((numeric - grad[u]).norm(), 1e-6 * std::max(1.0, grad[u].norm())) << ToString(t) << " node " << u;
    }
    // Residual Jacobians of one edge.
    const CostEdge& e = cost.edges()[0];
    EdgeResidual r0, p, m;
    EvaluateEdge(e, x[0], x[1], true, &r0);
    for (int j = 0; j < 6; ++j) {
      EvaluateEdge(e, Retract(x[0], 1e-6 * Vec6::Unit(j)), x[1], false, &p);
      EvaluateEdge(e, Retract(x[0], -1e-6 * Vec6::Unit(j)), x[1], false, &m);
      EXPECT_LT(((p.r - m.r) / 2e-6 - r0.J_u.col(j)).head(r0.dim).norm(), 1e-5 * std::max(1.0, r0.J_u.col(j).norm()));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Types, WeightedEdge, ::testing::ValuesIn(kAllMeasurementTypes),
                         [](const auto& p) { return std::string(ToString(p.param)); });

TEST(Weighting, WhitenedCostIsTheMahalanobisDistanceOfTheMeasurementError) {
  // At the truth, a measurement z = h(x)·Exp(ξ) (pose) or h(x) + δ (position) has cost ½ξᵀΣ⁻¹ξ
  // to first order: checked with a small ξ against the closed form.
  const SE3 Tu = RandPose(), Tv = RandPose();
  const SE3 T_uv = Tu.Inverse() * Tv;
  const Eigen::MatrixXd S = RandSpd(6);
  Vec6 xi;
  xi << 1e-4, -2e-4, 3e-4, 2e-4, 1e-4, -1e-4;
  const CostEdge e = Weighted(0, 1, PoseMeasurement{T_uv * SE3::Exp(xi)}, S);
  const double expected = 0.5 * xi.dot(S.inverse() * xi);
  EXPECT_NEAR(PoseGraphCost(2, {e}).Cost(std::vector<SE3>{Tu, Tv}) / expected, 1.0, 1e-3);
  const Eigen::MatrixXd P = RandSpd(3);
  const Vec3 d(1e-4, 3e-4, -2e-4);
  const CostEdge p = Weighted(0, 1, PositionMeasurement{T_uv.translation() + d}, P);
  EXPECT_NEAR(PoseGraphCost(2, {p}).Cost(std::vector<SE3>{Tu, Tv}), 0.5 * d.dot(P.inverse() * d), 1e-15);
}

TEST(Weighting, AngleBearingResidualDoesNotGrowWithDistance) {
  const SE3 Tu = RandPose();
  const Vec3 dir = RandVec().normalized();
  const Measurement z = BearingMeasurement{(dir + Vec3(0.05, -0.02, 0.01)).normalized()};
  auto residual = [&](double range, BearingResidual b) {
    CostEdge e{0, 1, z};
    e.bearing = b;
    EdgeResidual r;
    EvaluateEdge(e, Tu, SE3(SO3(), Tu.translation() + Tu.rotation() * (range * dir)), false, &r);
    return r.r.head(r.dim).norm();
  };
  EXPECT_NEAR(residual(1, BearingResidual::kAngle), residual(100, BearingResidual::kAngle), 1e-12);
  EXPECT_NEAR(residual(100, BearingResidual::kPaper), 100 * residual(1, BearingResidual::kPaper), 1e-9);
}

// Its length is the angle θ from τ̂ to the predicted direction: at small angles the tangent-plane
// error B(τ̂)ᵀu of noise.h, and largest at the antipode, where B(τ̂)ᵀu is zero again (a second
// minimum that once let drpgo-cov's solves settle on a flipped bearing). The Jacobians match
// finite differences at 1e-7 rad (the series branch) and at 170°.
TEST(Weighting, AngleBearingResidualIsTheAngle) {
  const SE3 Tu = RandPose();
  const Vec3 tau = RandVec().normalized();
  const Vec3 n = tau.cross(RandVec()).normalized();
  for (double theta : {1e-7, 0.1, 1.0, 2.0, 3.0, 3.1}) {
    const Vec3 dir = Eigen::AngleAxisd(theta, n) * tau;
    CostEdge e{0, 1, BearingMeasurement{tau}};
    e.bearing = BearingResidual::kAngle;
    const SE3 Tv(SO3(), Tu.translation() + Tu.rotation() * (2.5 * dir));
    EdgeResidual r, p, m;
    EvaluateEdge(e, Tu, Tv, true, &r);
    EXPECT_NEAR(r.r.head(r.dim).norm(), theta, 1e-12) << theta;
    for (int j = 0; j < 6; ++j) {
      EvaluateEdge(e, Tu, Retract(Tv, 1e-6 * Vec6::Unit(j)), false, &p);
      EvaluateEdge(e, Tu, Retract(Tv, -1e-6 * Vec6::Unit(j)), false, &m);
      EXPECT_LT(((p.r - m.r) / 2e-6 - r.J_v.col(j)).head(r.dim).norm(), 1e-6) << theta << " column " << j;
    }
  }
}

TEST(Weighting, ComposeCovarianceIsJPJtByFiniteDifferences) {
  const SE3 Ta = RandPose(), Tab = RandPose();
  const Mat6 Pa = RandSpd(6), Pab = RandSpd(6);
  // ξ of (Ta Exp(ξa))(Tab Exp(ξb)) relative to Ta Tab, as a function of [ξa; ξb].
  Eigen::Matrix<double, 6, 12> J;
  const double h = 1e-6;
  for (int j = 0; j < 12; ++j) {
    auto xi = [&](double s) {
      Vec6 a = Vec6::Zero(), b = Vec6::Zero();
      (j < 6 ? a : b)[j % 6] = s;
      return Vec6(((Ta * Tab).Inverse() * (Ta * SE3::Exp(a) * Tab * SE3::Exp(b))).Log());
    };
    J.col(j) = (xi(h) - xi(-h)) / (2 * h);
  }
  Eigen::Matrix<double, 12, 12> P = Eigen::Matrix<double, 12, 12>::Zero();
  P.topLeftCorner<6, 6>() = Pa;
  P.bottomRightCorner<6, 6>() = Pab;
  const Mat6 expected = J * P * J.transpose();
  EXPECT_LT((ComposeCovariance(Pa, Tab, Pab) - expected).norm(), 1e-7 * expected.norm());
}

// A noise-free set of `type` whose rows carry arbitrary covariances: every residual is zero at
// the truth, so both weighted estimators recover it exactly, whatever the weights.
TEST(Weighting, NoiseFreeSetsWithAnyCovariancesAreRecoveredExactly) {
  for (MeasurementType type : kAllMeasurementTypes) {
    SimOptions o;
    o.robots = 4;
    o.steps = 25;
    o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
    MeasurementSet set = Simulate(o, 3);
    for (auto& r : set.inter_time) r.cov = RandSpd(6);
    for (auto& r : set.inter_robot) r.cov = RandSpd(6);
    if (type != MeasurementType::kPose) set = ProjectMeasurementSet(set, type);
    RpgoOptions ro;
    ro.weighting = Weighting::kCovariance;
    DrpgoOptions dop;
    dop.weighting = Weighting::kCovariance;
    Rpgo rpgo(ro);
    Drpgo drpgo(dop);
    for (Estimator* e : std::initializer_list<Estimator*>{&rpgo, &drpgo}) {
      const PoseTable est = RunEstimator(*e, set).estimates;
      for (const auto& [id, T] : *set.truth) EXPECT_TRUE(est.at(id).IsApprox(T, 1e-8)) << e->Name() << " " << ToString(type);
    }
  }
}

TEST(Weighting, TwoPositionsOfOneRobotGiveTheInverseVarianceMean) {
  // Robot 1 known (Assumption 1: known_prior_sigma), robot 2's prior nearly free (σ = 1e3), two
  // sensors measuring its position with σ_a = 0.1, σ_b = 0.3 m: t2 = Σ(z/σ²)/Σ(1/σ²).
  MeasurementSet s;
  s.initial[1] = SE3();
  s.initial[2] = SE3(SO3(), Vec3(1, 0, 0));
  s.initial_cov[2] = Mat6::Identity() * 1e6;
  const Vec3 za(1.2, 0.1, 0), zb(1.0, -0.2, 0.3);
  for (const auto& [z, var] : {std::pair{za, 0.01}, std::pair{zb, 0.09}}) {
    InterRobotRow r;
    r.observer = 1;
    r.target = 2;
    r.z = PositionMeasurement{z};
    r.cov = Covariance::Identity(3, 3) * var;
    s.inter_robot.push_back(r);
  }
  const Vec3 mean = (za / 0.01 + zb / 0.09) / (1 / 0.01 + 1 / 0.09);
  RpgoOptions ro;
  ro.weighting = Weighting::kCovariance;
  ro.epsilon = 1e-10;
  Rpgo rpgo(ro);
  const RunResult res = RunEstimator(rpgo, s);
  const PoseTable& est = res.estimates;
  EXPECT_LT((est.at({2, 0}).translation() - mean).norm(), 1e-6);
  // Its covariance (H⁻¹ at the solution): 1/(1/σ_a² + 1/σ_b² + 1e-6) per axis, R = I.
  const Mat6& P = res.covariances.at({2, 0});
  const double var = 1 / (1 / 0.01 + 1 / 0.09 + 1e-6);
  EXPECT_LT((P.topLeftCorner<3, 3>() - Mat3::Identity() * var).norm(), 1e-6 * var);
  EXPECT_LT(res.covariances.at({1, 0}).diagonal().maxCoeff(), 1.01e-12);  // known: σ = 1e-6
  EXPECT_LT(est.at({1, 0}).translation().norm(), 1e-9);
  // Unweighted, the paper's cost: a plain compromise that ignores the sensors' accuracy.
  Rpgo unit;
  EXPECT_GT((RunEstimator(unit, s).estimates.at({2, 0}).translation() - mean).norm(), 1e-2);
}

TEST(Weighting, MissingCovarianceIsAnInputErrorAndDrpgoCountsTheNumbers) {
  SimOptions o;
  o.robots = 3;
  o.steps = 4;
  MeasurementSet set = Simulate(o, 5);
  DrpgoOptions dop;
  dop.weighting = Weighting::kCovariance;
  Drpgo weighted(dop), unit;
  const RunResult w = RunEstimator(weighted, set), u = RunEstimator(unit, set);
  long wn = 0, un = 0, msgs = 0;
  for (std::size_t k = 0; k < w.steps.size(); ++k)
    for (const auto& [robot, c] : w.steps[k].sent) {
      wn += c.numbers;
      msgs += c.messages;
      un += u.steps[k].sent.at(robot).numbers;
    }
  // Each message adds the prior's 21 numbers, each pose measurement its 21.
  long pose_rows = static_cast<long>(set.inter_robot.size());
  EXPECT_EQ(wn - un, 21 * msgs + 21 * pose_rows);
  set.inter_robot[0].cov = Covariance();
  Drpgo again(dop);
  EXPECT_THROW(RunEstimator(again, set), InputError);
  RpgoOptions ro;
  ro.weighting = Weighting::kCovariance;
  Rpgo rpgo(ro);
  EXPECT_THROW(RunEstimator(rpgo, set), InputError);
}

}  // namespace
}  // namespace mrloc
