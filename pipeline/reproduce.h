// `mrloc reproduce NAME`: a Monte Carlo study end to end, from one config file (section
// "study", plus "simulate" and estimator sections): for every value of the swept simulate key,
// simulate the trials and batch the estimators over them, then write OUT/summary.csv (every
// sweep value, estimator, variant, step and robot, with 95% bootstrap intervals), OUT/summary.md
// (the study's robot at its table steps), OUT/study.yaml (the values in effect) and PNG plots
// OUT/{bias,std,rms}.png of the study's robot against time, one curve per sweep value ×
// estimator × variant. Resumable: trials and runs already on disk are kept.
//
// NAME is a config file, or `knuth2013-figN`, found as configs/knuth2013/figN.yaml next to the
// sources (MRLOC_CONFIG_DIR) or under the current directory.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "pipeline/commands.h"

namespace mrloc {

struct ReproduceRequest {
  std::string name;                   // config file or study name
  std::filesystem::path out;          // default out/NAME
  std::optional<int> trials;          // overrides study.trials
  int jobs = 0;                       // 0 = every core
};

struct ReproduceReport {
  std::filesystem::path config;
  std::filesystem::path out;
  std::string markdown;
};

// The config file of a study name (throws UsageError listing where it looked).
std::filesystem::path FindStudyConfig(const std::string& name);

ReproduceReport RunReproduce(const ReproduceRequest& request, const CommandIo& io);

}  // namespace mrloc
