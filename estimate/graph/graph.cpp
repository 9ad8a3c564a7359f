#include "estimate/graph/graph.h"

#include "estimate/common/check.h"

namespace mrloc {

int MeasurementGraph::AddNode(PoseId id) {
  auto [it, inserted] = index_.emplace(id, static_cast<int>(nodes_.size()));
  if (inserted) {
    nodes_.push_back(id);
    if (id.robot != 0) step_ = std::max(step_, id.k);
  }
  return it->second;
}

int MeasurementGraph::IndexOf(PoseId id) const {
  auto it = index_.find(id);
  return it == index_.end() ? -1 : it->second;
}

void MeasurementGraph::AddEdge(Edge e) {
  MRLOC_CHECK(HasNode(e.from), "edge from missing node (" << e.from.robot << "," << e.from.k << ")");
  MRLOC_CHECK(HasNode(e.to), "edge to missing node (" << e.to.robot << "," << e.to.k << ")");
  edges_.push_back(std::move(e));
}

void GrowGraph(const std::map<int, SE3>& initial, const StepRows& rows, MeasurementGraph* graph) {
  const int k = graph->step() + 1;
  if (k == 0) {
    graph->AddNode(kGroundedNode);
    for (const auto& [robot, T_0i] : initial) {
      graph->AddNode({robot, 0});
      graph->AddEdge({kGroundedNode, {robot, 0}, PoseMeasurement{T_0i}, EdgeKind::kPrior});
    }
  } else {
    for (const auto& [robot, T_0i] : initial) graph->AddNode({robot, k});
  }
  for (const InterTimeRow& r : rows.inter_time) {
    MRLOC_CHECK(r.k == k, "inter-time row of step " << r.k << " while growing to " << k);
    graph->AddEdge({{r.robot, k - 1}, {r.robot, k}, PoseMeasurement{r.T_prev_curr},
                    EdgeKind::kInterTime});
  }
  for (const InterRobotRow& r : rows.inter_robot) {
    MRLOC_CHECK(r.k == k, "inter-robot row of step " << r.k << " while growing to " << k);
    graph->AddEdge({{r.observer, k}, {r.target, k}, r.z, EdgeKind::kInterRobot});
  }
  for (const LandmarkRow& r : rows.landmark) {
    MRLOC_CHECK(r.k == k, "landmark row of step " << r.k << " while growing to " << k);
    MRLOC_CHECK(IsPointType(TypeOf(r.z)), "landmark row of type " << ToString(TypeOf(r.z)));
    graph->AddEdge({{r.observer, k}, kGroundedNode, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l});
  }
}

MeasurementGraph BuildGraph(const MeasurementSet& set, int k) {
  const auto steps = set.RowsByStep();
  MRLOC_CHECK(k >= 0 && k < static_cast<int>(steps.size()), "step " << k << " out of range");
  MeasurementGraph g;
  for (int s = 0; s <= k; ++s) GrowGraph(set.initial, steps[s], &g);
  return g;
}

GraphCost BuildCost(const MeasurementGraph& graph) {
  const auto& nodes = graph.nodes();
  std::vector<int> var(nodes.size(), kGroundedIndex);
  int n = 0;
  for (std::size_t u = 0; u < nodes.size(); ++u)
    if (nodes[u].robot != 0) var[u] = n++;
  std::vector<CostEdge> edges;
  edges.reserve(graph.edges().size());
  for (const Edge& e : graph.edges())
    edges.push_back({var[graph.IndexOf(e.from)], var[graph.IndexOf(e.to)], e.z, KnownFrame(e)});
  return {PoseGraphCost(n, std::move(edges)), std::move(var)};
}

GraphValues DeadReckoningValues(const MeasurementSet& set, const MeasurementGraph& graph) {
  // Odometry by (robot, k), then a pass in node order: (i, k-1) precedes (i, k) in every graph
  // GrowGraph builds.
  std::map<PoseId, const SE3*> odometry;
  for (const InterTimeRow& r : set.inter_time) odometry[{r.robot, r.k}] = &r.T_prev_curr;
  GraphValues values;
  values.T_0u.resize(graph.nodes().size());
  for (std::size_t u = 0; u < graph.nodes().size(); ++u) {
    const PoseId id = graph.nodes()[u];
    if (id.robot == 0) continue;  // grounded: Identity
    if (id.k == 0) {
      values.T_0u[u] = set.initial.at(id.robot);
      continue;
    }
    const int prev = graph.IndexOf({id.robot, id.k - 1});
    MRLOC_CHECK(prev >= 0 && static_cast<std::size_t>(prev) < u, "node order");
    auto it = odometry.find(id);
    MRLOC_CHECK(it != odometry.end(), "no odometry for robot " << id.robot << " at " << id.k);
    values.T_0u[u] = values.T_0u[prev] * *it->second;
  }
  return values;
}

}  // namespace mrloc
