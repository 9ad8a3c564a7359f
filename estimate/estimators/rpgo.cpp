#include "estimate/estimators/rpgo.h"

#include <algorithm>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/warm_start_gate.h"
#include "estimate/graph/certified_graph.h"
#include "estimate/graph/chordal.h"
#include "estimate/graph/gate.h"
#include "estimate/graph/linearization.h"
#include "estimate/graph/noise.h"

namespace mrloc {

void RpgoOptions::Validate() const {
  if (max_iterations < 0) throw UsageError("rpgo: max_iterations must be >= 0");
  Gd().Validate();
  Lm().Validate();
  Incremental().Validate();
  ValidateLandmarkGate(landmark_gate, "rpgo");
  if (!(known_prior_sigma > 0)) throw UsageError("rpgo: known_prior_sigma must be > 0");
  robust.Validate("rpgo");
  ValidateChi2Gate(chi2_gate, "rpgo");
  ValidatePcm(pcm, pcm_exact_max, "rpgo");
  if (pcm > 0 && solver == RpgoSolver::kIncremental)
    throw UsageError("rpgo: pcm needs solver levenberg_marquardt or gradient_descent, not incremental");
  if (init == RpgoInit::kChordal && solver == RpgoSolver::kIncremental)
    throw UsageError("rpgo: init chordal needs solver levenberg_marquardt or gradient_descent, not incremental");
  if (robust.Active() && solver == RpgoSolver::kIncremental)
    throw UsageError("rpgo: robust_loss needs solver levenberg_marquardt or gradient_descent, not incremental");
  if (solver == RpgoSolver::kCertified && (robust.Active() || pcm > 0))
    throw UsageError("rpgo: solver certified solves the least-squares objective: no robust_loss, no pcm");
  Certified().Validate();
}

CertifiedOptions RpgoOptions::Certified() const {
  CertifiedOptions o;
  o.rank = certified_rank;
  o.max_rank = certified_max_rank;
  o.certificate_tolerance = certificate_tolerance;
  o.preconditioner = certified_preconditioner;
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

GradientDescentOptions RpgoOptions::Gd() const {
  GradientDescentOptions o;
  o.alpha = alpha;
  o.beta = beta;
  o.sigma = sigma;
  o.max_backtracks = max_backtracks;
  o.epsilon = epsilon;
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

LevenbergMarquardtOptions RpgoOptions::Lm() const {
  LevenbergMarquardtOptions o;
  o.epsilon = epsilon;
  o.initial_lambda = initial_lambda;
  o.exact_hessian_fallback = weighting == Weighting::kUnit;  // levenberg_marquardt.h
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

IncrementalOptions RpgoOptions::Incremental() const {
  IncrementalOptions o;
  o.epsilon = epsilon;
  o.relinearize_threshold = relinearize_threshold;
  o.wildfire_threshold = wildfire_threshold;
  o.exact_hessian_fallback = weighting == Weighting::kUnit;  // as Lm()
  if (max_iterations > 0) o.max_iterations = max_iterations;
  return o;
}

namespace {

// The values of g's variables, taken from values aligned with the graph's nodes.
std::vector<SE3> VariablesOf(const GraphCost& g, const std::vector<SE3>& values) {
  std::vector<SE3> x(g.cost.num_nodes());
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) x[g.variable[u]] = values[u];
  return x;
}

// With `robust` (and options.robust active), the robust solve of the graph's edges `edges`.
SolveSummary SolveCost(const GraphCost& g, std::vector<SE3>* values, const RpgoOptions& options,
                       std::span<const Edge> edges = {}, RobustResult* robust = nullptr) {
  MRLOC_CHECK(options.solver != RpgoSolver::kIncremental, "SolveCost: the incremental solver grows with the graph");
  std::vector<SE3> x = VariablesOf(g, *values);
  auto solve = [&](const PoseGraphCost& cost, std::vector<SE3>* xx, int max_iterations = 0) {
    auto gd = options.Gd();
    auto lm = options.Lm();
    if (max_iterations > 0) gd.max_iterations = lm.max_iterations = max_iterations;
    return options.solver == RpgoSolver::kGradientDescent ? MinimizeGradientDescent(cost, xx, gd)
                                                          : MinimizeLevenbergMarquardt(cost, xx, lm);
  };
  SolveSummary s;
  if (robust) {
    *robust = MinimizeRobust(g.cost, RobustMask(edges, options.robust), &x, options.robust, solve);
    s = robust->summary;
  } else {
    s = solve(g.cost, &x);
  }
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) (*values)[u] = x[g.variable[u]];
  return s;
}

}  // namespace

SolveSummary SolveGraph(const MeasurementGraph& graph, std::vector<SE3>* values,
                        const RpgoOptions& options, RobustResult* robust) {
  MRLOC_CHECK(values->size() == graph.nodes().size(), "values not aligned with the graph");
  return SolveCost(BuildCost(graph, options.Cost()), values, options, graph.edges(), robust);
}

std::map<int, Mat6> Rpgo::Covariances(const GraphCost& g, int k) const {
  return StepCovariances(g, graph_, values_, initial_, k);
}

Rpgo::Rpgo(RpgoOptions options) : options_(std::move(options)) { options_.Validate(); }

void Rpgo::Reset(const Priors& priors) {
  initial_ = priors.T_0i;
  initial_cov_ = priors.cov;
  graph_ = MeasurementGraph();
  values_.clear();
  chain_ = IncrementalChain(static_cast<int>(std::max<std::size_t>(initial_.size(), 1)));
  pcm_.reset();
  if (options_.pcm > 0) pcm_.emplace(options_.pcm, options_.pcm_exact_max);
}

SolveSummary Rpgo::StepCertified() {
  const CostOptions cost = options_.Cost();
  const std::vector<SE3> start = options_.init == RpgoInit::kChordal ? ChordalValues(graph_, cost) : values_;
  CertifiedResult r;
  values_ = SolveGraphCertified(graph_, start, cost, options_.Certified(), &r);
  SolveSummary s;
  s.initial_cost = r.initial_objective;
  s.final_cost = r.objective;
  s.iterations = r.iterations;
  s.linear_iterations = r.inner_iterations;
  s.final_gradient_norm = r.gradient_norm;
  s.termination = r.converged ? Termination::kGradientTolerance : Termination::kMaxIterations;
  s.certificate = SolveSummary::Certificate{r.certified, r.lower_bound, r.suboptimality_bound, r.rank};
  return s;
}

SolveSummary Rpgo::StepIncremental(std::size_t old_edges, const std::map<int, SE3>& warm, StepOutput* out) {
  const int k = graph_.step();
  const int r = chain_.block_nodes();
  const CostOptions cost = options_.Cost();
  const SolveSummary s = AddGraphStep(
      chain_, graph_, old_edges, warm, [&](const Edge& e, int u, int v) { return ToCostEdge(e, u, v, cost); },
      options_.Incremental(), &values_);
  if (options_.weighting == Weighting::kCovariance) {
    const Eigen::MatrixXd P = chain_.NewestInformation().inverse();  // the newest block of H⁻¹
    int i = 0;
    for (const auto& [robot, T] : initial_) {
      out->cov[robot] = XiCovariance(values_[k * r + i + 1], P.block<6, 6>(6 * i, 6 * i));
      ++i;
    }
  }
  return s;
}

StepOutput Rpgo::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == graph_.step() + 1, "step " << in.k << " out of order");
  // Warm start: the previous solution, and dead reckoning from it for the new nodes.
  const auto odometry = OdometryOf(in, initial_);
  std::map<int, SE3> warm;
  for (const auto& [robot, T] : initial_)
    warm[robot] = in.k == 0 ? T : values_[graph_.IndexOf({robot, in.k - 1})] * *odometry.at(robot);
  // Landmark sightings gated against the warm start (graph/gate.h).
  StepOutput out;
  const std::size_t old_nodes = graph_.nodes().size();
  const std::size_t old_edges = graph_.edges().size();
  std::vector<InterRobotRow> kept_robot;
  std::vector<LandmarkRow> kept_landmark;
  const StepRows rows =
      options_.chi2_gate > 0
          ? GateAtWarmStart({options_.chi2_gate, "rpgo", options_.Cost(), &initial_, &initial_cov_}, in, graph_,
                            values_, warm, &kept_robot, &kept_landmark, &out.rejected)
          : in.rows;
  out.landmarks_gated = GrowGatedGraph(
      initial_, rows, [&](int robot) -> const SE3& { return warm.at(robot); }, options_.landmark_gate, &graph_,
      initial_cov_);
  values_.resize(graph_.nodes().size());
  for (std::size_t u = old_nodes; u < graph_.nodes().size(); ++u) {
    const PoseId id = graph_.nodes()[u];
    values_[u] = id.robot == 0 ? SE3::Identity() : warm.at(id.robot);
  }
  // Each robot's estimate: node (i, k) of the step-k solution.
  const auto report_newest = [&] {
    for (const auto& [robot, T] : initial_) out.T_0i[robot] = values_[graph_.IndexOf({robot, in.k})];
  };
  if (options_.solver == RpgoSolver::kIncremental) {
    out.solves.push_back(StepIncremental(old_edges, warm, &out));
    report_newest();
    return out;
  }
  if (options_.solver == RpgoSolver::kCertified) {
    out.solves.push_back(StepCertified());
    report_newest();
    if (options_.weighting == Weighting::kCovariance) out.cov = Covariances(BuildCost(graph_, options_.Cost()), in.k);
    return out;
  }
  if (options_.init == RpgoInit::kChordal) values_ = ChordalValues(graph_, options_.Cost());
  GraphCost cost = BuildCost(graph_, options_.Cost());  // once: the solve and the covariances
  if (pcm_) {
    // PCM (graph/pcm.h): the pose rows outside their pair's maximum consistent set are left out
    // of this solve; a later step may take them back.
    pcm_->AddStep(in.k, OdometryRowsOf(in, initial_), in.rows.inter_robot);
    // Their residuals are scaled by 0, not dropped, so that the edges stay aligned with the graph's
    // (a robust loss then sees them as zero residuals).
    std::vector<CostEdge> edges = cost.cost.edges();
    for (std::size_t e : OutlierEdges(graph_, *pcm_)) {
      edges[e] = ScaledEdge(std::move(edges[e]), 0);
      if (e >= old_edges) out.rejected.push_back(RejectedRowOf(graph_.edges()[e], in.k));
    }
    cost.cost = PoseGraphCost(cost.cost.num_nodes(), std::move(edges));
  }
  if (!options_.robust.Active()) {
    out.solves.push_back(SolveCost(cost, &values_, options_));
  } else {
    // The whole of G(k) is re-decided; the rows of step k that the solve rejects are reported.
    RobustResult robust;
    out.solves.push_back(SolveCost(cost, &values_, options_, graph_.edges(), &robust));
    AppendRejectedRows(graph_.edges(), robust, old_edges, in.k, &out.rejected);
    if (options_.weighting == Weighting::kCovariance) {
      out.cov = Covariances({WeightedCost(cost.cost, robust.weights), cost.variable}, in.k);
    }
  }
  std::sort(out.rejected.begin(), out.rejected.end());
  report_newest();
  if (options_.weighting == Weighting::kCovariance && out.cov.empty()) out.cov = Covariances(cost, in.k);
  return out;
}

}  // namespace mrloc
