#include "estimate/estimators/epgo.h"

#include <algorithm>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/warm_start_gate.h"
#include "estimate/graph/gate.h"

namespace mrloc {

void EpgoSharedOptions::Validate(const char* who) const {
  solver.Validate(who);
  ValidateLandmarkGate(landmark_gate, who);
  if (!(known_prior_sigma > 0)) throw UsageError(std::string(who) + ": known_prior_sigma must be > 0");
  ValidateChi2Gate(chi2_gate, who);
  ValidatePcm(pcm, pcm_exact_max, who);
  robust.Validate(who);
}

void EpgoOptions::Validate() const {
  EpgoSharedOptions::Validate("epgo");
  if (method == EpgoSolver::kIncremental) {
    Incremental().Validate();
    if (pcm > 0) throw UsageError("epgo: pcm needs solver levenberg_marquardt, not incremental");
    if (robust.Active()) throw UsageError("epgo: robust_loss needs solver levenberg_marquardt, not incremental");
  }
}

IncrementalOptions EpgoOptions::Incremental() const {
  IncrementalOptions o;
  o.epsilon = solver.epsilon;
  o.max_iterations = solver.max_iterations;
  o.function_tolerance = solver.function_tolerance;  // the stops of epgo's LM
  o.relinearize_threshold = relinearize_threshold;
  o.wildfire_threshold = wildfire_threshold;
  o.exact_hessian_fallback = false;  // EPGO's LM is Gauss–Newton on JᵀJ (incremental_chain.h)
  return o;
}

Epgo::Epgo(EpgoOptions options) : options_(std::move(options)) { options_.Validate(); }

void Epgo::Reset(const Priors& priors) {
  initial_ = priors.T_0i;
  initial_cov_ = priors.cov;
  graph_ = MeasurementGraph();
  values_.clear();
  chain_ = EpgoIncrementalChain(static_cast<int>(std::max<std::size_t>(initial_.size(), 1)));
  pcm_.reset();
  if (options_.pcm > 0) pcm_.emplace(options_.pcm, options_.pcm_exact_max);
}

SolveSummary Epgo::StepIncremental(std::size_t old_edges, const std::map<int, QuatPose>& warm) {
  const EpgoCostOptions cost = options_.Cost();
  return AddGraphStep(
      chain_, graph_, old_edges, warm, [&](const Edge& e, int u, int v) { return ToEpgoEdge(e, u, v, cost); },
      options_.Incremental(), &values_);
}

StepOutput Epgo::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == graph_.step() + 1, "step " << in.k << " out of order");
  // Warm start: the previous solution, composed with odometry for the new nodes, keeping each
  // chain's quaternion signs continuous.
  const auto odometry = OdometryOf(in, initial_);
  std::map<int, QuatPose> warm;
  for (const auto& [robot, T] : initial_)
    warm[robot] = in.k == 0 ? QuatPose::FromSE3(T)
                            : Compose(values_[graph_.IndexOf({robot, in.k - 1})], *odometry.at(robot));
  StepOutput out;
  std::map<int, SE3> warm_se3;
  for (const auto& [robot, x] : warm) warm_se3[robot] = x.ToSE3();
  const std::size_t old_nodes = graph_.nodes().size();
  const std::size_t old_edges = graph_.edges().size();
  // The χ² gate at the warm start, with rpgo's covariances of G(k−1) at epgo's estimate.
  std::vector<InterRobotRow> kept_robot;
  std::vector<LandmarkRow> kept_landmark;
  StepRows rows = in.rows;
  if (options_.chi2_gate > 0) {
    std::vector<SE3> values_se3;
    for (const QuatPose& x : values_) values_se3.push_back(x.ToSE3());
    const CostOptions cost{Weighting::kCovariance, BearingResidual::kAngle, options_.known_prior_sigma};
    rows = GateAtWarmStart({options_.chi2_gate, "epgo", cost, &initial_, &initial_cov_}, in, graph_, values_se3,
                           warm_se3, &kept_robot, &kept_landmark, &out.rejected);
  }
  out.landmarks_gated = GrowGatedGraph(
      initial_, rows, [&](int robot) -> const SE3& { return warm_se3.at(robot); }, options_.landmark_gate, &graph_,
      initial_cov_);
  values_.resize(graph_.nodes().size());
  for (std::size_t u = old_nodes; u < graph_.nodes().size(); ++u) {
    const PoseId id = graph_.nodes()[u];
    values_[u] = id.robot == 0 ? QuatPose{} : warm.at(id.robot);
  }
  const auto report_newest = [&] {
    for (const auto& [robot, T] : initial_) out.T_0i[robot] = values_[graph_.IndexOf({robot, in.k})].ToSE3();
  };
  if (options_.method == EpgoSolver::kIncremental) {
    out.solves.push_back(StepIncremental(old_edges, warm));
    report_newest();
    return out;
  }
  EpgoGraphCost g = BuildEpgoCost(graph_, options_.Cost());
  if (pcm_) {  // as rpgo's: the rows PCM leaves out get a zero error, the edges staying aligned
    pcm_->AddStep(in.k, OdometryRowsOf(in, initial_), in.rows.inter_robot);
    std::vector<EpgoEdge> edges = g.cost.edges();
    for (std::size_t e : OutlierEdges(graph_, *pcm_)) {
      edges[e] = ScaledEpgoEdge(std::move(edges[e]), 0);
      if (e >= old_edges) out.rejected.push_back(RejectedRowOf(graph_.edges()[e], in.k));
    }
    g.cost = EpgoCost(g.cost.num_nodes(), std::move(edges));
  }
  std::vector<QuatPose> x(g.cost.num_nodes());
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) x[g.variable[u]] = values_[u];
  if (!options_.robust.Active()) {
    out.solves.push_back(MinimizeEpgo(&g.cost, &x, options_.solver));
  } else {  // the whole of G(k) re-decided; step k's rows that the solve rejects are reported
    const RobustResult robust =
        MinimizeRobustEpgo(g.cost, RobustMask(graph_.edges(), options_.robust), &x, options_.robust, options_.solver);
    out.solves.push_back(robust.summary);
    AppendRejectedRows(graph_.edges(), robust, old_edges, in.k, &out.rejected);
  }
  std::sort(out.rejected.begin(), out.rejected.end());
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) values_[u] = x[g.variable[u]];
  report_newest();
  return out;
}

}  // namespace mrloc
