// Landmarks as grounded nodes of known value (Knuth & Barooah Sec. 8): the graph's landmark
// edges, a closed-form one-robot case solved identically by dr, drpgo and rpgo, exact recovery of
// noise-free graphs by both solvers, no messages for sightings, and refusal by estimators that
// would ignore them.
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "datasets/sim/simulator.h"
#include "estimate/common/error.h"
#include "estimate/estimators/dr.h"
#include "estimate/estimators/drpgo.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/cost.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/graph.h"

namespace mrloc {
namespace {

// Noise-free sighting of landmark p by a robot at T_0i (eq. (1) with T_0j = (I, p)).
Measurement Sight(MeasurementType type, const SE3& T_0i, const Vec3& p) {
  return Predict(type, T_0i, SE3(SO3(), p));
}

TEST(Landmarks, GraphEdgesGoToTheGroundedNodeWithTheKnownPosition) {
  MeasurementSet s;
  s.initial[1] = SE3();
  s.landmarks[4] = Vec3(2, 1, 0);
  s.landmark_rows.push_back({0, 1, 4, Vec3(2, 1, 0), DistanceMeasurement{2.2}, 0, {}});
  const MeasurementGraph g = BuildGraph(s, 0);
  ASSERT_EQ(g.edges().size(), 2u);
  const Edge& e = g.edges()[1];
  EXPECT_EQ(e.kind, EdgeKind::kLandmark);
  EXPECT_EQ(e.from, (PoseId{1, 0}));
  EXPECT_EQ(e.to, kGroundedNode);
  EXPECT_EQ(e.landmark, 4);
  EXPECT_EQ(KnownFrame(e).translation(), Vec3(2, 1, 0));
  EXPECT_EQ(g.nodes().size(), 2u);  // no node for the landmark: it is not a variable
}

// One robot at k = 0 with prior T̂ = (R, t + δ), δ along the ray to landmark p, and n noise-free
// sightings of p made from (R, t). The rotation gradient vanishes at R (the residual is parallel
// to y = Rᵀ(p − t)), so the minimizer is closed form:
//   position, distance: t* = t + δ/(1 + n)  (½‖t* − t̂‖² + n·½‖t* − t‖² along the ray)
//   bearing:            t* = t + δ           (the bearing is the same all along the ray)
TEST(Landmarks, ClosedFormOneRobotSameForDrDrpgoAndRpgo) {
  const SE3 T_true(SO3::Exp(Vec3(0, 0, 0.4)), Vec3(0.5, -0.2, 0));
  const Vec3 p(3, 1, 0);
  const Vec3 delta = 0.3 * (p - T_true.translation()).normalized();
  const int n = 3;
  for (MeasurementType type : {MeasurementType::kPosition, MeasurementType::kDistance, MeasurementType::kBearing}) {
    MeasurementSet s;
    s.initial[1] = SE3(T_true.rotation(), T_true.translation() + delta);
    s.landmarks[1] = p;
    for (int i = 0; i < n; ++i) s.landmark_rows.push_back({0, 1, 1, p, Sight(type, T_true, p), 0, {}});
    const Vec3 want = T_true.translation() + (type == MeasurementType::kBearing ? delta : Vec3(delta / (1 + n)));
    DeadReckoningOptions dro;
    dro.descent.epsilon = 1e-12;
    DrpgoOptions dpo;
    dpo.descent.epsilon = 1e-12;
    RpgoOptions rpo;
    rpo.epsilon = 1e-12;
    DeadReckoning dr(dro);
    Drpgo drpgo(dpo);
    Rpgo rpgo(rpo);
    for (Estimator* e : std::initializer_list<Estimator*>{&dr, &drpgo, &rpgo}) {
      const RunResult r = RunEstimator(*e, s);
      const SE3& got = r.estimates.at({1, 0});
      EXPECT_LT((got.translation() - want).norm(), 1e-9) << e->Name() << " " << ToString(type);
      EXPECT_LT((got.rotation().Inverse() * T_true.rotation()).Angle(), 1e-9) << e->Name() << " " << ToString(type);
      ASSERT_EQ(r.steps[0].solves.size(), 1u) << e->Name();
    }
  }
}

// Three robots, noise-free odometry and inter-robot poses, and noise-free sightings of two
// landmarks of every point type: the truth is a zero of the cost, and both solvers reach it from a
// perturbed start. A landmark edge with the wrong frame convention would leave cost at the truth.
MeasurementSet NoiseFreeSetWithLandmarks() {
  SimOptions o;
  o.robots = 3;
  o.steps = 5;
  o.spacing = 1.0;
  o.drop_fraction = 0.5;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 0;
  MeasurementSet s = Simulate(o, 3);
  s.landmarks = {{1, Vec3(4, 2, 1)}, {2, Vec3(-3, 5, 0)}};
  for (int k = 0; k <= s.LastStep(); ++k) {
    for (int robot : s.Robots()) {
      const SE3& T = s.truth->at({robot, k});
      const MeasurementType type = kAllMeasurementTypes[2 + (k + robot) % 3];  // position, bearing, distance
      for (const auto& [id, p] : s.landmarks) s.landmark_rows.push_back({k, robot, id, p, Sight(type, T, p), 0, {}});
    }
  }
  return s;
}

TEST(Landmarks, TruthIsAZeroOfTheCost) {
  const MeasurementSet s = NoiseFreeSetWithLandmarks();
  const MeasurementGraph g = BuildGraph(s, s.LastStep());
  std::vector<SE3> truth;
  std::vector<int> var(g.nodes().size(), kGroundedIndex);
  for (std::size_t u = 0; u < g.nodes().size(); ++u) {
    if (g.nodes()[u].robot == 0) continue;
    var[u] = static_cast<int>(truth.size());
    truth.push_back(s.truth->at(g.nodes()[u]));
  }
  std::vector<CostEdge> edges;
  int landmark_edges = 0;
  for (const Edge& e : g.edges()) {
    edges.push_back({var[g.IndexOf(e.from)], var[g.IndexOf(e.to)], e.z, KnownFrame(e)});
    landmark_edges += e.kind == EdgeKind::kLandmark;
  }
  EXPECT_EQ(landmark_edges, static_cast<int>(s.landmark_rows.size()));
  EXPECT_LT(PoseGraphCost(static_cast<int>(truth.size()), edges).Cost(truth), 1e-25);
  // Moving a landmark makes the truth costly: the edges do read p_0l.
  for (CostEdge& e : edges)
    if (e.v == kGroundedIndex && e.u != kGroundedIndex) e.fixed = SE3(SO3(), e.fixed.translation() + Vec3(0, 0.1, 0));
  EXPECT_GT(PoseGraphCost(static_cast<int>(truth.size()), edges).Cost(truth), 1e-4);
}

class LandmarkSolver : public ::testing::TestWithParam<std::string> {};

TEST_P(LandmarkSolver, RecoversNoiseFreeGraphFromPerturbedStart) {
  const MeasurementSet s = NoiseFreeSetWithLandmarks();
  const MeasurementGraph g = BuildGraph(s, s.LastStep());
  std::vector<SE3> values = DeadReckoningValues(s, g).T_0u;
  for (std::size_t u = 0; u < values.size(); ++u) {
    if (g.nodes()[u].robot == 0) continue;
    values[u] = Retract(values[u], (Vec6() << 0.2, -0.1, 0.15, 0.05, -0.04, 0.03).finished() * (1 + 0.1 * static_cast<double>(u)));
  }
  RpgoOptions o;
  o.solver = *ParseEnum<RpgoSolver>(GetParam());
  o.epsilon = 1e-12;
  const SolveSummary r = SolveGraph(g, &values, o);
  EXPECT_EQ(r.termination, Termination::kGradientTolerance) << ToString(r.termination);
  EXPECT_LT(r.final_cost, 1e-20);
  for (std::size_t u = 0; u < values.size(); ++u) {
    if (g.nodes()[u].robot == 0) continue;
    EXPECT_TRUE(values[u].IsApprox(s.truth->at(g.nodes()[u]), 1e-8)) << g.nodes()[u].robot << "," << g.nodes()[u].k;
  }
}

INSTANTIATE_TEST_SUITE_P(Solvers, LandmarkSolver, ::testing::Values("gradient_descent", "levenberg_marquardt"));

TEST(Landmarks, SightingsCostNoMessagesAndCorrectARobotWithoutNeighbours) {
  MeasurementSet s = NoiseFreeSetWithLandmarks();
  MeasurementSet without = s;
  without.landmark_rows.clear();
  Drpgo a, b;
  const RunResult with_lm = RunEstimator(a, s);
  const RunResult without_lm = RunEstimator(b, without);
  for (std::size_t k = 0; k < with_lm.steps.size(); ++k) {
    for (const auto& [robot, c] : without_lm.steps[k].sent) {
      EXPECT_EQ(with_lm.steps[k].sent.at(robot).messages, c.messages);
      EXPECT_EQ(with_lm.steps[k].sent.at(robot).numbers, c.numbers);
    }
    // Every robot sees landmarks at every step, so every robot solves.
    EXPECT_EQ(with_lm.steps[k].solves.size(), s.initial.size());
  }
  // Dead reckoning with landmarks but no inter-robot rows: each robot alone, still a solve each.
  s.inter_robot.clear();
  DeadReckoning dr;
  const RunResult d = RunEstimator(dr, s);
  EXPECT_EQ(d.steps.back().solves.size(), s.initial.size());
}

// A misread barcode (MR.CLAM): one bearing off by π. The gate leaves exactly it out, so the
// estimates equal those without it; ungated, it moves the robots.
TEST(Landmarks, GateLeavesOutAFlippedBearingAndOnlyIt) {
  const MeasurementSet clean = NoiseFreeSetWithLandmarks();
  MeasurementSet bad = clean;
  LandmarkRow flipped = bad.landmark_rows[7];
  const SE3& T = clean.truth->at({flipped.observer, flipped.k});
  flipped.z = BearingMeasurement{-std::get<BearingMeasurement>(Sight(MeasurementType::kBearing, T, flipped.p_0l)).tau_ij};
  bad.landmark_rows.insert(bad.landmark_rows.begin() + 8, flipped);
  EXPECT_FALSE(LandmarkGatePasses(flipped, T, 0.5));
  EXPECT_TRUE(LandmarkGatePasses(flipped, T, 0));
  EXPECT_TRUE(LandmarkGatePasses(clean.landmark_rows[7], T, 1e-6));
  DeadReckoningOptions dro;
  DrpgoOptions dpo;
  RpgoOptions rpo;
  dro.landmark_gate = dpo.landmark_gate = rpo.landmark_gate = 0.5;
  auto run = [](auto options, const MeasurementSet& s, long* gated) {
    using Options = decltype(options);
    std::unique_ptr<Estimator> e;
    if constexpr (std::is_same_v<Options, DeadReckoningOptions>) e = std::make_unique<DeadReckoning>(options);
    else if constexpr (std::is_same_v<Options, DrpgoOptions>) e = std::make_unique<Drpgo>(options);
    else e = std::make_unique<Rpgo>(options);
    RunResult r = RunEstimator(*e, s);
    *gated = 0;
    for (const StepOutput& o : r.steps) *gated += o.landmarks_gated;
    return r.estimates;
  };
  auto check = [&](auto gated_options) {
    auto ungated_options = gated_options;
    ungated_options.landmark_gate = 0;
    long n = 0;
    const PoseTable want = run(gated_options, clean, &n);
    EXPECT_EQ(n, 0);
    const PoseTable got = run(gated_options, bad, &n);
    EXPECT_EQ(n, 1);
    const PoseTable ungated = run(ungated_options, bad, &n);
    EXPECT_EQ(n, 0);
    double moved = 0;
    for (const auto& [id, T0] : want) {
      EXPECT_TRUE(got.at(id).IsApprox(T0, 1e-12));
      moved = std::max(moved, (ungated.at(id).translation() - T0.translation()).norm());
    }
    EXPECT_GT(moved, 0.1);
  };
  check(dro);
  check(dpo);
  check(rpo);
  rpo.landmark_gate = 4;
  EXPECT_THROW(rpo.Validate(), UsageError);
}

class IgnoresLandmarks final : public Estimator {
 public:
  std::string Name() const override { return "ignores"; }
  EstimatorTraits Traits() const override { return {}; }
  void Reset(const Priors& priors) override { T_ = priors.T_0i; }
  StepOutput Step(const StepInput&) override {
    StepOutput out;
    out.T_0i = T_;
    return out;
  }

 private:
  std::map<int, SE3> T_;
};

TEST(Landmarks, AnEstimatorThatWouldIgnoreThemRefusesThem) {
  const MeasurementSet s = NoiseFreeSetWithLandmarks();
  IgnoresLandmarks e;
  EXPECT_THROW(RunEstimator(e, s), UsageError);
  MeasurementSet without = s;
  without.landmark_rows.clear();
  without.inter_time.clear();  // a single step: the stub does not propagate
  without.inter_robot.erase(std::remove_if(without.inter_robot.begin(), without.inter_robot.end(),
                                           [](const InterRobotRow& r) { return r.k > 0; }),
                            without.inter_robot.end());
  EXPECT_NO_THROW(RunEstimator(e, without));
}

}  // namespace
}  // namespace mrloc
