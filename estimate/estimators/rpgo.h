// `rpgo`: centralized Riemannian pose-graph optimization (Knuth & Barooah Sec. 3, Alg. 1).
//
// At every step k it solves the whole graph G(k): pose edges from node 0 to every robot's k = 0
// node carrying initial.csv, every inter-time edge and every inter-robot edge up to k, with the
// cost of eq. (3)–(4). It warm-starts from the step k−1 solution, with dead reckoning from it
// for the new nodes, and reports node (i, k) of the step-k solution as robot i's estimate.
// Landmark sightings (Sec. 8) are edges from (i, k) to grounded nodes of known value (I, p_0l).
//
// Cost growth: G(k) has n(k) = r(k+1) nodes and O(r k + m(k)) edges (m: inter-robot rows).
// With the default Levenberg–Marquardt solver a step costs a few sparse Cholesky solves of a
// 6n(k)-square system whose band grows with r, so O(k) per step and O(K²) for a run of K steps.
// With `solver: gradient_descent` (Algorithm 1 as printed) a step needs O(κ(k)) iterations with
// the condition number κ(k) growing like k², i.e. O(k³) per step: only for small graphs.
// With `solver: incremental` (solvers/incremental_chain.h) a step re-eliminates and re-solves
// only the steps the new measurements move by more than the relinearization threshold, so its
// cost does not grow with k: for whole recorded runs (a 4,500-step MR.CLAM dataset). It stops
// on the same ‖grad f‖ ≤ ε, or when no step from the linearization point exceeds the threshold.
// With `solver: certified` (graph/certified_graph.h; SE-Sync, Rosen et al., IJRR 2019) a step
// minimizes SE-Sync's chordal objective F (κ, τ from the weighting, not eq. (3)–(4)) by its
// semidefinite relaxation and certifies the global optimum, or reports that it could not: for
// pose-only sets, from the warm start or init: chordal (SE-Sync's).
#pragma once

#include <optional>
#include <string>

#include "estimate/estimator.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/pcm.h"
#include "estimate/solvers/certified.h"
#include "estimate/solvers/gradient_descent.h"
#include "estimate/solvers/incremental_chain.h"
#include "estimate/solvers/levenberg_marquardt.h"
#include "estimate/solvers/robust.h"

namespace mrloc {

enum class RpgoSolver { kLevenbergMarquardt, kGradientDescent, kIncremental, kCertified };
inline constexpr std::string_view kRpgoSolverNames[] = {"levenberg_marquardt", "gradient_descent",
                                                        "incremental", "certified"};
inline std::span<const std::string_view> EnumNames(RpgoSolver) { return kRpgoSolverNames; }

// Where each step's solve starts: the previous solution with dead reckoning for the new nodes
// (the paper), or the chordal estimate of G(k) (graph/chordal.h: pose edges only).
enum class RpgoInit { kWarm, kChordal };
inline constexpr std::string_view kRpgoInitNames[] = {"warm", "chordal"};
inline std::span<const std::string_view> EnumNames(RpgoInit) { return kRpgoInitNames; }

struct RpgoOptions {
  // levenberg_marquardt | gradient_descent | incremental | certified (above)
  RpgoSolver solver = RpgoSolver::kLevenbergMarquardt;
  double epsilon = 1e-9;        // stop when ‖grad f‖ ≤ ε, for every solver
  // warm: the last solution and dead reckoning (the paper); chordal: every step from the chordal
  // estimate of G(k), for pose-only sets, against the local minima of hard graphs (not incremental)
  RpgoInit init = RpgoInit::kWarm;
  int max_iterations = 0;       // 0: the solver's default (LM 200, GD 100000, incremental 50)
  int pcm_exact_max = 40;  // PCM: exact maximum clique up to this many rows per pair, greedy above
  double alpha = GradientDescentOptions{}.alpha;                 // gradient descent: Armijo α
  double beta = GradientDescentOptions{}.beta;                   // gradient descent: Armijo β
  double sigma = GradientDescentOptions{}.sigma;                 // gradient descent: Armijo σ
  int max_backtracks = GradientDescentOptions{}.max_backtracks;  // gradient descent: halvings
  double initial_lambda = LevenbergMarquardtOptions{}.initial_lambda;  // LM: initial damping
  // incremental: m and rad; relinearize a step whose Gauss–Newton step exceeds this
  double relinearize_threshold = IncrementalOptions{}.relinearize_threshold;
  // incremental: m and rad; back-substitution stops where the steps change by less than this
  double wildfire_threshold = IncrementalOptions{}.wildfire_threshold;
  // rad; > 0: leave out landmark sightings whose direction is further than this from the one
  // predicted by the robot's warm start (graph/gate.h); 0: use every sighting, as the paper does
  double landmark_gate = 0;
  // unit: ½‖r‖², the paper's cost; covariance: each residual whitened by its measurement's
  // covariance (graph.h CostOptions; every measurement then needs one, formats.md §2.1)
  Weighting weighting = Weighting::kUnit;
  // paper: eq. (4), grows with the distance; angle: the tangent-plane angle (unit weighting only:
  // covariance weighting always whitens a bearing in its tangent plane)
  BearingResidual bearing_residual = BearingResidual::kPaper;
  // m and rad per axis: covariance weighting's prior on a robot whose initial pose has no
  // covariance (known, Assumption 1)
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // χ² gate quantile p in (0, 1); 0: off (the paper). Step k's inter-robot and landmark rows are
  // left out when their Mahalanobis distance at the warm start exceeds χ²_d(p) (graph/gate.h),
  // with each robot's marginal covariance in G(k−1) under covariance weighting, propagated by its
  // odometry. Needs every row's covariance
  double chi2_gate = 0;
  // PCM's χ² quantile p in (0, 1); 0: off. Pose rows outside their robot pair's maximum set of
  // pairwise consistent rows are left out of G(k), re-decided every step (graph/pcm.h). Needs
  // the pose and inter-time rows' covariances; a robust loss then acts on the rows PCM kept
  double pcm = 0;
  // outlier rejection: a robust loss on the inter-robot and landmark edges of G(k), re-decided at
  // every step (solvers/robust.h); none by default, the papers' cost. Not with solver: incremental
  RobustOptions robust;
  // certified: δ = this·f/(dn) in λ_min(S) ≥ −δ, so a certificate bounds the relative
  // suboptimality by about this (solvers/certified.h)
  double certificate_tolerance = CertifiedOptions{}.certificate_tolerance;
  int certified_rank = CertifiedOptions{}.rank;  // certified: the staircase's first rank (at least d)
  int certified_max_rank = CertifiedOptions{}.max_rank;  // certified: give up, uncertified, beyond
  // certified: auto | data | curvature, the conjugate gradients' preconditioner (certified.h)
  SyncPreconditioner certified_preconditioner = CertifiedOptions{}.preconditioner;

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("solver", solver);
    v("epsilon", epsilon);
    v("init", init);
    v("max_iterations", max_iterations);
    v("alpha", alpha);
    v("beta", beta);
    v("sigma", sigma);
    v("max_backtracks", max_backtracks);
    v("initial_lambda", initial_lambda);
    v("relinearize_threshold", relinearize_threshold);
    v("wildfire_threshold", wildfire_threshold);
    v("landmark_gate", landmark_gate);
    v("weighting", weighting);
    v("bearing_residual", bearing_residual);
    v("known_prior_sigma", known_prior_sigma);
    v("chi2_gate", chi2_gate);
    v("pcm", pcm);
    v("pcm_exact_max", pcm_exact_max);
    robust.VisitFields(v);
    v("certified_rank", certified_rank);
    v("certified_max_rank", certified_max_rank);
    v("certificate_tolerance", certificate_tolerance);
    v("certified_preconditioner", certified_preconditioner);
  }
  CostOptions Cost() const { return {weighting, bearing_residual, known_prior_sigma}; }
  GradientDescentOptions Gd() const;
  LevenbergMarquardtOptions Lm() const;
  IncrementalOptions Incremental() const;
  CertifiedOptions Certified() const;
};

class Rpgo final : public RegisteredEstimator<Rpgo> {
 public:
  static constexpr std::string_view kName = "rpgo";
  static constexpr std::string_view kDescription =
      "centralized RPGO: re-solve the whole graph G(k) at every step (Sec. 3, Alg. 1)";
  // gives_covariance: with weighting: covariance, H⁻¹ of the weighted G(k) at the solution.
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true, .gives_covariance = true};
  static constexpr bool kRunByDefault = true;
  using Options = RpgoOptions;

  explicit Rpgo(RpgoOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;
  // The graph and values after the last step (for tests and tools).
  const MeasurementGraph& graph() const { return graph_; }
  const std::vector<SE3>& values() const { return values_; }
  // solver: incremental's state (its work in the last step: chain().stats()).
  const IncrementalChain& chain() const { return chain_; }

 private:
  // Each robot's marginal covariance at step k in the cost of G(k) (linearization.h).
  std::map<int, Mat6> Covariances(const GraphCost& cost, int k) const;
  // Step k with solver: certified, after the graph has grown.
  SolveSummary StepCertified();
  // Step k with solver: incremental, after the graph has grown (values_ follow the chain).
  SolveSummary StepIncremental(std::size_t old_edges, const std::map<int, SE3>& warm, StepOutput* out);
  RpgoOptions options_;
  std::map<int, SE3> initial_;
  std::map<int, Mat6> initial_cov_;
  MeasurementGraph graph_;
  std::vector<SE3> values_;  // aligned with graph_.nodes(); the grounded node stays Identity
  IncrementalChain chain_{1};  // solver: incremental; variable v is node v + 1
  std::optional<PairwiseConsistency> pcm_;  // pcm > 0
};

// Solves a measurement graph with the chosen solver and robust loss, values aligned with
// graph.nodes() (the grounded node is fixed). Shared by rpgo and tools. With `robust`, the
// robust solve's weights and rejections, per graph edge.
SolveSummary SolveGraph(const MeasurementGraph& graph, std::vector<SE3>* values,
                        const RpgoOptions& options, RobustResult* robust = nullptr);

}  // namespace mrloc
