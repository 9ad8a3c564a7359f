// The Cramér–Rao lower bound (evaluate/crlb.h): a chain with a closed-form bound, a two-robot
// case against an information matrix assembled independently here from finite differences, and
// a simulated study where weighted rpgo's std meets the bound and its NEES the χ² bounds.
#include <gtest/gtest.h>

#include <random>

#include "datasets/sim/simulator.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/linearization.h"
#include "evaluate/consistency.h"
#include "evaluate/crlb.h"
#include "evaluate/errors.h"

namespace mrloc {
namespace {

Mat6 Diag(double t, double r) {
  Mat6 c = Mat6::Zero();
  c.diagonal() << t, t, t, r, r, r;
  return c;
}

TEST(Crlb, ChainOfOdometryGrowsAsTheSumOfItsVariances) {
  // One robot moving 1 m along x per step, odometry variance q per translation axis and a tiny
  // rotation variance (so that no lever arm couples them): Var t(k) = σ0² + k·q per axis.
  MeasurementSet s;
  s.initial[1] = SE3();
  s.initial_cov[1] = Diag(1e-4, 1e-14);
  PoseTable truth{{{1, 0}, SE3()}};
  const double q = 0.01;
  for (int k = 1; k <= 10; ++k) {
    const SE3 U(SO3(), Vec3(1, 0, 0));
    s.inter_time.push_back({k, 1, U, 0, Covariance(Diag(q, 1e-14))});
    truth[{1, k}] = truth[{1, k - 1}] * U;
  }
  s.truth = truth;
  const auto rows = Crlb(s, {});
  ASSERT_EQ(rows.size(), 11u);
  for (const CrlbRow& r : rows) EXPECT_NEAR(r.position, std::sqrt(3 * (1e-4 + r.id.k * q)), 1e-6) << r.id.k;
  // Smoothed, with one more absolute fix at the end (a landmark... here a known prior): the same
  // chain without later information is the same bound.
  CrlbOptions sm;
  sm.smoothed = true;
  const auto srows = Crlb(s, sm);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_NEAR(srows[i].position, rows[i].position, 1e-9);
}

// Every whitened residual of G(K) as one vector, for an independent Fisher information.
Eigen::VectorXd Residuals(const PoseGraphCost& cost, const std::vector<SE3>& x) {
  std::vector<double> r;
  for (const CostEdge& e : cost.edges()) {
    EdgeResidual res;
    EvaluateEdge(e, ValueU(e, x), ValueV(e, x), false, &res);
    for (int i = 0; i < res.dim; ++i) r.push_back(res.r[i]);
  }
  return Eigen::Map<Eigen::VectorXd>(r.data(), static_cast<long>(r.size()));
}

// Issue 16: the filtering bound comes from the information recursion over the steps; it must
// equal the marginal of the whole of G(k)'s information (one sparse factorization per step, as
// before) at every step and robot, here for 3 robots with pose and distance rows.
TEST(Crlb, FilteringRecursionEqualsTheMarginalOfEveryG) {
  SimOptions o;
  o.robots = 3;
  o.steps = 12;
  o.range = 100;
  o.drop_fraction = 0.3;
  o.initial_rot_sigma = 0.01;
  o.initial_trans_sigma = 0.02;
  MeasurementSet set = Simulate(o, 4);
  o.type = MeasurementType::kDistance;
  for (const InterRobotRow& r : Simulate(o, 4).inter_robot) set.inter_robot.push_back(r);
  std::stable_sort(set.inter_robot.begin(), set.inter_robot.end(), [](const auto& a, const auto& b) { return a.k < b.k; });
  const auto rows = Crlb(set, {});
  ASSERT_EQ(rows.size(), 3u * 13u);
  CostOptions co;
  co.weighting = Weighting::kCovariance;
  for (int k = 0; k <= set.LastStep(); ++k) {
    const MeasurementGraph g = BuildGraph(set, k);
    const GraphCost c = BuildCost(g, co);
    std::vector<SE3> x(c.cost.num_nodes());
    for (std::size_t u = 0; u < c.variable.size(); ++u)
      if (c.variable[u] != kGroundedIndex) x[c.variable[u]] = set.truth->at(g.nodes()[u]);
    std::vector<int> vars;
    for (int robot = 1; robot <= 3; ++robot) vars.push_back(c.variable[g.IndexOf({robot, k})]);
    const std::vector<Mat6> P = MarginalCovariances(c.cost, x, vars);
    for (int i = 0; i < 3; ++i) {
      const CrlbRow& r = rows[3 * k + i];
      ASSERT_EQ(r.id, (PoseId{i + 1, k}));
      EXPECT_LT((r.covariance - P[i]).norm(), 1e-9 * P[i].norm()) << "k " << k << " robot " << i + 1;
    }
  }
}

TEST(Crlb, TwoRobotsMatchAnIndependentInformationMatrix) {
  SimOptions o;
  o.robots = 2;
  o.steps = 3;
  o.range = 100;
  o.drop_fraction = 0;
  o.initial_rot_sigma = 0.01;
  o.initial_trans_sigma = 0.02;
  const MeasurementSet set = Simulate(o, 9);
  CrlbOptions so;
  so.smoothed = true;
  const auto rows = Crlb(set, so);
  // Independent: J by central differences of all whitened residuals at the truth, I = JᵀJ,
  // dense inverse, converted to ξ of T·Exp(ξ) (ρ = Rᵀδ_t).
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  CostOptions co;
  co.weighting = Weighting::kCovariance;
  const GraphCost c = BuildCost(g, co);
  std::vector<SE3> x(c.cost.num_nodes());
  for (std::size_t u = 0; u < c.variable.size(); ++u)
    if (c.variable[u] != kGroundedIndex) x[c.variable[u]] = set.truth->at(g.nodes()[u]);
  const long n = 6L * c.cost.num_nodes();
  const Eigen::VectorXd r0 = Residuals(c.cost, x);
  Eigen::MatrixXd J(r0.size(), n);
  const double h = 1e-7;
  for (long j = 0; j < n; ++j) {
    std::vector<SE3> p = x, m = x;
    p[j / 6] = Retract(x[j / 6], h * Vec6::Unit(j % 6));
    m[j / 6] = Retract(x[j / 6], -h * Vec6::Unit(j % 6));
    J.col(j) = (Residuals(c.cost, p) - Residuals(c.cost, m)) / (2 * h);
  }
  const Eigen::MatrixXd Sigma = (J.transpose() * J).inverse();
  for (const CrlbRow& row : rows) {
    const int v = c.variable[g.IndexOf(row.id)];
    Mat6 A = Mat6::Identity();
    A.topLeftCorner<3, 3>() = x[v].rotation().matrix().transpose();
    const Mat6 expected = A * Sigma.block<6, 6>(6 * v, 6 * v) * A.transpose();
    EXPECT_LT((row.covariance - expected).norm(), 1e-5 * expected.norm()) << row.id.robot << "," << row.id.k;
  }
}

// Study (Monte Carlo): protects against a covariance or CRLB that is off by a factor (NEES out of
// its band) or an estimator whose error falls below the bound.
TEST(CrlbStudy, WeightedRpgoMeetsTheBoundAtLowNoiseAndIsConsistent) {
  SimOptions o;
  o.robots = 3;
  o.steps = 20;
  o.range = 100;
  o.drop_fraction = 0.3;
  o.neighbour_seed = 4;  // the same measurement pattern in every trial: one bound for all
  o.odom_rot_sigma = o.meas_rot_sigma = 1e-3;
  o.odom_trans_sigma = 2e-3;
  o.meas_trans_sigma = 5e-3;
  const int trials = 80;
  ErrorStatistics stats;
  NeesStatistics nees;
  std::vector<CrlbRow> bound;
  for (int t = 0; t < trials; ++t) {
    const MeasurementSet set = Simulate(o, 1000 + t);
    if (t == 0) bound = Crlb(set, {});
    RpgoOptions ro;
    ro.weighting = Weighting::kCovariance;
    Rpgo rpgo(ro);
    const RunResult res = RunEstimator(rpgo, set);
    stats.Add(ComputeErrors(*set.truth, res.estimates));
    nees.AddTrial(*set.truth, res.estimates, res.covariances);
  }
  double crlb = 0;
  for (const CrlbRow& r : bound)
    if (r.id == PoseId{1, 20}) crlb = r.position;
  double std_at_k = 0;
  for (const auto& r : stats.Rows())
    if (r.id == PoseId{1, 20}) std_at_k = r.std;
  ASSERT_GT(crlb, 0);
  EXPECT_NEAR(std_at_k / crlb, 1.0, 0.10) << "std " << std_at_k << " CRLB " << crlb;
  for (const auto& r : nees.AverageOverSteps()) {
    EXPECT_GT(r.pose, r.pose_lo) << r.id.robot;  // inside the χ² bounds for the 80 trials
    EXPECT_LT(r.pose, r.pose_hi) << r.id.robot;
  }
}

}  // namespace
}  // namespace mrloc
