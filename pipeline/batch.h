// `mrloc batch`: run estimators on many trials, in parallel and resumably, then aggregate the
// per-step bias, std and RMS across trials with 95% bootstrap intervals (Knuth & Barooah Sec. 6).
//
// Each (trial, variant, estimator) run writes OUT/runs/TRIAL/VARIANT/ESTIMATOR.csv atomically;
// a rerun after an interrupt skips the runs whose file exists, so no run is lost or repeated.
// A variant is the measurement set as given ("as-is") or its projection to a measurement type,
// with or without its landmark sightings ("position+landmarks"; "landmarks" alone: landmark
// sightings and no inter-robot rows). Without "+landmarks" the landmark rows are dropped.
// A failed run is reported (OUT/failures.csv, stderr) and the others go on. The aggregation is
// a second pass over the files, one group at a time, so memory does not grow with the trials.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "estimate/graph/variant.h"
#include "estimate/registry.h"
#include "pipeline/commands.h"

namespace mrloc {

struct BatchRequest {
  // measurement sets, each with truth.csv, or recorded run directories (run.yaml), which are
  // processed first (mrloc process, cached) into OUT/sets/NAME
  std::vector<std::filesystem::path> trials;
  std::filesystem::path out;
  std::vector<std::string> estimators = DefaultEstimators();  // registered names (estimate/registry.h)
  // as-is | pose | orientation | position | bearing | distance, each optionally +landmarks, or
  // landmarks; empty = as-is for measurement sets, and pose plus the four projections when the
  // trials are recorded runs
  std::vector<std::string> variants;
  std::optional<std::filesystem::path> config; // estimator options
  int jobs = 0;                                // worker threads; 0 = every core
  int bootstrap = 200;                         // bootstrap replicates for the intervals (0: none)
  std::uint64_t seed = 1;                      // seed of the bootstrap weights
  std::vector<int> table_steps;                // steps of summary.md; empty = 0, K/4, ..., K
  int table_robot = 1;                         // robot shown in summary.md
  // the filtering CRLB of the first sets with covariances (crlb.csv, on std.png); its cost is
  // linear in the steps and cubic in the team's size (evaluate/crlb.h), so an 18-robot study may
  // turn it off
  bool crlb = true;
};

struct BatchReport {
  int trials = 0;
  long runs = 0;      // estimator runs done now
  long skipped = 0;   // runs found done by an earlier batch
  std::vector<std::string> failures;
  std::string markdown;
};

BatchReport RunBatch(const BatchRequest& request, const CommandIo& io);

// mrloc tables DIR: regenerates summary.csv/md/tex and bias.png/std.png of a batch directory from
// its per-trial results (DIR/trials.csv, DIR/runs/...), e.g. with other steps or another robot.
struct TablesRequest {
  std::filesystem::path dir;
  int bootstrap = 200;
  std::uint64_t seed = 1;
  std::vector<int> table_steps;
  int table_robot = 1;
};
std::string RunTables(const TablesRequest& request);

}  // namespace mrloc
