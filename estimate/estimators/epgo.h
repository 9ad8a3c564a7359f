// `epgo`: centralized Euclidean pose-graph optimization, Knuth & Barooah Sec. 5.1 (eq. 8–9): the
// graph G(k) of rpgo, the cost of epgo_cost.h on unit quaternions, and Levenberg–Marquardt in
// the quaternion's vector part (epgo_levenberg_marquardt.h). Like rpgo it re-solves G(k) at every
// step, warm-started from the step k−1 solution and dead reckoning for the new nodes, and reports
// node (i, k) as robot i's estimate. Every measurement type and landmark sightings (Sec. 8) have
// an error term (epgo_cost.h); P_e is unit or from the covariances (`weighting`).
//
// The paper's Fig. 7–8 compare D-RPGO with D-EPGO (depgo.h); epgo is the centralized solver of
// the same cost, on the same graph as rpgo, for the comparison of Remark 1 on G(k).
#pragma once

#include "estimate/estimator.h"
#include "estimate/graph/epgo_cost.h"
#include "estimate/graph/graph.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"

namespace mrloc {

struct EpgoOptions {
  EpgoSolverOptions solver;  // epsilon, function_tolerance, max_iterations, initial_lambda
  // rad; > 0: leave out landmark sightings whose direction is further than this from the one
  // predicted by the robot's warm start (graph/gate.h); 0: use every sighting, as the paper does
  double landmark_gate = 0;
  // unit: P_e = I, the paper's case; covariance: P_e from each measurement's covariance
  // (epgo_cost.h; every measurement then needs one, formats.md §2.1)
  Weighting weighting = Weighting::kUnit;
  // m and rad per axis: covariance weighting's prior on a robot whose initial pose has none
  double known_prior_sigma = CostOptions{}.known_prior_sigma;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who = "epgo") const;
  void VisitFields(FieldVisitor& v) {
    solver.VisitFields(v);
    v("landmark_gate", landmark_gate);
    v("weighting", weighting);
    v("known_prior_sigma", known_prior_sigma);
  }
  EpgoCostOptions Cost() const { return {weighting, known_prior_sigma}; }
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

 private:
  EpgoOptions options_;
  std::map<int, SE3> initial_;
  std::map<int, Mat6> initial_cov_;
  MeasurementGraph graph_;
  std::vector<QuatPose> values_;  // aligned with graph_.nodes(); the grounded node stays Identity
};

}  // namespace mrloc
