#include "estimate/estimators/local_graph.h"

#include "estimate/common/check.h"
#include "estimate/graph/cost.h"

namespace mrloc {

bool HasMeasurements(const LocalGraph& g) {
  return !g.neighbour_prior.empty() || !g.edges.empty() || !g.landmarks.empty();
}

SolveSummary SolveLocalGraph(const LocalGraph& g, const GradientDescentOptions& options, SE3* T_0i) {
  // Variables: 0 = robot i, then the neighbours in id order.
  std::map<int, int> var{{g.robot, 0}};
  std::vector<SE3> x{g.T_0i_prior};
  std::vector<CostEdge> edges{{kGroundedIndex, 0, PoseMeasurement{g.T_0i_prior}}};
  for (const auto& [j, T_0j] : g.neighbour_prior) {
    MRLOC_CHECK(j != g.robot, "robot " << j << " is its own neighbour");
    var[j] = static_cast<int>(x.size());
    edges.push_back({kGroundedIndex, var[j], PoseMeasurement{T_0j}});
    x.push_back(T_0j);
  }
  for (const InterRobotRow& r : g.edges) {
    MRLOC_CHECK(var.count(r.observer) && var.count(r.target), "edge outside the local graph");
    edges.push_back({var.at(r.observer), var.at(r.target), r.z});
  }
  for (const LandmarkRow& r : g.landmarks) {
    MRLOC_CHECK(r.observer == g.robot, "robot " << g.robot << " given robot " << r.observer << "'s sighting");
    edges.push_back({0, kGroundedIndex, r.z, SE3(SO3(), r.p_0l)});
  }
  const PoseGraphCost cost(static_cast<int>(x.size()), std::move(edges));
  SolveSummary s = MinimizeGradientDescent(cost, &x, options);
  s.robot = g.robot;
  *T_0i = x[0];
  return s;
}

}  // namespace mrloc
