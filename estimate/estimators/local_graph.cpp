#include "estimate/estimators/local_graph.h"

#include <algorithm>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/linearization.h"

namespace mrloc {

void LocalGraphOptions::Validate(const char* who) const {
  descent.Validate();
  ValidateLandmarkGate(landmark_gate, who);
  if (!(known_prior_sigma > 0)) throw UsageError(std::string(who) + ": known_prior_sigma must be > 0");
  robust.Validate(who);
  ValidateChi2Gate(chi2_gate, who);
}

Mat6 PriorCovariance::Initial(const Priors& priors, int robot, const LocalGraphOptions& o) {
  return InitialCovariance(priors.cov, robot, o.known_prior_sigma);
}

void PriorCovariance::Propagate(const InterTimeRow& odometry, const LocalGraphOptions& o, const char* needed_by) {
  if (!needed_by && !o.NeedsCovariance()) return;
  if (odometry.cov.size() == 0)
    throw InputError(std::string(needed_by ? needed_by : o.CovarianceReason()) + " needs the inter-time rows' covariances, but robot " +
                     std::to_string(odometry.robot) + "'s row at step " + std::to_string(odometry.k) +
                     " has none (docs/formats.md §2.1)");
  P = ComposeCovariance(P, odometry.T_prev_curr, odometry.cov);
}

void RequireCovariances(const StepInput& in, const char* who, const char* why) {
  auto fail = [&](const char* what, long line) {
    throw InputError(std::string(who) + ": " + why + " needs a covariance on every measurement, but " +
                     what + " row of step " + std::to_string(in.k) + (line ? " (line " + std::to_string(line) + ")" : "") +
                     " has none (docs/formats.md §2.1)");
  };
  for (const InterTimeRow& r : in.rows.inter_time)
    if (r.cov.size() == 0) fail("an inter-time", r.source_line);
  for (const InterRobotRow& r : in.rows.inter_robot)
    if (r.cov.size() == 0) fail("an inter-robot", r.source_line);
  for (const LandmarkRow& r : in.rows.landmark)
    if (r.cov.size() == 0) fail("a landmark", r.source_line);
}

// drpgo-cov keeps its prior where a solve brings a bearing's robots closer than this fraction
// of their prior distance (BearingCollapsed, local_graph.h).
constexpr double kBearingCollapse = 0.1;

bool BearingCollapsed(const MeasurementGraph& graph, const std::vector<int>& variable, std::span<const double> weights,
                      std::span<const SE3> x_prior, std::span<const SE3> x, double ratio) {
  MRLOC_CHECK(weights.size() == graph.edges().size() && x_prior.size() == x.size(), "sizes");
  for (std::size_t e = 0; e < graph.edges().size(); ++e) {
    const Edge& edge = graph.edges()[e];
    if (weights[e] <= 0 || edge.kind != EdgeKind::kInterRobot || !std::holds_alternative<BearingMeasurement>(edge.z))
      continue;
    const auto u = static_cast<std::size_t>(variable[static_cast<std::size_t>(graph.IndexOf(edge.from))]);
    const auto v = static_cast<std::size_t>(variable[static_cast<std::size_t>(graph.IndexOf(edge.to))]);
    const double before = (x_prior[v].translation() - x_prior[u].translation()).norm();
    const double after = (x[v].translation() - x[u].translation()).norm();
    if (after < ratio * before) return true;
  }
  return false;
}

bool HasMeasurements(const LocalGraph& g) {
  return !g.neighbour_prior.empty() || !g.edges.empty() || !g.landmarks.empty();
}

SolveSummary SolveLocalGraph(const LocalGraph& g, const LocalGraphOptions& options, SE3* T_0i,
                             const EpgoSolverOptions* euclidean, std::vector<RejectedRow>* rejected,
                             std::optional<Mat6>* retained_cov) {
  // Nodes: the grounded node, robot i, then the neighbours in id order (one step: k = 0 for all).
  MeasurementGraph graph;
  graph.AddNode(kGroundedNode);
  graph.AddNode({g.robot, 0});
  std::vector<SE3> x{g.T_0i_prior};
  const bool weighted = options.Weighted();
  // A prior edge carries its covariance only when weighted (the unweighted cost ignores it).
  auto prior_edge = [&](int robot, const SE3& T, const Mat6& P) {
    graph.AddEdge({kGroundedNode, {robot, 0}, PoseMeasurement{T}, EdgeKind::kPrior, 0, Vec3::Zero(),
                   weighted ? Covariance(P) : Covariance()});
  };
  prior_edge(g.robot, g.T_0i_prior, g.prior_cov);
  for (const auto& [j, T_0j] : g.neighbour_prior) {
    MRLOC_CHECK(j != g.robot, "robot " << j << " is its own neighbour");
    MRLOC_CHECK(!weighted || g.neighbour_cov.count(j), "no covariance of robot " << j << "'s prior");
    graph.AddNode({j, 0});
    prior_edge(j, T_0j, weighted ? g.neighbour_cov.at(j) : Mat6::Zero());
    x.push_back(T_0j);
  }
  // The χ² gate at the priors (graph/gate.h), before the solve.
  std::vector<RejectedRow> gated;
  auto pose_of = [&](int robot) -> const SE3& { return robot == g.robot ? g.T_0i_prior : g.neighbour_prior.at(robot); };
  auto cov_of = [&](int robot) -> Mat6 { return robot == g.robot ? g.prior_cov : g.neighbour_cov.at(robot); };
  MRLOC_CHECK(options.chi2_gate <= 0 || g.neighbour_cov.size() == g.neighbour_prior.size(),
              "the chi2 gate needs the priors' covariances");
  auto add = [&](Edge e, int target) {
    if (options.chi2_gate > 0) {
      const bool landmark = e.kind == EdgeKind::kLandmark;
      const SE3 T_v = landmark ? KnownFrame(e) : pose_of(target);
      const Mat6 P_v = landmark ? Mat6(Mat6::Zero()) : cov_of(target);
      if (!Chi2GatePasses(e, pose_of(e.from.robot), cov_of(e.from.robot), T_v, P_v, options.chi2_gate)) {
        gated.push_back(RejectedRowOf(e, g.k));
        return;
      }
    }
    graph.AddEdge(std::move(e));
  };
  for (const InterRobotRow& r : g.edges) {
    MRLOC_CHECK(graph.HasNode({r.observer, 0}) && graph.HasNode({r.target, 0}), "edge outside the local graph");
    add({{r.observer, 0}, {r.target, 0}, r.z, EdgeKind::kInterRobot, 0, Vec3::Zero(), r.cov, r.source_line}, r.target);
  }
  for (const LandmarkRow& r : g.landmarks) {
    MRLOC_CHECK(r.observer == g.robot, "robot " << g.robot << " given robot " << r.observer << "'s sighting");
    add({{g.robot, 0}, kGroundedNode, r.z, EdgeKind::kLandmark, r.landmark, r.p_0l, r.cov, r.source_line}, 0);
  }
  if (rejected) rejected->insert(rejected->end(), gated.begin(), gated.end());
  MRLOC_CHECK(!(euclidean && retained_cov), "a retained covariance from EPGO's local solve");
  if (euclidean) {  // D-EPGO: the same graph, EPGO's cost and solver (Sec. 6.3)
    EpgoGraphCost ec = BuildEpgoCost(graph, {options.weighting, options.known_prior_sigma});
    std::vector<QuatPose> xq;
    for (const SE3& T : x) xq.push_back(QuatPose::FromSE3(T));
    SolveSummary s;
    if (options.robust.Active()) {
      const RobustResult r =
          MinimizeRobustEpgo(ec.cost, RobustMask(graph.edges(), options.robust), &xq, options.robust, *euclidean);
      s = r.summary;
      if (rejected) AppendRejectedRows(graph.edges(), r, 0, g.k, rejected);
    } else {
      s = MinimizeEpgo(&ec.cost, &xq, *euclidean);
    }
    if (rejected) std::sort(rejected->begin(), rejected->end());
    s.robot = g.robot;
    *T_0i = xq[0].ToSE3();
    return s;
  }
  const GraphCost cost = BuildCost(graph, options.Cost());
  const bool lm = options.local_solver != LocalSolver::kGradientDescent;
  LevenbergMarquardtOptions lmo;
  lmo.epsilon = options.descent.epsilon;
  lmo.exact_hessian_fallback = options.weighting == Weighting::kUnit;  // levenberg_marquardt.h
  lmo.second_order = options.weighting == Weighting::kUnit;         // as the fallback: whitened residuals are O(1)
  auto solve = [&](const PoseGraphCost& c, std::vector<SE3>* xx, int max_iterations = 0) {
    LevenbergMarquardtOptions capped_lm = lmo;
    auto gd = options.descent;
    if (max_iterations > 0) capped_lm.max_iterations = gd.max_iterations = max_iterations;
    return lm ? MinimizeLevenbergMarquardt(c, xx, capped_lm) : MinimizeGradientDescent(c, xx, gd);
  };
  SolveSummary s;
  std::vector<double> weights(graph.edges().size(), 1.0);
  const std::vector<SE3> x_prior = retained_cov ? x : std::vector<SE3>{};
  if (options.robust.Active()) {
    const RobustResult r = MinimizeRobust(cost.cost, RobustMask(graph.edges(), options.robust), &x, options.robust, solve);
    s = r.summary;
    weights = r.weights;
    if (rejected) AppendRejectedRows(graph.edges(), r, 0, g.k, rejected);
  } else {
    s = solve(cost.cost, &x);
  }
  if (retained_cov) {
    // drpgo-cov: the priors' errors may be correlated in any way (the robots have exchanged
    // before), the rows of step k are independent of them (linearization.h).
    const PoseGraphCost kept = WeightedCost(cost.cost, weights);
    std::vector<int> group;
    for (std::size_t e = 0; e < graph.edges().size(); ++e)
      if (weights[e] > 0) group.push_back(graph.edges()[e].kind == EdgeKind::kPrior ? graph.edges()[e].to.robot : -1);
    if (BearingCollapsed(graph, cost.variable, weights, x_prior, x, kBearingCollapse))
      retained_cov->reset();
    else
      *retained_cov = CiMarginalCovariance(kept, x, cost.variable[graph.IndexOf({g.robot, 0})], group);
  }
  if (rejected) std::sort(rejected->begin(), rejected->end());
  s.robot = g.robot;
  *T_0i = x[0];
  return s;
}

}  // namespace mrloc
