#include "estimate/estimators/rpgo.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/gate.h"

namespace mrloc {

void RpgoOptions::Validate() const {
  if (solver != "levenberg_marquardt" && solver != "gradient_descent") {
    throw UsageError("rpgo: solver must be levenberg_marquardt or gradient_descent, not '" +
                     solver + "'");
  }
  if (max_iterations < 0) throw UsageError("rpgo: max_iterations must be >= 0");
  Gd().Validate();
  Lm().Validate();
  ValidateLandmarkGate(landmark_gate, "rpgo");
}

GradientDescentOptions RpgoOptions::Gd() const {
  GradientDescentOptions o = descent;
  o.epsilon = epsilon;
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

LevenbergMarquardtOptions RpgoOptions::Lm() const {
  LevenbergMarquardtOptions o;
  o.epsilon = epsilon;
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

SolveSummary SolveGraph(const MeasurementGraph& graph, std::vector<SE3>* values,
                        const RpgoOptions& options) {
  const auto& nodes = graph.nodes();
  MRLOC_CHECK(values->size() == nodes.size(), "values not aligned with the graph");
  // Variables: every node but the grounded one, in node order.
  std::vector<int> var(nodes.size(), kGroundedIndex);
  std::vector<SE3> x;
  x.reserve(nodes.size());
  for (std::size_t u = 0; u < nodes.size(); ++u) {
    if (nodes[u].robot == 0) continue;
    var[u] = static_cast<int>(x.size());
    x.push_back((*values)[u]);
  }
  std::vector<CostEdge> edges;
  edges.reserve(graph.edges().size());
  for (const Edge& e : graph.edges()) {
    edges.push_back({var[graph.IndexOf(e.from)], var[graph.IndexOf(e.to)], e.z, KnownFrame(e)});
  }
  const PoseGraphCost cost(static_cast<int>(x.size()), std::move(edges));
  const SolveSummary s = options.solver == "gradient_descent"
                             ? MinimizeGradientDescent(cost, &x, options.Gd())
                             : MinimizeLevenbergMarquardt(cost, &x, options.Lm());
  for (std::size_t u = 0; u < nodes.size(); ++u) {
    if (var[u] != kGroundedIndex) (*values)[u] = x[var[u]];
  }
  return s;
}

Rpgo::Rpgo(RpgoOptions options) : options_(std::move(options)) { options_.Validate(); }

void Rpgo::Reset(const std::map<int, SE3>& initial) {
  initial_ = initial;
  graph_ = MeasurementGraph();
  values_.clear();
}

StepOutput Rpgo::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == graph_.step() + 1, "step " << in.k << " out of order");
  // Warm start: the previous solution, and dead reckoning from it for the new nodes.
  std::map<int, const SE3*> odometry;
  for (const InterTimeRow& r : in.rows.inter_time) odometry[r.robot] = &r.T_prev_curr;
  std::map<int, SE3> warm;
  for (const auto& [robot, T] : initial_) {
    if (in.k == 0) {
      warm[robot] = T;
    } else {
      auto it = odometry.find(robot);
      MRLOC_CHECK(it != odometry.end(), "no odometry for robot " << robot << " at " << in.k);
      warm[robot] = values_[graph_.IndexOf({robot, in.k - 1})] * *it->second;
    }
  }
  // Landmark sightings gated against the warm start (graph/gate.h).
  StepOutput out;
  std::vector<LandmarkRow> kept;
  for (const LandmarkRow& r : in.rows.landmark) {
    MRLOC_CHECK(warm.count(r.observer), "unknown robot " << r.observer);
    if (LandmarkGatePasses(r, warm.at(r.observer), options_.landmark_gate)) kept.push_back(r);
    else ++out.landmarks_gated;
  }
  StepRows rows = in.rows;
  rows.landmark = kept;
  const std::size_t old_nodes = graph_.nodes().size();
  GrowGraph(initial_, rows, &graph_);
  values_.resize(graph_.nodes().size());
  for (std::size_t u = old_nodes; u < graph_.nodes().size(); ++u) {
    const PoseId id = graph_.nodes()[u];
    values_[u] = id.robot == 0 ? SE3::Identity() : warm.at(id.robot);
  }
  out.solves.push_back(SolveGraph(graph_, &values_, options_));
  for (const auto& [robot, T] : initial_) {
    out.T_0i[robot] = values_[graph_.IndexOf({robot, in.k})];
  }
  return out;
}

}  // namespace mrloc
