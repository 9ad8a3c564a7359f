// The config readers on one YAML file (docs/formats.md §8): the study, simulate, recorded_run and
// noise sections and every registered estimator's section. Each reader runs on its own; the
// values in effect that a result writes back are finite.
#include "datasets/adapters/mrclam.h"
#include "estimate/common/error.h"
#include "estimate/registry.h"
#include "pipeline/config.h"
#include "pipeline/run.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

namespace {
template <class F>
void Each(F&& f) {
  try {
    f();
  } catch (const UserError&) {
  }
}
}  // namespace

MRLOC_FUZZ_TARGET {
  const auto file = fuzz::WriteOne(data, size, "config.yaml");
  Each([&] { fuzz::RequireFinite(StudyOptionsYaml(LoadStudyOptions(file)), "study"); });
  Each([&] { fuzz::RequireFinite(SimulateOptionsYaml(LoadSimulateOptions(file)), "simulate"); });
  Each([&] { fuzz::RequireFinite(RecordedRunOptionsYaml(LoadRecordedRunOptions(file)), "recorded_run"); });
  Each([&] { fuzz::RequireFinite(MrclamNoiseYaml(LoadMrclamNoise(file)), "noise"); });
  for (const EstimatorEntry& e : Estimators())
    Each([&] { fuzz::RequireFinite(MakeEstimator(std::string(e.name), file).options_yaml, e.name); });
}
