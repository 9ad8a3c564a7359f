// The one interface every estimator implements (interfaces.md §3: causal estimates).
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

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Why an iterative solve stopped.
enum class Termination {
  kNotIterative,      // closed form (dr) or a filter update
  kGradientTolerance, // ‖grad f‖ <= ε
  kMaxIterations,
  kNoProgress,        // the line search found no decrease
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
};

// What one robot sent over the simulated channel in one step.
struct CommStats {
  long messages = 0;
  long numbers = 0;  // doubles carried (a pose is 6 numbers, etc.)
};

// Measurements of step k. inter_time is empty at k = 0. rows.landmark holds the landmark
// sightings of step k when the run uses landmarks (`--landmarks`), else it is empty.
struct StepInput {
  int k = 0;
  StepRows rows;
};

struct StepOutput {
  std::map<int, SE3> T_0i;            // robot → estimate of T_0i(k) as known at k
  std::vector<SolveSummary> solves;   // zero or more solves this step
  std::map<int, CommStats> sent;      // robot → what it sent this step (distributed only)
  long landmarks_gated = 0;           // landmark sightings left out by an outlier gate
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  // The name used by `mrloc estimate --estimator`.
  virtual std::string Name() const = 0;
  // Whether Step() uses landmark sightings (edges to grounded nodes of known value, Sec. 8).
  // RunEstimator refuses a set with landmark rows for an estimator that would ignore them.
  virtual bool UsesLandmarks() const { return false; }
  // Starts a run from the k = 0 priors (initial.csv, Assumption 1).
  virtual void Reset(const std::map<int, SE3>& initial) = 0;
  // Consumes step k (called for k = 0, 1, ... in order, after Reset).
  virtual StepOutput Step(const StepInput& in) = 0;
  // A smoother's final trajectory after the last step; nullopt for causal-only estimators.
  virtual std::optional<PoseTable> Smoothed() const { return std::nullopt; }
};

// Everything one run produces.
struct RunResult {
  PoseTable estimates;                 // (k, robot) → causal estimate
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
