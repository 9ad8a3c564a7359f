// Chordal initialization (graph/chordal.h): noise-free graphs recovered exactly, LM from it
// reaching the minimum LM reaches from the truth, the rotations proper, non-pose and
// disconnected graphs refused, and rpgo's init option.
#include <gtest/gtest.h>

#include "common/projection.h"
#include "common/test_util.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/rpgo.h"
#include "estimate/graph/chordal.h"
#include "estimate/graph/project.h"

namespace mrloc {
namespace {

double MaxError(const MeasurementGraph& g, const std::vector<SE3>& values, const PoseTable& truth) {
  double m = 0;
  for (std::size_t i = 0; i < g.nodes().size(); ++i) {
    if (g.nodes()[i].robot == 0) continue;
    const SE3& T = truth.at(g.nodes()[i]);
    m = std::max({m, (values[i].translation() - T.translation()).norm(), SO3::Distance(values[i].rotation(), T.rotation())});
  }
  return m;
}

TEST(Chordal, RecoversANoiseFreeGraphExactly) {
  const MeasurementSet set = test::NoiseFree();
  ASSERT_TRUE(set.truth);
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  EXPECT_LT(MaxError(g, ChordalValues(g), *set.truth), 1e-8);
  // With covariance weighting (the simulator's covariances; the priors known).
  CostOptions w;
  w.weighting = Weighting::kCovariance;
  SimOptions o;
  o.steps = 30;
  o.odom_rot_sigma = o.odom_trans_sigma = o.meas_rot_sigma = o.meas_trans_sigma = 1e-9;  // covariances, ~no noise
  const MeasurementSet s2 = Simulate(o, 4);
  const MeasurementGraph g2 = BuildGraph(s2, s2.LastStep());
  EXPECT_LT(MaxError(g2, ChordalValues(g2, w), *s2.truth), 1e-6);
}

// With noise, LM from the chordal estimate ends where LM from the truth ends, and the chordal
// rotations are rotations.
TEST(Chordal, LevenbergMarquardtFromItReachesTheMinimumFromTheTruth) {
  SimOptions o;
  o.steps = 40;
  const MeasurementSet set = Simulate(o, 9);
  const MeasurementGraph g = BuildGraph(set, set.LastStep());
  std::vector<SE3> chordal = ChordalValues(g);
  for (const SE3& T : chordal) EXPECT_NEAR(T.rotation().matrix().determinant(), 1, 1e-12);
  EXPECT_LT(MaxError(g, chordal, *set.truth), 0.5);  // near the truth, not at it
  std::vector<SE3> from_truth(g.nodes().size());
  for (std::size_t i = 0; i < g.nodes().size(); ++i)
    if (g.nodes()[i].robot != 0) from_truth[i] = set.truth->at(g.nodes()[i]);
  RpgoOptions lm;
  lm.epsilon = 1e-10;
  SolveGraph(g, &chordal, lm);
  SolveGraph(g, &from_truth, lm);
  const GraphCost c = BuildCost(g);
  std::vector<SE3> a, b;
  for (std::size_t i = 0; i < g.nodes().size(); ++i)
    if (g.nodes()[i].robot != 0) a.push_back(chordal[i]), b.push_back(from_truth[i]);
  EXPECT_NEAR(c.cost.Cost(a), c.cost.Cost(b), 1e-9 * c.cost.Cost(b));
  double d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d = std::max(d, (a[i].translation() - b[i].translation()).norm());
  EXPECT_LT(d, 1e-6);
}

TEST(Chordal, RefusesOtherEdgesAndDisconnectedNodes) {
  const MeasurementSet set = test::NoiseFree();
  const MeasurementGraph bearing = BuildGraph(ProjectMeasurementSet(set, MeasurementType::kBearing), set.LastStep());
  EXPECT_NE(test::ErrorOf([&] { ChordalValues(bearing); }).find("covers pose edges only"), std::string::npos);
  // A node with no pose edge to the rest.
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  g.AddNode({1, 0});
  g.AddNode({2, 0});
  Edge prior;
  prior.from = kGroundedNode;
  prior.to = {1, 0};
  prior.kind = EdgeKind::kPrior;
  prior.z = PoseMeasurement{SE3()};
  g.AddEdge(prior);
  EXPECT_NE(test::ErrorOf([&] { ChordalValues(g); }).find("no path of pose edges"), std::string::npos);
}

TEST(Chordal, RpgoWithChordalInitEqualsRpgo) {
  SimOptions o;
  o.steps = 20;
  const MeasurementSet set = Simulate(o, 5);
  RpgoOptions chordal;
  chordal.init = RpgoInit::kChordal;
  chordal.epsilon = RpgoOptions{}.epsilon;
  Rpgo warm_rpgo, chordal_rpgo(chordal);
  const RunResult a = RunEstimator(warm_rpgo, set), b = RunEstimator(chordal_rpgo, set);
  for (const auto& [id, T] : a.estimates) EXPECT_LT((T.translation() - b.estimates.at(id).translation()).norm(), 1e-6);
  chordal.solver = RpgoSolver::kIncremental;
  EXPECT_NE(test::ErrorOf([&] { chordal.Validate(); }).find("init chordal needs"), std::string::npos);
}

}  // namespace
}  // namespace mrloc
