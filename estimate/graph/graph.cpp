#include "estimate/graph/graph.h"

#include "estimate/graph/gate.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"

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

void GrowGraph(const std::map<int, SE3>& initial, const StepRows& rows, MeasurementGraph* graph,
               const std::map<int, Mat6>& initial_cov) {
  const int k = graph->step() + 1;
  if (k == 0) {
    graph->AddNode(kGroundedNode);
    for (const auto& [robot, T_0i] : initial) {
      graph->AddNode({robot, 0});
      const auto cov = initial_cov.find(robot);
      graph->AddEdge({kGroundedNode, {robot, 0}, PoseMeasurement{T_0i}, EdgeKind::kPrior, 0, Vec3::Zero(),
                      cov == initial_cov.end() ? Covariance() : Covariance(cov->second)});
    }
  } else {
    for (const auto& [robot, T_0i] : initial) graph->AddNode({robot, k});
  }
  for (const InterTimeRow& r : rows.inter_time) {
    MRLOC_CHECK(r.k == k, "inter-time row of step " << r.k << " while growing to " << k);
    graph->AddEdge({{r.robot, k - 1}, {r.robot, k}, PoseMeasurement{r.T_prev_curr}, EdgeKind::kInterTime, 0,
                    Vec3::Zero(), r.cov});
  }
  for (const InterRobotRow& r : rows.inter_robot) {
    MRLOC_CHECK(r.k == k, "inter-robot row of step " << r.k << " while growing to " << k);
    graph->AddEdge({{r.observer, k}, {r.target, k}, r.z, EdgeKind::kInterRobot, 0, Vec3::Zero(), r.cov,
                    r.source_line});
  }
  for (const LandmarkRow& r : rows.landmark) {
    MRLOC_CHECK(r.k == k, "landmark row of step " << r.k << " while growing to " << k);
    MRLOC_CHECK(IsPointType(TypeOf(r.z)), "landmark row of type " << ToString(TypeOf(r.z)));
    graph->AddEdge({{r.observer, k}, kGroundedNode, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l, r.cov,
                    r.source_line});
  }
}

long GrowGatedGraph(const std::map<int, SE3>& initial, const StepRows& rows, const std::function<const SE3&(int)>& warm,
                    double gate, MeasurementGraph* graph, const std::map<int, Mat6>& initial_cov) {
  std::vector<LandmarkRow> kept;
  const long left_out = GateLandmarks(rows.landmark, warm, gate, &kept);
  StepRows gated = rows;
  gated.landmark = kept;
  GrowGraph(initial, gated, graph, initial_cov);
  return left_out;
}

MeasurementGraph BuildGraph(const MeasurementSet& set, int k) {
  const auto steps = set.RowsByStep();
  MRLOC_CHECK(k >= 0 && k < static_cast<int>(steps.size()), "step " << k << " out of range");
  MeasurementGraph g;
  for (int s = 0; s <= k; ++s) GrowGraph(set.initial, steps[s], &g, set.initial_cov);
  return g;
}

std::string_view ToString(EdgeKind k) {
  switch (k) {
    case EdgeKind::kPrior: return "prior";
    case EdgeKind::kInterTime: return "inter-time";
    case EdgeKind::kInterRobot: return "inter-robot";
    case EdgeKind::kLandmark: return "landmark";
  }
  return "?";
}

Covariance WeightingCovariance(const Edge& e, const CostOptions& o) {
  if (e.cov.size() > 0) return e.cov;
  if (e.kind != EdgeKind::kPrior)
    throw InputError("weighting: covariance needs a covariance on every measurement, but the " +
                     std::string(ToString(e.kind)) + " " + std::string(ToString(TypeOf(e.z))) + " row of robot " +
                     std::to_string(e.from.robot) + " at step " + std::to_string(e.from.k) +
                     " has none (docs/formats.md §2.1)");
  return Covariance::Identity(6, 6) * (o.known_prior_sigma * o.known_prior_sigma);
}

namespace {

// W for an edge under covariance weighting (graph.h).
Covariance Whitening(const Edge& e, const CostOptions& o) {
  const Covariance L = SqrtInformation(WeightingCovariance(e, o));
  if (const auto* pose = std::get_if<PoseMeasurement>(&e.z))
    return Covariance(L * RotationBlockDiag(pose->T_ij.rotation().matrix().transpose()));
  return L;
}

}  // namespace

GraphCost BuildCost(const MeasurementGraph& graph, const CostOptions& options) {
  const auto& nodes = graph.nodes();
  std::vector<int> var(nodes.size(), kGroundedIndex);
  int n = 0;
  for (std::size_t u = 0; u < nodes.size(); ++u)
    if (nodes[u].robot != 0) var[u] = n++;
  std::vector<CostEdge> edges;
  edges.reserve(graph.edges().size());
  for (const Edge& e : graph.edges())
    edges.push_back(ToCostEdge(e, var[graph.IndexOf(e.from)], var[graph.IndexOf(e.to)], options));
  return {PoseGraphCost(n, std::move(edges)), std::move(var)};
}

CostEdge ToCostEdge(const Edge& e, int u, int v, const CostOptions& options) {
  const bool weighted = options.weighting == Weighting::kCovariance;
  CostEdge c{u, v, e.z, KnownFrame(e)};
  c.bearing = weighted ? BearingResidual::kAngle : options.bearing;
  if (weighted) c.whiten = Whitening(e, options);
  return c;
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
