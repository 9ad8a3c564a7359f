// Config files: one section per consumer ("simulate", "study", "recorded_run" or an estimator's
// name), each read into its options struct through the struct's own field list (VisitFields)
// and validated here, in one place.
#include "pipeline/config.h"

#include <algorithm>
#include <set>

#include "estimate/common/error.h"
#include "estimate/registry.h"
#include "pipeline/run.h"
#include "pipeline/yaml_fields.h"

namespace mrloc {

namespace fs = std::filesystem;

namespace {

YAML::Node LoadConfig(const fs::path& file) {
  std::set<std::string> sections = {"simulate", "study", "recorded_run", "noise"};
  for (const EstimatorEntry& e : Estimators()) sections.emplace(e.name);
  return LoadYamlFile(file, sections, [](const std::string& key) {
    return key.find('@') != std::string::npos && FindEstimator(key) != nullptr;  // NAME@LABEL (registry.h)
  });
}

// Reads section `name` of `config` (or nothing) into `options` over its defaults, then
// validates with `validate`; a UsageError from it becomes an InputError naming the file.
template <typename Options, typename Validate>
void ReadSection(const std::optional<fs::path>& config, const std::string& name, Options& options,
                 const Validate& validate, const Overrides& overrides = {}) {
  if (config) {
    YAML::Node root = LoadConfig(*config);
    // Overrides edit the loaded document in place, which keeps the other keys' line marks.
    YAML::Node section = root.IsNull() ? YAML::Node() : root[name];
    if (!overrides.empty() && !section.IsMap()) section = YAML::Node(YAML::NodeType::Map);
    for (const auto& [key, value] : overrides) section[key] = YAML::Load(value);
    FieldReader reader(section, *config, name);
    options.VisitFields(reader);
    reader.Finish();
    try {
      validate();
    } catch (const UsageError& e) {
      throw InputError(*config, 0, e.what());
    }
  } else {
    validate();
  }
}

template <typename Options>
Options ReadOptions(const std::optional<fs::path>& config, const std::string& name, const Overrides& overrides = {}) {
  Options options;
  ReadSection(config, name, options, [&] { options.Validate(); }, overrides);
  return options;
}

template <typename Options>
std::string Describe(Options& options, const std::string& name) {
  FieldWriter w(name);
  options.VisitFields(w);
  return w.str();
}

}  // namespace

ConfiguredEstimator MakeEstimator(const std::string& name, const std::optional<fs::path>& config) {
  const EstimatorEntry& entry = GetEstimator(name);
  std::unique_ptr<EstimatorOptions> options = entry.default_options();
  const std::string base(BaseEstimatorName(name));
  ReadSection(config, base, *options, [&] { options->Validate(); });
  if (base != name) {  // a labelled configuration: its own section, over the estimator's
    if (!config || !LoadConfig(*config)[name])
      throw UsageError("estimator '" + name + "' needs a section '" + name + "' in --config (docs/formats.md §8)");
    ReadSection(config, name, *options, [&] { options->Validate(); });
  }
  return {options->Make(), Describe(*options, name)};
}

SimOptions LoadSimulateOptions(const fs::path& config, const Overrides& overrides) {
  return ReadOptions<SimOptions>(config, "simulate", overrides);
}

std::string SimulateOptionsYaml(const SimOptions& options) {
  SimOptions copy = options;
  return Describe(copy, "simulate");
}

void StudyOptions::Validate() const {
  auto fail = [](const std::string& what) { throw UsageError("study: " + what); };
  if (trials < 1) fail("trials must be >= 1");
  if (seed < 0) fail("seed must be >= 0");
  if (sweep.empty() != values.empty()) fail("sweep and values go together");
  if (estimators.empty()) fail("estimators must not be empty");
  for (const auto& e : estimators) GetEstimator(e);
  if (variants.empty()) fail("variants must not be empty");
  if (robot < 0) fail("robot must be >= 1, or 0 for the whole team");
  if (bootstrap < 0) fail("bootstrap must be >= 0");
  if (plot_every < 1) fail("plot_every must be >= 1");
  for (const auto& m : metrics) {
    if (m != "bias" && m != "std" && m != "rms" && m != "rot_rms")
      fail("metrics must be bias, std, rms or rot_rms, not '" + m + "'");
    if (robot == 0 && (m == "bias" || m == "std")) fail("robot 0 (the whole team) has the metrics rms and rot_rms only");
  }
  if (gap_from.empty() != gap_to.empty()) fail("gap_from and gap_to go together");
  if (!gap_from.empty() && sweep.empty()) fail("gap_from needs a sweep");
  auto listed = [&](const std::string& e) { return std::find(estimators.begin(), estimators.end(), e) != estimators.end(); };
  if (!gap_from.empty() && !listed(gap_from)) fail("gap_from '" + gap_from + "' is not one of the estimators");
  for (const auto& e : gap_to)
    if (!listed(e) || e == gap_from) fail("gap_to '" + e + "' must be one of the estimators, other than gap_from");
}

StudyOptions LoadStudyOptions(const fs::path& config) { return ReadOptions<StudyOptions>(config, "study"); }

std::string StudyOptionsYaml(const StudyOptions& options) {
  StudyOptions copy = options;
  return Describe(copy, "study");
}

RecordedRunOptions LoadRecordedRunOptions(const fs::path& config) {
  return ReadOptions<RecordedRunOptions>(config, "recorded_run");
}

std::string RecordedRunOptionsYaml(const RecordedRunOptions& options) {
  RecordedRunOptions copy = options;
  return Describe(copy, "recorded_run");
}

MrclamNoise LoadMrclamNoise(const fs::path& file) { return ReadOptions<MrclamNoise>(file, "noise"); }

std::string MrclamNoiseYaml(const MrclamNoise& noise) {
  MrclamNoise copy = noise;
  return Describe(copy, "noise");
}

bool ConfigHasSection(const fs::path& config, const std::string& name) {
  const YAML::Node root = LoadConfig(config);
  return root.IsMap() && root[name];
}

}  // namespace mrloc
