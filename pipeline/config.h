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
#include "estimate/registry.h"

namespace mrloc {

struct ConfiguredEstimator {
  std::unique_ptr<Estimator> estimator;
  std::string options_yaml;  // "NAME:\n  key: value\n..." with every value in effect
};

// Builds estimator `name` (estimate/registry.h) with defaults overridden by section `name` of
// `config` (if given). Unknown name: UsageError listing the known ones.
ConfiguredEstimator MakeEstimator(const std::string& name,
                                  const std::optional<std::filesystem::path>& config);

// Section "simulate" of `config` over the defaults of SimOptions; `overrides` (key, value)
// replace keys of the section first, with the same checks (a study's sweep).
using Overrides = std::vector<std::pair<std::string, std::string>>;
SimOptions LoadSimulateOptions(const std::filesystem::path& config, const Overrides& overrides = {});
std::string SimulateOptionsYaml(const SimOptions& options);

// A Monte Carlo study (`mrloc reproduce`): section "study".
struct StudyOptions {
  std::string title;                          // plot and table title
  int trials = 100;                           // Monte Carlo trials per sweep value
  std::int64_t seed = 1;                      // master seed; trial t uses TrialSeed(seed, t)
  std::string sweep;                          // a "simulate" key varied across runs, or empty
  std::vector<std::string> values;            // its values (one run each)
  std::vector<std::string> estimators = DefaultEstimators();  // registered names (estimate/registry.h)
  std::vector<std::string> variants{"as-is"}; // as batch: as-is or pose-row projections
  int robot = 1;                              // the robot plotted and tabulated; 0: the whole team (RMS over robots)
  std::vector<int> table_steps;               // steps of summary.md; empty = 0, K/4, ..., K
  std::vector<std::string> metrics{"bias", "std"};  // plots: bias, std, rms, rot_rms (orientation, rad)
  int bootstrap = 200;                        // bootstrap replicates of the 95% intervals
  int plot_every = 1;                         // plot every this many steps (and the last)
  bool crlb = true;                           // compute and draw the filtering CRLB (batch.h)
  // With a sweep: each other estimator's share of the gap between the final RMS of gap_from and
  // the best of gap_to, (from − X)/(from − best), per sweep value and variant (sweep_table.h)
  std::string gap_from;
  std::vector<std::string> gap_to;

  void Validate() const;
  void VisitFields(FieldVisitor& v) {
    v("title", title);
    v("trials", trials);
    v("seed", seed);
    v("sweep", sweep);
    v("values", values);
    v("estimators", estimators);
    v("variants", variants);
    v("robot", robot);
    v("table_steps", table_steps);
    v("metrics", metrics);
    v("bootstrap", bootstrap);
    v("plot_every", plot_every);
    v("crlb", crlb);
    v("gap_from", gap_from);
    v("gap_to", gap_to);
  }
};
StudyOptions LoadStudyOptions(const std::filesystem::path& config);
std::string StudyOptionsYaml(const StudyOptions& options);

}  // namespace mrloc
