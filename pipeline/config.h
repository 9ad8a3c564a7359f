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

// Section "simulate" of `config` over the defaults of SimOptions.
SimOptions LoadSimulateOptions(const std::filesystem::path& config);
std::string SimulateOptionsYaml(const SimOptions& options);

}  // namespace mrloc
