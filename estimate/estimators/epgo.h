// `epgo`: centralized Euclidean pose-graph optimization, Knuth & Barooah Sec. 5.1 (eq. 8–9): the
// graph G(k) of rpgo, the cost of epgo_cost.h on unit quaternions, and Levenberg–Marquardt in
// the quaternion's vector part (epgo_levenberg_marquardt.h). Like rpgo it re-solves G(k) at every
// step, warm-started from the step k−1 solution and dead reckoning for the new nodes, and reports
// node (i, k) as robot i's estimate. Every measurement type and landmark sightings (Sec. 8) have
// an error term (epgo_cost.h); P_e is unit or from the covariances (`weighting`). Outlier
// rejection, as rpgo's and off by default: the χ² gate at the warm start, PCM on pose rows, and a
// robust loss on EPGO's error (docs/estimators.md, "Outlier rejection").
//
// The paper's Fig. 7–8 compare D-RPGO with D-EPGO (depgo.h); epgo is the centralized solver of
// the same cost, on the same graph as rpgo, for the comparison of Remark 1 on G(k).
//
// With `solver: incremental` (solvers/incremental_chain.h, as rpgo's) a step re-eliminates and
// re-solves only the steps that the new measurements move by more than the relinearization
// threshold, so its cost does not grow with k: for whole recorded runs. Not with pcm or a robust loss.
#pragma once

#include <optional>

#include "estimate/estimator.h"
#include "estimate/graph/epgo_cost.h"
#include "estimate/graph/graph.h"
#include "estimate/graph/pcm.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"
#include "estimate/solvers/incremental_chain.h"

namespace mrloc {

enum class EpgoSolver { kLevenbergMarquardt, kIncremental };
inline constexpr std::string_view kEpgoSolverNames[] = {"levenberg_marquardt", "incremental"};
inline std::span<const std::string_view> EnumNames(EpgoSolver) { return kEpgoSolverNames; }

// The options epgo and depgo (depgo.h) share.
struct EpgoSharedOptions {
  EpgoSolverOptions solver;  // epsilon, function_tolerance, max_iterations, initial_lambda
  // rad; > 0: leave out landmark sightings whose direction is further than this from the one
  // predicted by the robot's warm start (graph/gate.h); 0: use every sighting, as the paper does
  double landmark_gate = 0;
  // unit: P_e = I, the paper's case; covariance: P_e from each measurement's covariance
  // (epgo_cost.h; every measurement then needs one, formats.md §2.1)
  Weighting weighting = Weighting::kUnit;
  int pcm_exact_max = 40;  // PCM: exact maximum clique up to this many rows per pair, greedy above
  // m and rad per axis: covariance weighting's prior on a robot whose initial pose has none
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // χ² gate quantile p in (0, 1); 0: off (the paper). epgo: step k's inter-robot and landmark
  // rows are left out when their Mahalanobis distance at the warm start exceeds χ²_d(p), as
  // rpgo's (warm_start_gate.h); depgo: at the priors, as drpgo's. Needs every row's covariance
  double chi2_gate = 0;
  // PCM's χ² quantile p in (0, 1); 0: off. As rpgo's `pcm` (graph/pcm.h) in epgo, as drpgo's in
  // depgo: pose rows outside their robot pair's maximum consistent set are left out. Needs the
  // pose and inter-time rows' covariances
  double pcm = 0;
  // outlier rejection: a robust loss on the inter-robot and landmark edges of each solve
  // (solvers/robust.h, on EPGO's error: epgo_levenberg_marquardt.h); none by default, the paper's
  RobustOptions robust;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who) const;
  void VisitFields(FieldVisitor& v) {
    solver.VisitFields(v);
    v("landmark_gate", landmark_gate);
    v("weighting", weighting);
    v("known_prior_sigma", known_prior_sigma);
    v("chi2_gate", chi2_gate);
    v("pcm", pcm);
    v("pcm_exact_max", pcm_exact_max);
    robust.VisitFields(v);
  }
  EpgoCostOptions Cost() const { return {weighting, known_prior_sigma}; }
};

// epgo's options: the shared ones and its solver's.
struct EpgoOptions : EpgoSharedOptions {
  // config key `solver`. levenberg_marquardt: every step re-solves G(k) (the paper's
  // way); incremental: only what moved (above; epsilon and max_iterations apply, as rounds)
  EpgoSolver method = EpgoSolver::kLevenbergMarquardt;
  // incremental: m and rad; relinearize a step whose Gauss–Newton step exceeds this
  double relinearize_threshold = IncrementalOptions{}.relinearize_threshold;
  // incremental: m and rad; back-substitution stops where the steps change by less than this
  double wildfire_threshold = IncrementalOptions{}.wildfire_threshold;

  // Throws UsageError naming the first bad field.
  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("solver", method);
    EpgoSharedOptions::VisitFields(v);
    v("relinearize_threshold", relinearize_threshold);
    v("wildfire_threshold", wildfire_threshold);
  }
  IncrementalOptions Incremental() const;
};

class Epgo final : public RegisteredEstimator<Epgo> {
 public:
  static constexpr std::string_view kName = "epgo";
  static constexpr std::string_view kDescription =
      "centralized EPGO: quaternion pose-graph optimization of G(k) by Levenberg-Marquardt (Sec. 5.1)";
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true};
  static constexpr bool kRunByDefault = false;
  using Options = EpgoOptions;

  explicit Epgo(EpgoOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;
  const MeasurementGraph& graph() const { return graph_; }
  const std::vector<QuatPose>& values() const { return values_; }
  // solver: incremental's state (its work in the last step: chain().stats()).
  const EpgoIncrementalChain& chain() const { return chain_; }

 private:
  // Step k with solver: incremental, after the graph has grown (values_ follow the chain).
  SolveSummary StepIncremental(std::size_t old_edges, const std::map<int, QuatPose>& warm);

  EpgoOptions options_;
  std::map<int, SE3> initial_;
  std::map<int, Mat6> initial_cov_;
  MeasurementGraph graph_;
  std::vector<QuatPose> values_;  // aligned with graph_.nodes(); the grounded node stays Identity
  std::optional<PairwiseConsistency> pcm_;  // pcm > 0
  EpgoIncrementalChain chain_{1};  // solver: incremental; variable v is node v + 1
};

}  // namespace mrloc
