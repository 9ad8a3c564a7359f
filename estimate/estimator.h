// The one interface every estimator implements (docs/formats.md §3: causal estimates).
//
// A run is driven step by step, k = 0, 1, ..., K: each Step() receives the measurements of step
// k only and returns every robot's pose as the estimator knows it at k. This fits all planned
// kinds: batch re-solves keep G(k) and re-solve it (rpgo); distributed estimators keep one agent
// per robot and report the messages their simulated channel carried (drpgo, depgo, dmap);
// filters propagate and update (iekf, ekf); sliding-window smoothers marginalize inside Step()
// and may offer a final smoothed trajectory (dmap). Estimators never read files.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "estimate/common/check.h"
#include "estimate/common/fields.h"
#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Why an iterative solve stopped.
enum class Termination {
  kNotIterative,      // closed form (dr) or a filter update
  kGradientTolerance, // ‖grad f‖ <= ε
  kMaxIterations,
  kNoProgress,        // the line search found no decrease
  kFunctionTolerance, // an accepted step lowered the cost by less than a set fraction (EPGO's LM)
  kStepTolerance,     // every Gauss–Newton step below the relinearization threshold (incremental)
};
std::string_view ToString(Termination t);

// One solve, e.g. Algorithm 1 on G(k) or on robot i's local graph G_i(k) (Ceres-style Summary).
struct SolveSummary {
  int robot = 0;  // the solving agent; 0 for a centralized solve
  double initial_cost = 0;
  double final_cost = 0;
  int iterations = 0;
  double final_gradient_norm = 0;
  Termination termination = Termination::kNotIterative;
  long linear_iterations = 0;  // inner iterations of the linear solves (dmap: DCG iterations), if counted
  // rpgo's solver certified (solvers/certified.h): initial_cost and final_cost are then SE-Sync's
  // objective F, and this its certificate.
  struct Certificate {
    bool certified = false;            // λ_min(S) ≥ −δ verified: final_cost is within the bound of F*
    double lower_bound = 0;            // certified: F* ≥ this
    double suboptimality_bound = 0;    // certified: final_cost − F* ≤ this; else ∞
    int rank = 0;                      // the staircase's last rank
  };
  std::optional<Certificate> certificate;
};

// What one robot sent over the simulated channel in one step.
struct CommStats {
  long messages = 0;
  long numbers = 0;  // doubles carried (a pose is 6 numbers, etc.)
};

// The k = 0 priors (initial.csv, Assumption 1): every robot's pose and, where initial.csv gives
// one, its covariance (of ξ in T_0i·Exp(ξ)); a robot without one is known exactly.
struct Priors {
  std::map<int, SE3> T_0i;
  std::map<int, Mat6> cov;
};

// Robot's initial covariance: its entry of `cov` (Priors::cov), or known_prior_sigma² per axis
// where it has none (a pose known exactly, up to that).
Mat6 InitialCovariance(const std::map<int, Mat6>& cov, int robot, double known_prior_sigma);

// Measurements of step k. inter_time is empty at k = 0. rows.landmark holds the landmark
// sightings of step k when the run uses landmarks (`--landmarks`), else it is empty.
struct StepInput {
  int k = 0;
  StepRows rows;
};

// Robot → its inter-time row in step `in` (T_{i(k-1) i(k)} and its covariance), for every key of
// `robots` (a map keyed by robot id); empty at k = 0. CHECKs that each robot has one at k > 0 and
// that no row names another robot. The one odometry lookup every estimator uses.
template <typename RobotMap>
std::map<int, const InterTimeRow*> OdometryRowsOf(const StepInput& in, const RobotMap& robots) {
  std::map<int, const InterTimeRow*> odometry;
  MRLOC_CHECK(in.k > 0 || in.rows.inter_time.empty(), "inter-time rows at k = 0");
  if (in.k == 0) return odometry;
  for (const InterTimeRow& r : in.rows.inter_time) {
    MRLOC_CHECK(robots.count(r.robot), "unknown robot " << r.robot);
    odometry[r.robot] = &r;
  }
  for (const auto& entry : robots)
    MRLOC_CHECK(odometry.count(entry.first), "no odometry for robot " << entry.first << " at " << in.k);
  return odometry;
}
// The same, the measurements only.
template <typename RobotMap>
std::map<int, const SE3*> OdometryOf(const StepInput& in, const RobotMap& robots) {
  std::map<int, const SE3*> odometry;
  for (const auto& [robot, row] : OdometryRowsOf(in, robots)) odometry[robot] = &row->T_prev_curr;
  return odometry;
}

// A row an estimator rejected as an outlier at the step it arrived (docs/estimators.md, "Outlier
// rejection"), for the accounting: per-type counts in OUT.summary.yaml and OUT.rejected.csv.
struct RejectedRow {
  bool landmark = false;  // a row of inter_landmark.csv; else of inter_robot.csv
  long line = 0;          // its line there (source_line; 0 if not read from a file)
  int k = 0;
  int observer = 0;
  int target = 0;         // the robot, or the landmark
  MeasurementType type = MeasurementType::kPose;
  friend auto operator<=>(const RejectedRow&, const RejectedRow&) = default;
};
// The inter-robot row r as a rejected row (its line, step, ends and type).
inline RejectedRow RejectedRowOf(const InterRobotRow& r) {
  return {false, r.source_line, r.k, r.observer, r.target, TypeOf(r.z)};
}

struct StepOutput {
  std::map<int, SE3> T_0i;            // robot → estimate of T_0i(k) as known at k
  std::map<int, Mat6> cov;            // robot → its covariance (ξ in T_0i·Exp(ξ)), if the estimator gives one
  std::vector<SolveSummary> solves;   // zero or more solves this step
  std::map<int, CommStats> sent;      // robot → what it sent this step (distributed only)
  std::map<int, long> operations;     // robot → arithmetic operations this step, where counted (dmap)
  long landmarks_gated = 0;           // landmark sightings left out by an outlier gate
  std::vector<RejectedRow> rejected;  // rows of this step rejected (gates, robust losses), sorted, once each
};

// What the pipeline may rely on about an estimator (estimate/registry.h); process, batch,
// reproduce and the plots decide from these, never from names.
struct EstimatorTraits {
  // false: the estimates do not depend on inter-robot rows (dead reckoning), so a variant that
  // differs only in them gives the same result and is run once.
  bool uses_inter_robot = true;
  // Step() uses landmark sightings (edges to grounded nodes of known value, Sec. 8).
  // RunEstimator refuses a set with landmark rows for an estimator that would ignore them.
  bool uses_landmarks = false;
  bool distributed = false;       // agents over the simulated channel; StepOutput.sent is filled
  bool gives_covariance = false;  // reports a covariance per robot and step
  bool gives_smoothed = false;    // Smoothed() returns a final trajectory
  // Takes pose measurements only (mrpt): process and batch run it on the pose variant (and
  // batch's as-is) only; RunEstimator on another type is an InputError from the estimator.
  bool pose_only = false;
};
// "inter-robot, landmarks, distributed" (the traits that hold), or "none".
std::string DescribeTraits(const EstimatorTraits& traits);

class Estimator {
 public:
  virtual ~Estimator() = default;
  // The name used by `mrloc estimate --estimator`.
  virtual std::string Name() const = 0;
  virtual EstimatorTraits Traits() const = 0;
  bool UsesLandmarks() const { return Traits().uses_landmarks; }
  // Starts a run from the k = 0 priors (initial.csv, Assumption 1).
  virtual void Reset(const Priors& priors) = 0;
  // Consumes step k (called for k = 0, 1, ... in order, after Reset).
  virtual StepOutput Step(const StepInput& in) = 0;
  // A smoother's final trajectory after the last step; nullopt for causal-only estimators.
  virtual std::optional<PoseTable> Smoothed() const { return std::nullopt; }
};

// The base of every registered estimator: its name and traits are the class's kName and kTraits,
// defined once (estimate/registry.h).
template <typename Self>
class RegisteredEstimator : public Estimator {
 public:
  std::string Name() const final { return std::string(Self::kName); }
  EstimatorTraits Traits() const final { return Self::kTraits; }
};

// Everything one run produces.
struct RunResult {
  PoseTable estimates;                 // (k, robot) → causal estimate
  CovarianceTable covariances;         // (k, robot) → its covariance, where the estimator gave one
  std::vector<StepOutput> steps;       // per step: solves and channel counts (T_0i cleared)
  std::optional<PoseTable> smoothed;
};

// Called after each step with (k, K); may be empty.
using StepProgress = std::function<void(int k, int last_step)>;

// Runs `estimator` over every step of `set`. CHECKs that each step returns every robot. A set
// with landmark rows for an estimator that does not use them is a UsageError.
RunResult RunEstimator(Estimator& estimator, const MeasurementSet& set,
                       const StepProgress& progress = {});

}  // namespace mrloc
