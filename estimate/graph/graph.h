// The measurement graph G(k) of Knuth & Barooah Sec. 2: nodes are (robot, k') for k' <= k plus
// the grounded node 0; directed, labelled edges are measurements. Plain data: the node values
// live apart from the graph (GraphValues), so that estimators and costs share one graph type.
#pragma once

#include <functional>

#include <vector>

#include "estimate/graph/cost.h"
#include "estimate/graph/measurement_set.h"

namespace mrloc {

enum class EdgeKind {
  kPrior,       // (0, i(0)): the pose from initial.csv (Assumption 1)
  kInterTime,   // (i(k-1), i(k)): odometry
  kInterRobot,  // (i(k), j(k)): robot i measured robot j
  kLandmark,    // (i(k), ℓ): robot i measured landmark ℓ, a grounded node of known value (Sec. 8)
};

// "prior", "inter-time", "inter-robot", "landmark" (for messages).
std::string_view ToString(EdgeKind kind);

// Edge e ▷ (from, to) carrying measurement z of frame `to` relative to frame `from`. A landmark
// edge goes to the grounded node, read as the known frame (I, p_0l): the landmark is not a
// variable, so it needs no node of its own.
struct Edge {
  PoseId from;
  PoseId to;
  Measurement z;
  EdgeKind kind = EdgeKind::kInterRobot;
  int landmark = 0;           // kLandmark: the landmark's id
  Vec3 p_0l = Vec3::Zero();   // kLandmark: its known position in frame 0
  Covariance cov{};           // z's covariance (noise.h); empty: none given
  long line = 0;              // kInterRobot, kLandmark: the row's line in its file (source_line)
};

// The value of the `to` end of e when it is a known frame: (I, p_0l) for a landmark edge,
// Identity for the grounded node.
inline SE3 KnownFrame(const Edge& e) {
  return e.kind == EdgeKind::kLandmark ? SE3(SO3(), e.p_0l) : SE3::Identity();
}

class MeasurementGraph {
 public:
  // Adds a node; returns its index. Adding an existing node returns the existing index.
  int AddNode(PoseId id);
  // Index of a node, or -1.
  int IndexOf(PoseId id) const;
  bool HasNode(PoseId id) const { return IndexOf(id) >= 0; }
  // Both end nodes must exist (CHECK).
  void AddEdge(Edge e);

  const std::vector<PoseId>& nodes() const { return nodes_; }
  const std::vector<Edge>& edges() const { return edges_; }
  // The step of the newest nodes; -1 for an empty graph.
  int step() const { return step_; }

 private:
  std::vector<PoseId> nodes_;
  std::map<PoseId, int> index_;
  std::vector<Edge> edges_;
  int step_ = -1;
};

// Grows G(k-1) into G(k) (k = graph.step() + 1): at k = 0 the grounded node, every robot's node
// (i, 0) and its prior edge; at every k the inter-time edges into (i, k) and the inter-robot
// edges of step k, and its landmark edges. `initial` lists the robots and their k = 0 priors,
// `initial_cov` the priors' covariances where given; `rows` are step k's rows. Every edge
// carries its row's covariance.
void GrowGraph(const std::map<int, SE3>& initial, const StepRows& rows, MeasurementGraph* graph,
               const std::map<int, Mat6>& initial_cov = {});

// GrowGraph for a centralized estimator's step k (rpgo, epgo): step k's landmark sightings are
// first gated against each robot's warm start warm(robot) (gate.h; `gate` 0: none). Returns how
// many sightings were left out.
long GrowGatedGraph(const std::map<int, SE3>& initial, const StepRows& rows, const std::function<const SE3&(int)>& warm,
                    double gate, MeasurementGraph* graph, const std::map<int, Mat6>& initial_cov);
// G(k) built from scratch.
MeasurementGraph BuildGraph(const MeasurementSet& set, int k);

// The cost of eq. (3)–(4) over a graph: the variables are every node but the grounded one, in
// node order; each edge becomes a CostEdge, with a known-frame end (KnownFrame) where it meets
// the grounded node or a landmark. The one place a cost is built from a graph (rpgo, local
// graphs).
struct GraphCost {
  PoseGraphCost cost;
  std::vector<int> variable;  // node index → variable index, kGroundedIndex for the grounded node
};

// How BuildCost weights the edges; the defaults are the papers' cost.
struct CostOptions {
  Weighting weighting = Weighting::kUnit;
  // With kUnit; with kCovariance a bearing is always whitened in its tangent plane (the angle
  // form), since the paper's 3-entry residual has a singular covariance.
  BearingResidual bearing = BearingResidual::kPaper;
  // kCovariance: the standard deviation (m, rad per axis) of a prior edge without a covariance,
  // i.e. a pose known exactly (Assumption 1) up to this.
  double known_prior_sigma = 1e-6;
};
// The covariance an edge is weighted with: its own, or known_prior_sigma²·I for a prior without
// one; an InputError naming the edge for any other edge without one.
Covariance WeightingCovariance(const Edge& e, const CostOptions& options);

// With kCovariance, every edge but a prior must carry a covariance: an InputError otherwise.
// The whitening of an edge is W = L·A⁻¹ with LᵀL = Σ⁻¹ and r ≈ −Aξ at the truth: A = diag(R̂, I)
// for a pose (r_t = −R̂ρ, r_R = −φ), A = I for the other types (the bearing's tangent form).
GraphCost BuildCost(const MeasurementGraph& graph, const CostOptions& options = {});
// One edge of BuildCost's cost, its ends already mapped to variables u and v (kGroundedIndex for
// a known frame): for costs grown an edge at a time (rpgo's incremental solver).
CostEdge ToCostEdge(const Edge& e, int u, int v, const CostOptions& options = {});

// Values T_0u of every node of a graph, aligned with graph.nodes(); the grounded node is Identity.
struct GraphValues {
  std::vector<SE3> T_0u;
};

// Dead-reckoning values for the nodes of `graph` (composition along each robot's chain).
GraphValues DeadReckoningValues(const MeasurementSet& set, const MeasurementGraph& graph);

}  // namespace mrloc
