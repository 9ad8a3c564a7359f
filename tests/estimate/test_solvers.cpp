// Algorithm 1 (gradient descent + Armijo) and Riemannian Levenberg–Marquardt on the same cost:
// stopping at ‖grad f‖ ≤ ε, exact recovery from perturbed starts on noise-free graphs of every
// type, and agreement with each other on noisy graphs.
#include <gtest/gtest.h>

#include <random>

#include "common/test_util.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

MeasurementSet SmallSet(MeasurementType type, bool noise, int steps, std::uint64_t seed) {
  SimOptions o;
  o.robots = 3;
  o.steps = steps;
  o.spacing = 1.0;
  o.drop_fraction = 0;
  o.both_directions = true;
  if (!noise) o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  else o.odom_rot_sigma = o.meas_rot_sigma = 0.05, o.odom_trans_sigma = o.meas_trans_sigma = 0.05;
  MeasurementSet s = Simulate(o, seed);
  return type == MeasurementType::kPose ? s : ProjectMeasurementSet(s, type);
}

std::vector<SE3> Perturbed(std::vector<SE3> v, double rot, double trans, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  for (SE3& T : v) {
    T = Retract(T, (Vec6() << trans * n(rng), trans * n(rng), trans * n(rng), rot * n(rng),
                    rot * n(rng), rot * n(rng)).finished());
  }
  return v;
}

class SolverRecovers : public ::testing::TestWithParam<std::tuple<MeasurementType, std::string>> {};

TEST_P(SolverRecovers, NoiseFreeGraphFromPerturbedStart) {
  const auto [type, solver] = GetParam();
  const MeasurementSet set = SmallSet(type, false, 4, 5);
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  std::vector<SE3> values = Perturbed(DeadReckoningValues(set, g).T_0u, 0.05, 0.1, 9);
  values[g.IndexOf(kGroundedNode)] = SE3();
  RpgoOptions o;
  o.solver = *ParseEnum<RpgoSolver>(solver);
  o.epsilon = 1e-12;
  const SolveSummary s = SolveGraph(g, &values, o);
  EXPECT_EQ(s.termination, Termination::kGradientTolerance) << ToString(s.termination);
  EXPECT_LT(s.final_cost, 1e-20);
  for (std::size_t u = 0; u < g.nodes().size(); ++u) {
    if (g.nodes()[u].robot == 0) continue;
    EXPECT_TRUE(values[u].IsApprox(set.truth->at(g.nodes()[u]), 1e-9))
        << "node (" << g.nodes()[u].robot << "," << g.nodes()[u].k << ")";
  }
}

INSTANTIATE_TEST_SUITE_P(
    TypesAndSolvers, SolverRecovers,
    ::testing::Combine(::testing::ValuesIn(kAllMeasurementTypes),
                       ::testing::Values("gradient_descent", "levenberg_marquardt")),
    [](const auto& p) {
      return std::string(ToString(std::get<0>(p.param))) + "_" + std::get<1>(p.param);
    });

TEST(GradientDescent, StopsAtGradientTolerance) {
  const MeasurementSet set = SmallSet(MeasurementType::kPose, true, 3, 1);
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  int previous_iterations = 0;
  for (double eps : {1e-2, 1e-6, 1e-10}) {
    std::vector<SE3> values = DeadReckoningValues(set, g).T_0u;
    RpgoOptions o;
    o.solver = RpgoSolver::kGradientDescent;
    o.epsilon = eps;
    const SolveSummary s = SolveGraph(g, &values, o);
    EXPECT_EQ(s.termination, Termination::kGradientTolerance);
    EXPECT_LE(s.final_gradient_norm, eps);
    EXPECT_GT(s.final_gradient_norm, 0);
    EXPECT_LT(s.final_cost, s.initial_cost);
    EXPECT_GT(s.iterations, previous_iterations);  // a tighter ε takes more steps: no early stop
    previous_iterations = s.iterations;
  }
}

TEST(GradientDescent, MaxIterationsIsReported) {
  const MeasurementSet set = SmallSet(MeasurementType::kPose, true, 3, 1);
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  std::vector<SE3> values = DeadReckoningValues(set, g).T_0u;
  RpgoOptions o;
  o.solver = RpgoSolver::kGradientDescent;
  o.epsilon = 1e-14;
  o.max_iterations = 3;
  const SolveSummary s = SolveGraph(g, &values, o);
  EXPECT_EQ(s.termination, Termination::kMaxIterations);
  EXPECT_EQ(s.iterations, 3);
}

TEST(Solvers, AgreeOnNoisyGraphsOfEveryType) {
  for (MeasurementType type : kAllMeasurementTypes) {
    const MeasurementSet set = SmallSet(type, true, 4, 3);
    const MeasurementGraph g = BuildGraph(set, set.LastStep());
    std::vector<SE3> a = DeadReckoningValues(set, g).T_0u, b = a;
    RpgoOptions gd, lm;
    gd.solver = RpgoSolver::kGradientDescent;
    gd.epsilon = lm.epsilon = 1e-11;
    SolveGraph(g, &a, gd);
    const SolveSummary s = SolveGraph(g, &b, lm);
    EXPECT_EQ(s.termination, Termination::kGradientTolerance) << ToString(type);
    for (std::size_t u = 0; u < a.size(); ++u) EXPECT_TRUE(a[u].IsApprox(b[u], 1e-8)) << ToString(type);
  }
}

TEST(SolverOptions, Validate) {
  GradientDescentOptions o;
  o.beta = 1;
  EXPECT_THROW(o.Validate(), UsageError);
  o = {};
  o.sigma = 0;
  EXPECT_THROW(o.Validate(), UsageError);
  RpgoOptions r;
  r.max_iterations = -1;
  EXPECT_THROW(r.Validate(), UsageError);
  r = {};
  r.initial_lambda = 0;
  EXPECT_THROW(r.Validate(), UsageError);
  r = {};
  r.max_backtracks = 0;
  EXPECT_THROW(r.Validate(), UsageError);
  EXPECT_FALSE(ParseEnum<RpgoSolver>("newton"));
  EXPECT_EQ(ParseEnum<RpgoSolver>("gradient_descent"), RpgoSolver::kGradientDescent);
}

}  // namespace
}  // namespace mrloc
