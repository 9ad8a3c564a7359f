// Issue target: the Fig. 5 study (1,000 trials × 5 robots, D-RPGO) in under 60 s on 2 cores,
// with near-linear scaling. Measured as trials per second of `batch` (D-RPGO) on Fig. 5's
// 5-robot scenario (configs/knuth2013/fig5.yaml), with 1 and 2 worker threads.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "datasets/io/measurement_io.h"
#include "datasets/sim/seed.h"
#include "datasets/sim/simulator.h"
#include "pipeline/batch.h"
#include "pipeline/config.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;
constexpr int kTrials = 24;

const std::vector<fs::path>& Trials() {
  static const std::vector<fs::path> trials = [] {
    const fs::path config = fs::path(MRLOC_CONFIG_DIR) / "knuth2013/fig5.yaml";
    const SimOptions o = LoadSimulateOptions(config, {{"robots", "5"}});
    std::vector<fs::path> t;
    for (int i = 0; i < kTrials; ++i) {
      t.push_back(fs::temp_directory_path() / "mrloc_bench_fig5" / ("trial_" + std::to_string(i)));
      WriteMeasurementSet(t.back(), Simulate(o, TrialSeed(5, static_cast<std::uint64_t>(i))));
    }
    return t;
  }();
  return trials;
}

void BM_Fig5BatchDrpgo(benchmark::State& state) {
  const fs::path out = fs::temp_directory_path() / "mrloc_bench_fig5_out";
  BatchRequest r;
  r.trials = Trials();
  r.estimators = {"drpgo"};
  r.config = fs::path(MRLOC_CONFIG_DIR) / "knuth2013/fig5.yaml";
  r.jobs = static_cast<int>(state.range(0));
  r.bootstrap = 200;
  r.out = out;
  for (auto _ : state) {
    state.PauseTiming();
    fs::remove_all(out);
    state.ResumeTiming();
    RunBatch(r, {});
  }
  state.SetItemsProcessed(state.iterations() * kTrials);  // items/s = trials per second
}
BENCHMARK(BM_Fig5BatchDrpgo)->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

}  // namespace
}  // namespace mrloc
