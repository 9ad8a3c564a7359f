// What one run of an estimator computed and sent, per robot, and its summary over a batch's
// trials (docs/formats.md §8: ESTIMATOR.counts.csv and counts.csv).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "estimate/estimator.h"

namespace mrloc {

// One robot's totals over a run. solves, iterations and linear_iterations are the team's (the
// same on every robot's row): an LM iteration of dmap, say, is one for the whole team.
struct RobotCounts {
  int robot = 0;
  long steps = 0;
  long solves = 0;
  long iterations = 0;         // outer solver iterations (LM, Algorithm 1, ...)
  long linear_iterations = 0;  // inner iterations where counted (dmap: DCG)
  long messages = 0;
  long numbers = 0;
  long operations = -1;  // -1: not counted by this estimator
};

// Totals of a run, one row per robot that sent anything; empty when the estimator is not
// distributed (no StepOutput.sent).
std::vector<RobotCounts> CountRun(const RunResult& result);

// ESTIMATOR.counts.csv: robot,steps,solves,iterations,linear_iterations,messages,numbers,operations
// (operations empty where not counted).
std::string CountsCsv(const std::vector<RobotCounts>& rows);
std::vector<RobotCounts> ReadCountsCsv(const std::filesystem::path& path);

// One estimator on one variant over the trials that have counts: per quantity, the mean over
// trials of the robots' mean (and of the largest robot's value), with 95 % percentile-bootstrap
// intervals over trials.
struct CountsSummary {
  std::string variant, estimator;
  long trials = 0;
  struct Quantity {
    std::string name;  // iterations, linear_iterations, operations, numbers, messages
    double mean = 0, lo = 0, hi = 0;              // mean over robots, then over trials
    double max_mean = 0, max_lo = 0, max_hi = 0;  // the largest robot's, over trials
  };
  std::vector<Quantity> quantities;
};
// trials[t] is trial t's rows (all non-empty).
CountsSummary SummarizeCounts(const std::string& variant, const std::string& estimator,
                              const std::vector<std::vector<RobotCounts>>& trials, int replicates,
                              std::uint64_t seed);

// counts.csv: variant,estimator,trials,quantity,mean,mean_lo,mean_hi,max,max_lo,max_hi.
std::string CountsSummaryCsv(const std::vector<CountsSummary>& summaries);
// A Markdown table, one row per (variant, estimator).
std::string CountsSummaryMarkdown(const std::vector<CountsSummary>& summaries);

}  // namespace mrloc
