// Robot i's local measurement graph G_i(k) of Knuth & Barooah Sec. 4, minimized by
// Levenberg–Marquardt or by Algorithm 1 (local_solver): nodes {0, i} ∪ N_i(k); a pose edge
// (0, j) carrying the prior T̂_0j(k) for each j in {i} ∪ N_i(k); every inter-robot measurement
// at k between i and a neighbour; and every landmark sighting of i at k, as an edge to a grounded node of known value (I, p_0l) (Sec. 8). Shared by drpgo (with
// neighbours) and dr with landmarks (without).
#pragma once

#include <map>
#include <optional>
#include <span>

#include "estimate/estimator.h"
#include "estimate/graph/graph.h"
#include "estimate/solvers/epgo_levenberg_marquardt.h"
#include "estimate/solvers/gradient_descent.h"
#include "estimate/solvers/levenberg_marquardt.h"
#include "estimate/solvers/robust.h"

namespace mrloc {

// The solver of each G_i(k).
enum class LocalSolver {
  kAuto,                // Levenberg–Marquardt (kept so that configs naming `auto` still read)
  kGradientDescent,     // Algorithm 1, the paper's
  kLevenbergMarquardt,  // levenberg_marquardt.h, with descent.epsilon
};
inline constexpr std::string_view kLocalSolverNames[] = {"auto", "gradient_descent", "levenberg_marquardt"};
inline std::span<const std::string_view> EnumNames(LocalSolver) { return kLocalSolverNames; }

// The options of a solve of G_i(k), shared by drpgo and dr (with landmarks).
struct LocalGraphOptions {
  // Algorithm 1 on each G_i(k): alpha, beta, sigma, epsilon, max_iterations, max_backtracks,
  // with the defaults and rationale of gradient_descent.h.
  GradientDescentOptions descent;
  // rad; > 0: leave out landmark sightings whose direction is further than this from the one
  // predicted by the robot's prior (graph/gate.h); 0: use every sighting, as the paper does
  double landmark_gate = 0;
  // unit: the paper's cost; covariance: every residual whitened by its measurement's covariance,
  // the priors by their dead-reckoned covariance (graph.h CostOptions, formats.md §2.1)
  Weighting weighting = Weighting::kUnit;
  // paper: eq. (4); angle: the tangent-plane angle (unit weighting only, as for rpgo)
  BearingResidual bearing_residual = BearingResidual::kPaper;
  // levenberg_marquardt (auto): the same minimizer as Algorithm 1 at the same ε, 10–70× faster
  // (docs/estimators.md); gradient_descent: Algorithm 1 itself, as printed in the paper
  LocalSolver local_solver = LocalSolver::kLevenbergMarquardt;
  // m and rad per axis: covariance weighting's initial-pose covariance where initial.csv has none
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // χ² gate quantile p, in (0, 1); 0: off (the paper). An inter-robot or landmark row is left out
  // of G_i(k) when its Mahalanobis distance at the priors, with their dead-reckoned covariances,
  // exceeds χ²_d(p) (graph/gate.h). Needs every row's covariance; the priors' covariances then
  // travel in the messages, as with covariance weighting
  double chi2_gate = 0;
  // outlier rejection inside each solve of G_i(k): a robust loss on its inter-robot and landmark
  // edges, the priors known inliers (solvers/robust.h); none by default, the paper's cost
  RobustOptions robust;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who) const;
  void VisitFields(FieldVisitor& v) {
    descent.VisitFields(v);
    v("landmark_gate", landmark_gate);
    v("weighting", weighting);
    v("bearing_residual", bearing_residual);
    v("known_prior_sigma", known_prior_sigma);
    v("local_solver", local_solver);
    v("chi2_gate", chi2_gate);
    robust.VisitFields(v);
  }
  CostOptions Cost() const { return {weighting, bearing_residual, known_prior_sigma}; }
  bool Weighted() const { return weighting == Weighting::kCovariance; }
  // Whether the priors' covariances are propagated and exchanged: weighting or the χ² gate.
  bool NeedsCovariance() const { return Weighted() || chi2_gate > 0; }
  // The option that needs them, for error messages.
  const char* CovarianceReason() const { return Weighted() ? "weighting: covariance" : "chi2_gate"; }
};

// A robot's dead-reckoned pose and its covariance (of ξ in T_0i·Exp(ξ)), for covariance
// weighting: propagated by every inter-time row (ComposeCovariance, noise.h) and never reduced by
// a solve, so that the priors neighbours exchange do not count a measurement twice.
struct PriorCovariance {
  Mat6 P = Mat6::Zero();
  // From initial.csv's covariance or known_prior_sigma²·I.
  static Mat6 Initial(const Priors& priors, int robot, const LocalGraphOptions& o);
  // P ← Ad(U⁻¹) P Ad(U⁻¹)ᵀ + Q for odometry row (U, Q); InputError if weighted and Q is missing.
  // `needed_by` (drpgo-cov): propagate even when `o` itself needs no covariance.
  void Propagate(const InterTimeRow& odometry, const LocalGraphOptions& o, const char* needed_by = nullptr);
};

struct LocalGraph {
  int robot = 0;
  SE3 T_0i_prior;                          // T̂_0i(k): maps points in frame i(k) into frame 0
  std::map<int, SE3> neighbour_prior;      // j → T̂_0j(k), j ≠ i
  std::span<const InterRobotRow> edges;    // between i and its neighbours, either direction
  std::span<const LandmarkRow> landmarks;  // i's own landmark sightings at k
  Mat6 prior_cov = Mat6::Zero();           // covariance weighting: of T̂_0i(k)
  std::map<int, Mat6> neighbour_cov;       // covariance weighting: j → of T̂_0j(k)
  int k = 0;                               // the step (for the rows a robust solve rejects)
};

// Where covariances are needed (covariance weighting, the χ² gate, a filter's noise model): an
// InputError naming the first row of step `in` without one; `who` names the estimator, `why` what
// needs them.
void RequireCovariances(const StepInput& in, const char* who, const char* why);

// Whether the graph has anything beyond i's prior (else the solution is the prior).
bool HasMeasurements(const LocalGraph& g);

// Minimizes G_i(k) from the priors by options.local_solver, weighted as `options` say; writes robot i's solution
// into *T_0i. With `euclidean` (depgo): the same graph, solved by EPGO (epgo_cost.h) with
// those solver options instead; options' descent and local_solver are then unused.
// With options.robust active, the rows the robust solve rejected are appended to *rejected
// (sorted), with `euclidean` by EPGO's robust solve (epgo_levenberg_marquardt.h).
// With `retained_cov` (drpgo-cov, not with `euclidean`): robot i's covariance at the solution, the
// priors' errors taken as correlated in an unknown way (CiMarginalCovariance, linearization.h);
// nullopt where a bearing collapsed (BearingCollapsed): no first-order bound holds there.
SolveSummary SolveLocalGraph(const LocalGraph& g, const LocalGraphOptions& options, SE3* T_0i,
                             const EpgoSolverOptions* euclidean = nullptr,
                             std::vector<RejectedRow>* rejected = nullptr,
                             std::optional<Mat6>* retained_cov = nullptr);

// Whether the solve x brought the two robots of a kept bearing edge closer than `ratio` times
// their distance at the priors x_prior (both indexed by `variable`, BuildCost's node → variable).
// A bearing's whitened Jacobian grows as 1/‖Δ‖ (noise.h's tangent-plane residual), and when the
// measured direction is more than 90° from the priors' the MAP is Δ → 0: the nearest point of
// the measured ray is its origin. The Hessian there claims unbounded information (drpgo-cov's
// covariance fell from 3 m² to 1e-16 at ΔT = 30 s, docs/estimators.md "drpgo-cov").
bool BearingCollapsed(const MeasurementGraph& graph, const std::vector<int>& variable, std::span<const double> weights,
                      std::span<const SE3> x_prior, std::span<const SE3> x, double ratio);

}  // namespace mrloc
