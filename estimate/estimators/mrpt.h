// `mrpt`: MRPT's graph-SLAM Levenberg–Marquardt (mrpt-graphslam, optimize_graph_spa_levmarq:
// Konolige et al.'s sparse pose adjustment on SE(3)) on G(k) at every step, as rpgo: the pose-graph
// tool a researcher would take off the shelf. Pose measurements only: any other type is an
// InputError, and it takes no landmarks.
//
// The graph is built through MRPT's C++ API (CNetworkOfPoses3DInf), not its g2o reader: node 0
// is the grounded frame and MRPT's fixed root; every PoseId node of G(k) is a node; every edge
// (prior, inter-time, inter-robot) is a CPose3DPDFGaussianInf with the measured pose and an
// information matrix. MRPT's edge error is the pseudo-logarithm [t; ω] of T̂⁻¹·T_u⁻¹·T_v, in the
// order x, y, z, rx, ry, rz, and its information is applied in that order. At the truth, with
// T̂ = T·Exp(ξ), the error is −ξ to first order, so the information is Σ⁻¹ of formats.md §2.1 as
// it is; unit weighting gives I. tests/estimate/test_mrpt.cpp checks the slot order.
//
// The cost: t of T̂⁻¹T_u⁻¹T_v is R̂ᵀ(R_uᵀ(t_v − t_u) − t̂) and ω = Log(R̂ᵀR_uᵀR_v), so with unit
// information MRPT minimizes exactly rpgo's eq. (3)–(4) on pose graphs (times 2): the two reach
// the same cost and estimates, while epgo's quaternion cost differs (docs/estimators.md).
// MRPT's headers are included in mrpt.cpp only.
#pragma once

#include <memory>

#include "estimate/estimator.h"
#include "estimate/graph/graph.h"

namespace mrloc {

struct MrptOptions {
  int max_iterations = 100;  // MRPT's max_iterations (its default)
  double e1 = 1e-9;          // MRPT's e1: stop when ‖gradient‖ < e1 (MRPT's default 1e-6)
  double e2 = 1e-9;          // MRPT's e2: stop when ‖δ‖ < e2·(‖x‖ + e2) (MRPT's default 1e-6)
  // unit: information I, the papers' cost; covariance: Σ⁻¹ of each row (formats.md §2.1)
  Weighting weighting = Weighting::kUnit;
  // m and rad per axis: covariance weighting's prior on a robot whose initial pose has none
  double known_prior_sigma = CostOptions{}.known_prior_sigma;

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("max_iterations", max_iterations);
    v("e1", e1);
    v("e2", e2);
    v("weighting", weighting);
    v("known_prior_sigma", known_prior_sigma);
  }
};

// Solves G with MRPT from *values (aligned with graph.nodes(); the grounded node fixed) and
// writes the solution back. InputError for an edge that is not a pose measurement.
SolveSummary SolveGraphWithMrpt(const MeasurementGraph& graph, std::vector<SE3>* values, const MrptOptions& options);

class Mrpt final : public RegisteredEstimator<Mrpt> {
 public:
  static constexpr std::string_view kName = "mrpt";
  static constexpr std::string_view kDescription =
      "MRPT's graph-SLAM Levenberg-Marquardt on G(k), pose measurements only (mrpt-graphslam)";
  static constexpr EstimatorTraits kTraits{.pose_only = true};
  static constexpr bool kRunByDefault = false;
  using Options = MrptOptions;

  explicit Mrpt(MrptOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;

 private:
  MrptOptions options_;
  std::map<int, SE3> initial_;
  std::map<int, Mat6> initial_cov_;
  MeasurementGraph graph_;
  std::vector<SE3> values_;  // aligned with graph_.nodes()
};

}  // namespace mrloc
