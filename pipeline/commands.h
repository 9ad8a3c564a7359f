// The library functions behind the `mrloc` subcommands. main.cpp only parses options into these
// request structs and calls the function; everything here is testable without the CLI.
#pragma once

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "evaluate/alignment.h"

namespace mrloc {

// Where a command reports warnings and progress.
struct CommandIo {
  std::ostream* log = nullptr;  // warnings and progress (stderr in the CLI); null = silent
  bool terminal = false;        // draw progress bars instead of lines
};

// Worker threads for parallel commands: `requested` if positive, else every core (at least 1).
int WorkerThreads(int requested);

// mrloc estimate MEAS_DIR --estimator NAME --out FILE.csv [--config FILE] [--landmarks]
struct EstimateRequest {
  std::filesystem::path meas_dir;
  std::string estimator;
  std::filesystem::path out;
  std::optional<std::filesystem::path> config;
  bool landmarks = false;  // use the set's landmark sightings (formats.md §2); else they are dropped
};
struct EstimateReport {
  int robots = 0;
  int steps = 0;                      // K + 1
  double seconds = 0;                 // wall time of the estimator alone
  std::filesystem::path summary;      // OUT with .summary.yaml: options in effect, solve summary
  std::optional<std::filesystem::path> comm;  // OUT with .comm.csv, for distributed estimators
};
EstimateReport RunEstimate(const EstimateRequest& request, const CommandIo& io);

// mrloc estimate --list: every registered estimator with its description, traits and options at
// their defaults (YAML-like text).
std::string ListEstimators();

// The file written beside OUT: "est.csv" → "est.<suffix>" (".csv" replaced, else appended).
std::filesystem::path BesidePath(const std::filesystem::path& out, const std::string& suffix);

// mrloc project MEAS_DIR --to TYPE --out MEAS_DIR2
struct ProjectRequest {
  std::filesystem::path meas_dir;
  std::string to;  // orientation | position | bearing | distance
  std::filesystem::path out;
};
struct ProjectReport {
  long projected = 0;  // pose rows replaced
  long kept = 0;       // non-pose rows kept as they were
};
ProjectReport RunProject(const ProjectRequest& request);

// mrloc evaluate --truth T.csv [T2.csv ...] --estimates A.csv [B.csv ...] --out DIR
// One truth for every estimates file, or one truth per estimates file (paired in order). Each
// estimates file is one trial of the same estimator.
struct EvaluateRequest {
  std::vector<std::filesystem::path> truth;
  std::vector<std::filesystem::path> estimates;
  std::filesystem::path out;
  std::vector<int> steps;         // steps of the Markdown table; empty = 0, K/4, K/2, 3K/4, K
  std::string label = "estimate"; // estimator name in the tables
  AlignOptions align;             // none: the papers' scoring (alignment.h)
  std::vector<double> rpe_deltas = {1, 5, 10};  // m: the distances of rpe.csv
};
struct EvaluateReport {
  int trials = 0;
  long unmatched_estimates = 0;   // estimate rows with no truth, over all trials
  long unmatched_truth = 0;       // truth rows with no estimate, over all trials
  std::string markdown;           // the table written to DIR/summary.md
};
EvaluateReport RunEvaluate(const EvaluateRequest& request, const CommandIo& io);

// mrloc crlb MEAS_DIR --out FILE [--smoothed]: the Cramér–Rao lower bound at the true poses
// (evaluate/crlb.h), as k,robot,position,orientation and the 21 covariance columns.
struct CrlbRequest {
  std::filesystem::path meas_dir;
  std::filesystem::path out;
  bool smoothed = false;          // the smoothing bound instead of the filtering one
  double known_prior_sigma = 1e-6;  // m, rad: an initial pose without a covariance
};
struct CrlbReport {
  long rows = 0;
  double final_position = 0;      // robot 1's (or the first robot's) bound at the last step, m
};
CrlbReport RunCrlb(const CrlbRequest& request, const CommandIo& io);

// mrloc simulate --config FILE --trials N --out DIR [--seed S]
struct SimulateRequest {
  std::filesystem::path config;
  int trials = 1;
  std::optional<int> only_trial;  // write only this trial (the same data as in a full run)
  std::filesystem::path out;
  std::uint64_t seed = 1;
};
struct SimulateReport {
  int trials = 0;
  long inter_robot_rows = 0;  // over all trials
  bool recorded_runs = false; // the config's recorded_run section: run directories with images
};
SimulateReport RunSimulate(const SimulateRequest& request, const CommandIo& io);

}  // namespace mrloc
