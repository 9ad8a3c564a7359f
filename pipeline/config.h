// Config files (YAML): one section per consumer, "simulate" or an estimator's name, e.g.
//
//   simulate:
//     robots: 5
//   drpgo:
//     epsilon: 1e-10
//
// All validation of config files happens here: unknown sections and keys, wrong types, and each
// options struct's Validate(). Errors are InputError "FILE:LINE: ...". The values in effect are
// returned as YAML text, to be written beside every result.
#pragma once

#include <filesystem>
#include <memory>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "datasets/sim/simulator.h"
#include "estimate/estimator.h"

namespace mrloc {

// Estimator names with a one-line description, in the order `mrloc estimate --help` lists them.
struct EstimatorInfo {
  std::string name;
  std::string description;
};
const std::vector<EstimatorInfo>& KnownEstimators();

struct ConfiguredEstimator {
  std::unique_ptr<Estimator> estimator;
  std::string options_yaml;  // "NAME:\n  key: value\n..." with every value in effect
};

// Builds estimator `name` with defaults overridden by section `name` of `config` (if given).
// Unknown name: UsageError listing the known ones.
ConfiguredEstimator MakeEstimator(const std::string& name,
                                  const std::optional<std::filesystem::path>& config);

// Section "simulate" of `config` over the defaults of SimOptions; `overrides` (key, value)
// replace keys of the section first, with the same checks (a study's sweep).
SimOptions LoadSimulateOptions(const std::filesystem::path& config,
                               const std::vector<std::pair<std::string, std::string>>& overrides = {});
std::string SimulateOptionsYaml(const SimOptions& options);

// A Monte Carlo study (`mrloc reproduce`): section "study".
struct StudyOptions {
  std::string title;                          // plot and table title
  int trials = 100;                           // Monte Carlo trials per sweep value
  std::int64_t seed = 1;                      // master seed; trial t uses TrialSeed(seed, t)
  std::string sweep;                          // a "simulate" key varied across runs, or empty
  std::vector<std::string> values;            // its values (one run each)
  std::vector<std::string> estimators{"dr", "drpgo"};
  std::vector<std::string> variants{"as-is"}; // as batch: as-is or pose-row projections
  int robot = 1;                              // the robot plotted and tabulated
  std::vector<int> table_steps;               // steps of summary.md; empty = 0, K/4, ..., K
  std::vector<std::string> metrics{"bias", "std"};  // plots: bias, std, rms
  int bootstrap = 200;                        // bootstrap replicates of the 95% intervals

  void Validate() const;
};
StudyOptions LoadStudyOptions(const std::filesystem::path& config);
std::string StudyOptionsYaml(const StudyOptions& options);

}  // namespace mrloc
