#include "estimate/estimators/local_graph.h"

#include "estimate/common/check.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/graph.h"

namespace mrloc {

void LocalGraphOptions::Validate(const char* who) const {
  descent.Validate();
  ValidateLandmarkGate(landmark_gate, who);
}

bool HasMeasurements(const LocalGraph& g) {
  return !g.neighbour_prior.empty() || !g.edges.empty() || !g.landmarks.empty();
}

SolveSummary SolveLocalGraph(const LocalGraph& g, const GradientDescentOptions& options, SE3* T_0i) {
  // Nodes: the grounded node, robot i, then the neighbours in id order (one step: k = 0 for all).
  MeasurementGraph graph;
  graph.AddNode(kGroundedNode);
  graph.AddNode({g.robot, 0});
  std::vector<SE3> x{g.T_0i_prior};
  graph.AddEdge({kGroundedNode, {g.robot, 0}, PoseMeasurement{g.T_0i_prior}, EdgeKind::kPrior});
  for (const auto& [j, T_0j] : g.neighbour_prior) {
    MRLOC_CHECK(j != g.robot, "robot " << j << " is its own neighbour");
    graph.AddNode({j, 0});
    graph.AddEdge({kGroundedNode, {j, 0}, PoseMeasurement{T_0j}, EdgeKind::kPrior});
    x.push_back(T_0j);
  }
  for (const InterRobotRow& r : g.edges) {
    MRLOC_CHECK(graph.HasNode({r.observer, 0}) && graph.HasNode({r.target, 0}), "edge outside the local graph");
    graph.AddEdge({{r.observer, 0}, {r.target, 0}, r.z, EdgeKind::kInterRobot});
  }
  for (const LandmarkRow& r : g.landmarks) {
    MRLOC_CHECK(r.observer == g.robot, "robot " << g.robot << " given robot " << r.observer << "'s sighting");
    graph.AddEdge({{g.robot, 0}, kGroundedNode, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l});
  }
  const GraphCost cost = BuildCost(graph);
  SolveSummary s = MinimizeGradientDescent(cost.cost, &x, options);
  s.robot = g.robot;
  *T_0i = x[0];
  return s;
}

}  // namespace mrloc
