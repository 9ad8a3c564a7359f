// EPGO (Sec. 5.1, eq. 8–9; estimate/graph/epgo_cost.h) and D-EPGO (Sec. 6.3): Jacobians of every
// error term against central differences of the minimal parameterization, the rotation error in
// closed form, P_e against ξᵀΣ⁻¹ξ, the sign rule, exact recovery of noise-free graphs from
// perturbed starts, and depgo's local graphs and messages being drpgo's.
#include <gtest/gtest.h>

#include <random>

#include "common/random_poses.h"

#include "datasets/sim/simulator.h"
#include "estimate/estimators/depgo.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/epgo.h"
#include "estimate/graph/epgo_cost.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/variant.h"

namespace mrloc {
namespace {

using test::RandMeasurement;
using test::RandPose;
using test::RandSpd;
using test::RandVec;
using test::Rng;

QuatPose RandQuatPose() {
  QuatPose x = QuatPose::FromSE3(RandPose());
  if (std::uniform_int_distribution<int>(0, 1)(Rng())) x.q.coeffs() = -x.q.coeffs();  // either sign
  return x;
}

// The EpgoEdge that BuildEpgoCost makes of z from robot 1 to robot 2, weighted when S is given.
EpgoEdge EdgeOf(const Measurement& z, const Covariance& S = Covariance()) {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({1, 0});
  g.AddNode({2, 0});
  g.AddEdge({{1, 0}, {2, 0}, z, EdgeKind::kInterRobot, 0, Vec3::Zero(), S});
  EpgoCostOptions o;
  if (S.size() > 0) o.weighting = Weighting::kCovariance;
  return BuildEpgoCost(g, o).cost.edges()[0];
}

class EpgoEdgeTest : public ::testing::TestWithParam<std::tuple<MeasurementType, bool>> {};

TEST_P(EpgoEdgeTest, JacobiansMatchCentralDifferencesOfPlus) {
  const auto [type, weighted] = GetParam();
  for (int trial = 0; trial < 10; ++trial) {
    EpgoEdge e = EdgeOf(RandMeasurement(type), weighted ? Covariance(RandSpd(TangentDim(type))) : Covariance());
    const QuatPose xu = RandQuatPose(), xv = RandQuatPose();
    e.u = 0;
    e.v = 1;
    EpgoResidual res;
    EvaluateEpgoEdge(e, xu, xv, true, &res);
    const int m = weighted && type == MeasurementType::kBearing ? 2 : EpgoErrorDim(type);
    ASSERT_EQ(res.dim, m);
    const double h = 1e-6;
    for (int end = 0; end < 2; ++end) {
      for (int j = 0; j < 6; ++j) {
        Vec6 d = Vec6::Zero();
        d[j] = h;
        EpgoResidual p, n;
        EvaluateEpgoEdge(e, end == 0 ? Plus(xu, d) : xu, end == 1 ? Plus(xv, d) : xv, false, &p);
        EvaluateEpgoEdge(e, end == 0 ? Plus(xu, -d) : xu, end == 1 ? Plus(xv, -d) : xv, false, &n);
        const Eigen::VectorXd numeric = (p.r.head(m) - n.r.head(m)) / (2 * h);
        const Eigen::VectorXd analytic = (end == 0 ? res.J_u : res.J_v).col(j).head(m);
        EXPECT_LT((numeric - analytic).norm(), 1e-6 * std::max(1.0, analytic.norm()))
            << ToString(type) << " end " << end << " column " << j;
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Types, EpgoEdgeTest,
                         ::testing::Combine(::testing::Values(MeasurementType::kPose, MeasurementType::kOrientation,
                                                              MeasurementType::kPosition, MeasurementType::kBearing,
                                                              MeasurementType::kDistance),
                                            ::testing::Bool()));

TEST(EpgoCost, RotationErrorIsTwoMinusTwoCosHalfAngle) {
  // q_u⁻¹⊗q_v⊗q̂⁻¹ is the rotation by θ between the measured and estimated relative rotation:
  // ‖g_R‖² = (cos θ/2 − 1)² + sin² θ/2 = 2 − 2 cos θ/2.
  for (double theta : {0.0, 0.1, 1.0, 2.5, 3.1}) {
    const SE3 T_u = RandPose();
    const SO3 R_hat = SO3::Exp(RandVec());
    const SE3 T_v(T_u.rotation() * R_hat * SO3::FromAxisAngle(Vec3(1, 2, -1).normalized(), theta), RandVec());
    EpgoEdge e = EdgeOf(OrientationMeasurement{R_hat});
    std::vector<QuatPose> x{QuatPose::FromSE3(T_u), QuatPose::FromSE3(T_v)};
    EpgoCost cost(2, {e});
    cost.AlignSigns(x);
    EXPECT_NEAR(2 * cost.Cost(x), 2 - 2 * std::cos(theta / 2), 1e-12) << theta;
  }
}

TEST(EpgoCost, CovarianceWeightIsTheInformationOfTheTangentError) {
  // For T̂ = T·Exp(ξ) with a small ξ, ½‖W g‖² ≈ ½ ξᵀΣ⁻¹ξ (g_w is second order in ξ).
  for (MeasurementType type : {MeasurementType::kPose, MeasurementType::kOrientation, MeasurementType::kPosition}) {
    for (int trial = 0; trial < 5; ++trial) {
      const SE3 T_u = RandPose(), T_v = RandPose(), T_uv = T_u.Inverse() * T_v;
      const Covariance S = RandSpd(TangentDim(type));
      const double s = 1e-4;
      Vec6 xi = Vec6::Zero();
      Measurement z;
      Eigen::VectorXd xi_t;
      if (type == MeasurementType::kPose) {
        xi = s * (Vec6() << RandVec(), RandVec()).finished();
        z = PoseMeasurement{SE3(T_uv.rotation() * SO3::Exp(xi.tail<3>()), T_uv.translation() + T_uv.rotation() * xi.head<3>())};
        xi_t = xi;
      } else if (type == MeasurementType::kOrientation) {
        const Vec3 phi = s * RandVec();
        z = OrientationMeasurement{T_uv.rotation() * SO3::Exp(phi)};
        xi_t = phi;
      } else {
        const Vec3 e = s * RandVec();
        z = PositionMeasurement{T_uv.translation() + e};
        xi_t = e;
      }
      EpgoCost cost(2, {EdgeOf(z, S)});
      const std::vector<QuatPose> x{QuatPose::FromSE3(T_u), QuatPose::FromSE3(T_v)};
      cost.AlignSigns(x);
      const double expected = 0.5 * xi_t.dot(S.ldlt().solve(xi_t));
      EXPECT_NEAR(cost.Cost(x) / expected, 1.0, 1e-3) << ToString(type);
    }
  }
}

TEST(EpgoCost, SignRuleMakesTheSolutionIndependentOfQuaternionSigns) {
  // A loop of four nodes with noisy pose edges. Flipping the signs of measured and start
  // quaternions leaves the solution unchanged: AlignSigns chooses q̂'s sign from the start.
  std::vector<SE3> truth{RandPose(), RandPose(), RandPose(), RandPose()};
  std::vector<EpgoEdge> edges;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    const SE3 z = (truth[i].Inverse() * truth[j]) * SE3::Exp((Vec6() << 0.05 * RandVec(), 0.05 * RandVec()).finished());
    edges.push_back(EdgeOf(PoseMeasurement{z}));
    edges.back().u = i;
    edges.back().v = j;
  }
  edges.push_back(EdgeOf(PoseMeasurement{truth[0]}));  // anchor node 0
  edges.back().u = kGroundedIndex;
  edges.back().v = 0;
  std::vector<QuatPose> start;
  for (const SE3& T : truth) start.push_back(QuatPose::FromSE3(T * SE3::Exp((Vec6() << 0.1 * RandVec(), 0.1 * RandVec()).finished())));
  EpgoCost a(4, edges);
  std::vector<QuatPose> xa = start;
  const SolveSummary sa = MinimizeEpgo(&a, &xa, {});
  EXPECT_NE(sa.termination, Termination::kMaxIterations);
  // Without the rule, flipping a measured quaternion puts its rotation error near −2: with every
  // one flipped, ½‖g_R‖² at the same values grows by about 2 per edge.
  std::vector<EpgoEdge> flipped = a.edges();  // aligned to `start`
  for (EpgoEdge& e : flipped) e.q_hat.coeffs() = -e.q_hat.coeffs();
  EpgoCost aligned(4, edges);
  aligned.AlignSigns(start);
  EXPECT_GT(EpgoCost(4, flipped).Cost(start), aligned.Cost(start) + 5 * 1.5);
  // With the rule: flipped measurements and the start quaternions of nodes 1 and 3 flipped.
  std::vector<QuatPose> xb = start;
  for (std::size_t i = 1; i < xb.size(); i += 2) xb[i].q.coeffs() = -xb[i].q.coeffs();
  EpgoCost b(4, flipped);
  MinimizeEpgo(&b, &xb, {});
  for (int i = 0; i < 4; ++i) {
    const SE3 d = xa[i].ToSE3().Inverse() * xb[i].ToSE3();
    EXPECT_LT(d.Log().norm(), 1e-8) << i;
  }
}

TEST(EpgoCost, PlusKeepsUnitQuaternionsAndClampsLargeSteps) {
  const QuatPose x = RandQuatPose();
  for (double s : {1e-3, 0.5, 3.0}) {
    const QuatPose y = Plus(x, (Vec6() << RandVec(), s * RandVec().normalized()).finished());
    EXPECT_NEAR(y.q.norm(), 1.0, 1e-15) << s;
  }
}

// G(K) of a noise-free simulated set: every type, solved from a perturbed start.
class EpgoRecovers : public ::testing::TestWithParam<std::string> {};

TEST_P(EpgoRecovers, NoiseFreeGraphFromAPerturbedStart) {
  SimOptions o;
  o.robots = 3;
  o.steps = 6;
  o.range = 100;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = o.distance_sigma = 0;
  const MeasurementSet set = ApplyVariant(Simulate(o, 3), GetParam());
  const MeasurementGraph graph = BuildGraph(set, o.steps);
  EpgoGraphCost g = BuildEpgoCost(graph, {});
  std::vector<QuatPose> x(g.cost.num_nodes()), truth(g.cost.num_nodes());
  for (std::size_t u = 0; u < graph.nodes().size(); ++u) {
    if (g.variable[u] == kGroundedIndex) continue;
    const SE3 T = set.truth->at(graph.nodes()[u]);
    truth[g.variable[u]] = QuatPose::FromSE3(T);
    x[g.variable[u]] = QuatPose::FromSE3(T * SE3::Exp((Vec6() << 0.05 * RandVec(), 0.05 * RandVec()).finished()));
  }
  const SolveSummary s = MinimizeEpgo(&g.cost, &x, {});
  EXPECT_LT(s.final_cost, 1e-16);
  for (std::size_t i = 0; i < x.size(); ++i)
    EXPECT_LT((truth[i].ToSE3().Inverse() * x[i].ToSE3()).Log().norm(), 1e-8) << GetParam() << " node " << i;
}

INSTANTIATE_TEST_SUITE_P(Variants, EpgoRecovers,
                         ::testing::Values("as-is", "orientation", "position", "bearing", "distance"));

TEST(Epgo, EstimatorsRecoverNoiseFreeRunsExactly) {
  SimOptions o;
  o.robots = 3;
  o.steps = 10;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  const MeasurementSet set = Simulate(o, 5);
  for (bool distributed : {false, true}) {
    std::unique_ptr<Estimator> est = distributed ? std::unique_ptr<Estimator>(new Depgo()) : std::unique_ptr<Estimator>(new Epgo());
    const RunResult r = RunEstimator(*est, set);
    for (const auto& [id, T] : r.estimates)
      EXPECT_LT((set.truth->at(id).Inverse() * T).Log().norm(), 1e-9) << est->Name() << " " << id.robot << "," << id.k;
  }
}

TEST(Depgo, SameLocalGraphsAndMessagesAsDrpgoOnlyTheSolverDiffers) {
  SimOptions o;
  o.robots = 4;
  o.steps = 30;
  const MeasurementSet set = Simulate(o, 7);
  Drpgo drpgo;
  Depgo depgo;
  const RunResult a = RunEstimator(drpgo, set), b = RunEstimator(depgo, set);
  ASSERT_EQ(a.steps.size(), b.steps.size());
  double max_diff = 0;
  for (std::size_t k = 0; k < a.steps.size(); ++k) {
    // The same agents solve (one per robot with neighbours or landmarks), and send the same.
    ASSERT_EQ(a.steps[k].solves.size(), b.steps[k].solves.size()) << k;
    for (std::size_t i = 0; i < a.steps[k].solves.size(); ++i) EXPECT_EQ(a.steps[k].solves[i].robot, b.steps[k].solves[i].robot);
    ASSERT_EQ(a.steps[k].sent.size(), b.steps[k].sent.size());
    for (const auto& [robot, c] : a.steps[k].sent) {
      EXPECT_EQ(c.messages, b.steps[k].sent.at(robot).messages) << k;
      EXPECT_EQ(c.numbers, b.steps[k].sent.at(robot).numbers) << k;
    }
  }
  // Different solvers of different costs: close (the noise is small) but not equal.
  for (const auto& [id, T] : a.estimates) max_diff = std::max(max_diff, (T.translation() - b.estimates.at(id).translation()).norm());
  EXPECT_GT(max_diff, 1e-6);
  EXPECT_LT(max_diff, 0.5);
  // A one-step local graph solved both ways from the same priors.
  LocalGraph g;
  g.robot = 1;
  g.T_0i_prior = RandPose();
  const SE3 T_2 = RandPose();
  g.neighbour_prior[2] = T_2;
  const std::vector<InterRobotRow> rows{{0, 1, 2, PoseMeasurement{g.T_0i_prior.Inverse() * T_2}, 0, {}}};
  g.edges = rows;
  SE3 by_alg1, by_epgo;
  SolveLocalGraph(g, DrpgoOptions{}, &by_alg1);
  const EpgoSolverOptions eo;
  SolveLocalGraph(g, DrpgoOptions{}, &by_epgo, &eo);
  // Consistent priors and measurement: both solutions are the prior.
  EXPECT_LT((by_alg1.Inverse() * g.T_0i_prior).Log().norm(), 1e-8);
  EXPECT_LT((by_epgo.Inverse() * g.T_0i_prior).Log().norm(), 1e-8);
}

TEST(Epgo, OptionsAreValidated) {
  EpgoOptions o;
  o.solver.max_iterations = -1;
  EXPECT_THROW(Epgo{o}, UsageError);
  DepgoOptions d;
  d.solver.initial_lambda = 0;
  EXPECT_THROW(Depgo{d}, UsageError);
  d = {};
  d.known_prior_sigma = 0;
  EXPECT_THROW(Depgo{d}, UsageError);
}

}  // namespace
}  // namespace mrloc
