// The measurement graph G(k) (Knuth & Barooah Sec. 2, Fig. 1) grown step by step.
#include <gtest/gtest.h>

#include "common/test_util.h"
#include "estimate/common/error.h"
#include "datasets/io/measurement_io.h"
#include "estimate/graph/graph.h"

namespace mrloc {
namespace {

TEST(MeasurementGraph, GrowsAsSection2) {
  const MeasurementSet set = ReadMeasurementSet(test::TestData("tiny"));
  const auto steps = set.RowsByStep();
  ASSERT_EQ(steps.size(), 3u);
  MeasurementGraph g;
  GrowGraph(set.initial, steps[0], &g);
  // G(0): node 0, (1,0), (2,0); two prior edges and the k = 0 pose edge.
  EXPECT_EQ(g.step(), 0);
  EXPECT_EQ(g.nodes().size(), 3u);
  ASSERT_EQ(g.edges().size(), 3u);
  EXPECT_EQ(g.edges()[0].kind, EdgeKind::kPrior);
  EXPECT_EQ(g.edges()[0].from, kGroundedNode);
  EXPECT_EQ(g.edges()[2].kind, EdgeKind::kInterRobot);
  EXPECT_EQ(TypeOf(g.edges()[2].z), MeasurementType::kPose);

  GrowGraph(set.initial, steps[1], &g);
  GrowGraph(set.initial, steps[2], &g);
  // G(2): 1 + 2·3 nodes; 2 priors + 2·2 inter-time + 5 inter-robot edges.
  EXPECT_EQ(g.step(), 2);
  EXPECT_EQ(g.nodes().size(), 7u);
  EXPECT_EQ(g.edges().size(), 11u);
  int inter_time = 0;
  for (const Edge& e : g.edges()) {
    if (e.kind != EdgeKind::kInterTime) continue;
    ++inter_time;
    EXPECT_EQ(e.from.robot, e.to.robot);
    EXPECT_EQ(e.from.k + 1, e.to.k);
  }
  EXPECT_EQ(inter_time, 4);
  // Edges keep direction: the k = 1 distance row is robot 2 observing robot 1.
  const Edge& d = g.edges()[5];  // after 3 edges of G(0) and 2 inter-time edges of k = 1
  EXPECT_EQ(TypeOf(d.z), MeasurementType::kDistance);
  EXPECT_EQ(d.from, (PoseId{2, 1}));
  EXPECT_EQ(d.to, (PoseId{1, 1}));

  const MeasurementGraph rebuilt = BuildGraph(set, 2);
  EXPECT_EQ(rebuilt.nodes(), g.nodes());
  EXPECT_EQ(rebuilt.edges().size(), g.edges().size());
}

TEST(MeasurementGraph, DeadReckoningValuesFollowEachChain) {
  const MeasurementSet set = ReadMeasurementSet(test::TestData("tiny"));
  const MeasurementGraph g = BuildGraph(set, 2);
  const GraphValues v = DeadReckoningValues(set, g);
  ASSERT_EQ(v.T_0u.size(), g.nodes().size());
  EXPECT_TRUE(v.T_0u[g.IndexOf(kGroundedNode)].IsApprox(SE3::Identity(), 0));
  for (const auto& [id, T] : *set.truth) {
    EXPECT_TRUE(v.T_0u[g.IndexOf(id)].IsApprox(T, 1e-15)) << id.robot << "," << id.k;
  }
}

TEST(MeasurementGraph, RejectsEdgesToMissingNodes) {
  MeasurementGraph g;
  g.AddNode(kGroundedNode);
  EXPECT_THROW(g.AddEdge({kGroundedNode, {1, 0}, PoseMeasurement{}, EdgeKind::kPrior}), InternalError);
  EXPECT_EQ(g.AddNode({1, 0}), 1);
  EXPECT_EQ(g.AddNode({1, 0}), 1);  // idempotent
}

}  // namespace
}  // namespace mrloc
