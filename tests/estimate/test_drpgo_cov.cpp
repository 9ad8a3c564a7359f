// D-RPGO carrying covariance (estimate/estimators/drpgo_cov.h) and its covariance bound
// (graph/linearization.h CiMarginalCovariance): the bound equals H⁻¹'s block when every edge is
// independent, dominates it with correlated groups, and its ω is the trace minimum by brute
// force; drpgo-cov's estimates are drpgo's with unit weights, and its messages weighted drpgo's.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <limits>

#include "datasets/sim/simulator.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/drpgo_cov.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/linearization.h"

namespace mrloc {
namespace {

struct WeightedGraph {
  MeasurementGraph graph;
  GraphCost cost;
  std::vector<SE3> x;  // variables
};

// A weighted 3-robot graph of 6 steps, at the truth's dead reckoning.
WeightedGraph SmallGraph() {
  SimOptions so;
  so.robots = 3;
  so.steps = 5;
  so.range = 100;
  so.initial_trans_sigma = 0.1;
  so.initial_rot_sigma = 0.05;
  const MeasurementSet s = Simulate(so, 4);
  MeasurementGraph graph = BuildGraph(s, 5);
  CostOptions o;
  o.weighting = Weighting::kCovariance;
  WeightedGraph w{graph, BuildCost(graph, o), {}};
  const std::vector<SE3> values = DeadReckoningValues(s, w.graph).T_0u;
  w.x.resize(static_cast<std::size_t>(w.cost.cost.num_nodes()));
  for (std::size_t u = 0; u < w.cost.variable.size(); ++u)
    if (w.cost.variable[u] != kGroundedIndex) w.x[w.cost.variable[u]] = values[u];
  return w;
}

bool Dominates(const Mat6& A, const Mat6& B) {  // A ⪰ B
  return Eigen::SelfAdjointEigenSolver<Mat6>(A - B).eigenvalues().minCoeff() > -1e-12 * A.norm();
}

TEST(DrpgoCov, BoundIsTheMarginalForIndependentEdgesAndDominatesItOtherwise) {
  const WeightedGraph w = SmallGraph();
  const int var = w.cost.variable[w.graph.IndexOf({1, 5})];
  const Mat6 exact = MarginalCovariances(w.cost.cost, w.x, {var})[0];
  const std::vector<int> independent(w.cost.cost.edges().size(), -1);
  EXPECT_LT((CiMarginalCovariance(w.cost.cost, w.x, var, independent) - exact).norm(), 1e-9 * exact.norm());
  // The three priors as correlated groups: the bound is larger, and its ω is the trace minimum.
  std::vector<int> groups = independent;
  for (std::size_t e = 0; e < w.graph.edges().size(); ++e)
    if (w.graph.edges()[e].kind == EdgeKind::kPrior) groups[e] = w.graph.edges()[e].to.robot;
  std::vector<double> omega;
  const Mat6 bound = CiMarginalCovariance(w.cost.cost, w.x, var, groups, &omega);
  EXPECT_TRUE(Dominates(bound, exact));
  ASSERT_EQ(omega.size(), 3u);
  EXPECT_NEAR(omega[0] + omega[1] + omega[2], 1, 1e-12);
  // Brute force over the simplex: no ω on a 0.02 grid gives a smaller trace.
  double best = std::numeric_limits<double>::infinity();
  for (double a = 0.02; a < 1; a += 0.02)
    for (double b = 0.02; a + b < 1 - 1e-9; b += 0.02) {
      const std::vector<double> given{a, b, 1 - a - b};
      best = std::min(best, CiMarginalCovariance(w.cost.cost, w.x, var, groups, nullptr, given).trace());
    }
  EXPECT_LE(bound.trace(), best * (1 + 1e-12));
  EXPECT_LT(bound.trace(), best * 1.01);  // and the grid comes close to it
}

TEST(DrpgoCov, WithUnitWeightsItsEstimatesAreDrpgos) {
  SimOptions so;
  so.robots = 4;
  so.steps = 30;
  for (std::uint64_t seed : {1, 2}) {
    const MeasurementSet s = Simulate(so, seed);
    DrpgoCovOptions o;
    o.weighting = Weighting::kUnit;
    DrpgoCov cov(o);
    Drpgo plain;
    const RunResult a = RunEstimator(cov, s), b = RunEstimator(plain, s);
    for (const auto& [id, T] : a.estimates) {
      EXPECT_EQ(T.translation(), b.estimates.at(id).translation());
      EXPECT_EQ(T.rotation().matrix(), b.estimates.at(id).rotation().matrix());
    }
    ASSERT_EQ(a.covariances.size(), a.estimates.size());
    for (const auto& [id, P] : a.covariances)
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(P).eigenvalues().minCoeff(), 0) << "robot " << id.robot;
  }
}

// Distance rows constrain little, and the CI bound compounds where they leave the solution to the
// priors. Without keeping the prior when the bound is wider this test fails (a 600-step run of
// configs/distributed-consistency.yaml passed 1e7 by step 60 and broke the solve at 86); with it
// the covariance stays within dead reckoning's scale.
TEST(DrpgoCov, KeepsThePriorWhereTheBoundIsWider) {
  SimOptions so;
  so.steps = 150;
  so.dt = 0.1;
  so.path = SimPath::kZigzag;
  so.odom_rot_sigma = so.odom_trans_sigma = 0.003;
  so.type = MeasurementType::kDistance;
  const MeasurementSet s = Simulate(so, 5);
  DrpgoCov f;
  const RunResult r = RunEstimator(f, s);
  double largest = 0;
  for (const auto& [id, P] : r.covariances) largest = std::max(largest, P.norm());
  EXPECT_LT(largest, 1.0) << largest;
}

// Two robots 2 m apart at their priors, and robot 1's bearing to robot 2 measured at `angle` from
// the priors' direction: robot 1's local graph, weighted.
std::optional<Mat6> BoundOfBearingAt(double angle, SE3* T_01) {
  const Mat6 P = Vec6(0.5, 0.5, 0.5, 0.01, 0.01, 0.01).asDiagonal();
  const std::vector<InterRobotRow> rows{
      {0, 1, 2, BearingMeasurement{Vec3(std::cos(angle), std::sin(angle), 0)}, 0, Covariance(1e-4 * Eigen::Matrix2d::Identity())}};
  const LocalGraph g{1, SE3::Identity(), {{2, SE3(SO3::Identity(), Vec3(2, 0, 0))}}, rows, {}, P, {{2, P}}, 0};
  DrpgoCovOptions o;
  std::optional<Mat6> bound;
  SolveLocalGraph(g, o, T_01, nullptr, nullptr, &bound);
  return bound;
}

// A bearing measured more than 90° from the priors' direction: the MAP brings the two robots
// together (the measured ray's nearest point is its origin), where the bearing's Jacobian, 1/‖Δ‖,
// claims unbounded information. Without BearingCollapsed the bound here is below 1e-10 and the
// ΔT = 30 s bearing study's average NEES 7·10¹⁴; with it no bound is given, and drpgo-cov keeps
// its prior. At 20° the bound is given.
TEST(DrpgoCov, GivesNoBoundWhereABearingCollapses) {
  SE3 T_01;
  EXPECT_FALSE(BoundOfBearingAt(150 * M_PI / 180, &T_01).has_value());
  EXPECT_GT(T_01.translation().x(), 0.9);  // halfway to robot 2: the two met
  const std::optional<Mat6> bound = BoundOfBearingAt(20 * M_PI / 180, &T_01);
  ASSERT_TRUE(bound.has_value());
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat6>(*bound).eigenvalues().minCoeff(), 0);
  EXPECT_LT(bound->trace(), 10 * 1.53);  // the prior's scale (CI over two priors widens it)
  EXPECT_LT(T_01.translation().x(), 0.2);  // a sideways move: the two stay apart
}

// The messages are weighted drpgo's: a pose and its covariance per neighbour, O(N_i).
TEST(DrpgoCov, SendsWhatWeightedDrpgoSends) {
  SimOptions so;
  so.robots = 4;
  so.steps = 30;
  const MeasurementSet s = Simulate(so, 3);
  DrpgoCov cov;
  DrpgoOptions w;
  w.weighting = Weighting::kCovariance;
  Drpgo weighted(w);
  const RunResult a = RunEstimator(cov, s), b = RunEstimator(weighted, s);
  for (std::size_t k = 0; k < a.steps.size(); ++k)
    for (const auto& [robot, c] : a.steps[k].sent) {
      EXPECT_EQ(c.messages, b.steps[k].sent.at(robot).messages) << "step " << k;
      EXPECT_EQ(c.numbers, b.steps[k].sent.at(robot).numbers) << "step " << k;
    }
}

}  // namespace
}  // namespace mrloc
