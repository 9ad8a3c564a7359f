// Per-step errors and their statistics across trials (Knuth & Barooah Sec. 6):
//   e_i(k) = t̂_i(k) − t_i(k)                    position error of robot i at step k
//   bias   = ‖E[e_i(k)]‖                        norm of the mean over trials
//   std    = √tr Cov(e_i(k))                    sample covariance (n − 1 denominator)
//   RMS    = √E[‖e_i(k)‖²]
// plus the orientation error angle d(R̂_i(k), R_i(k)) = ‖Log(R̂ᵀR)‖ (mean and RMS).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

struct PoseError {
  PoseId id;
  Vec3 e_t = Vec3::Zero();  // t̂ − t, metres, world frame
  double e_rot = 0;         // d(R̂, R), radians, in [0, π]
};

struct MatchCounts {
  long matched = 0;
  long estimates_without_truth = 0;  // estimate rows with no truth row at their (k, robot)
  long truth_without_estimate = 0;   // truth rows with no estimate row
};

// Errors at every (k, robot) present in both tables, in (k, robot) order.
std::vector<PoseError> ComputeErrors(const PoseTable& truth, const PoseTable& estimates,
                                     MatchCounts* counts = nullptr);

// One trial's position error of each robot: at its last step with an error, and the mean over
// its steps (the per-robot columns of process's report and batch's robots.csv).
struct RobotErrorSummary {
  int final_k = 0;
  double final = 0;  // ‖e_t‖ at final_k, m
  double mean = 0;   // mean ‖e_t‖ over the steps, m
  long n = 0;        // steps with an error
};
std::map<int, RobotErrorSummary> PerRobotErrors(const std::vector<PoseError>& errors);

// Per-(k, robot) statistics over trials, accumulated one error at a time (Welford), so that
// memory does not grow with the number of trials.
class ErrorStatistics {
 public:
  struct Row {
    PoseId id;
    long n = 0;           // trials with an error at this (k, robot)
    Vec3 mean = Vec3::Zero();
    double bias = 0;      // ‖mean‖
    double std = 0;       // √tr Cov; NaN when n < 2
    double rms = 0;
    double rot_mean = 0;
    double rot_rms = 0;
  };

  void Add(const PoseError& e);
  void Add(const std::vector<PoseError>& trial) {
    for (const auto& e : trial) Add(e);
  }
  // In (k, robot) order.
  std::vector<Row> Rows() const;

 private:
  struct Accumulator {
    long n = 0;
    Vec3 mean = Vec3::Zero();
    Vec3 m2 = Vec3::Zero();  // Σ (e − mean_before) ∘ (e − mean_after), per component
    double sum_sq = 0;
    double rot_sum = 0;
    double rot_sum_sq = 0;
  };
  std::map<PoseId, Accumulator> acc_;
};

// Default steps for a summary table: 0, K/4, K/2, 3K/4 and K (distinct).
std::vector<int> DefaultTableSteps(int last_step);

// A Markdown table of `rows` at `steps` (steps with no rows are skipped), one line per robot.
std::string MarkdownSummaryTable(const std::vector<ErrorStatistics::Row>& rows,
                                 const std::vector<int>& steps, const std::string& label);

}  // namespace mrloc
