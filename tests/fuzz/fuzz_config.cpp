// The config readers on one YAML file (docs/formats.md §8): the input's first byte picks the
// reader (the study, simulate, recorded_run or noise section, or one registered estimator's
// section, in registry order), the rest is the file. One reader per input keeps an execution near a
// millisecond. The values in effect that a result writes back are finite.
#include "datasets/adapters/mrclam.h"
#include "estimate/common/error.h"
#include "estimate/registry.h"
#include "pipeline/config.h"
#include "pipeline/run.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  if (size == 0) return;
  const auto file = fuzz::WriteOne(data + 1, size - 1, "config.yaml");
  const std::size_t n = 4 + Estimators().size();
  switch (const std::size_t pick = data[0] % n) {
    case 0: LoadStudyOptions(file); break;  // whole numbers and strings only: a title may say "inf"
    case 1: fuzz::RequireFinite(SimulateOptionsYaml(LoadSimulateOptions(file)), "simulate"); break;
    case 2: fuzz::RequireFinite(RecordedRunOptionsYaml(LoadRecordedRunOptions(file)), "recorded_run"); break;
    case 3: fuzz::RequireFinite(MrclamNoiseYaml(LoadMrclamNoise(file)), "noise"); break;
    default: {
      const EstimatorEntry& e = Estimators()[pick - 4];
      fuzz::RequireFinite(MakeEstimator(std::string(e.name), file).options_yaml, e.name);
    }
  }
}
