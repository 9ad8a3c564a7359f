// Issue target: `mrloc estimate --estimator dr` and `mrloc project` on a 5-robot × 10,000-step set
// in under a second. Each stage is timed on its own: reading the set, dead reckoning, writing the
// estimates, and the projection; plus the whole `estimate` command as the CLI runs it.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"
#include "estimate/estimators/dr.h"
#include "estimate/graph/project.h"
#include "pipeline/commands.h"

namespace mrloc {
namespace {

namespace fs = std::filesystem;

const fs::path& SetDir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / "mrloc_bench_5x10000";
    SimOptions o;
    o.robots = 5;
    o.steps = 10000;
    WriteMeasurementSet(d, Simulate(o, 1));
    return d;
  }();
  return dir;
}

void BM_ReadMeasurementSet(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ReadMeasurementSet(SetDir()));
}
BENCHMARK(BM_ReadMeasurementSet)->Unit(benchmark::kMillisecond);

void BM_DeadReckoning(benchmark::State& state) {
  const MeasurementSet set = ReadMeasurementSet(SetDir());
  for (auto _ : state) {
    DeadReckoning dr;
    benchmark::DoNotOptimize(RunEstimator(dr, set));
  }
}
BENCHMARK(BM_DeadReckoning)->Unit(benchmark::kMillisecond);

void BM_WriteEstimates(benchmark::State& state) {
  const MeasurementSet set = ReadMeasurementSet(SetDir());
  DeadReckoning dr;
  const PoseTable est = RunEstimator(dr, set).estimates;
  const fs::path out = fs::temp_directory_path() / "mrloc_bench_dr.csv";
  for (auto _ : state) WritePoseTable(out, est);
}
BENCHMARK(BM_WriteEstimates)->Unit(benchmark::kMillisecond);

void BM_EstimateCommand(benchmark::State& state) {
  EstimateRequest r{SetDir(), "dr", fs::temp_directory_path() / "mrloc_bench_cmd.csv", {}};
  for (auto _ : state) RunEstimate(r, {});
}
BENCHMARK(BM_EstimateCommand)->Unit(benchmark::kMillisecond);

void BM_ProjectCommand(benchmark::State& state) {
  ProjectRequest r{SetDir(), "bearing", fs::temp_directory_path() / "mrloc_bench_bearing"};
  for (auto _ : state) RunProject(r);
}
BENCHMARK(BM_ProjectCommand)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace mrloc
