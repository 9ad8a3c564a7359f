// mrloc process: the stages of pipeline/stages/ in order, each through the StageRunner.
#include "pipeline/process.h"

#include <iostream>
#include <sstream>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"
#include "estimate/common/temporary.h"
#include "estimate/graph/variant.h"
#include "pipeline/config.h"
#include "pipeline/stages/stages.h"

namespace mrloc {
namespace {

// OUT/process.yaml: the run's and the estimators' values in effect.
void WriteProcessYaml(const ProcessRequest& req, const RunConfig& run, int steps) {
  std::ostringstream y;
  y << "# mrloc process: the values in effect\nrun_dir: " << req.run_dir.string() << "\n" << RunConfigYaml(run)
    << "process:\n  estimators: [";
  for (size_t i = 0; i < req.estimators.size(); ++i) y << (i ? ", " : "") << req.estimators[i];
  y << "]\n  variants: [";
  for (size_t i = 0; i < req.variants.size(); ++i) y << (i ? ", " : "") << req.variants[i];
  y << "]\n  steps: " << steps << "\n";
  for (const auto& e : req.estimators) y << MakeEstimator(e, req.config).options_yaml;
  WriteFileAtomic(req.out / "process.yaml", y.str());
}

}  // namespace

ProcessReport RunProcess(const ProcessRequest& req, const CommandIo& io) {
  const RunConfig run = LoadRunConfig(req.run_dir);
  for (const auto& v : req.variants) CheckVariant(v, "process");
  for (const auto& e : req.estimators) (void)MakeEstimator(e, req.config);  // validates names and config
  ProcessReport rep;
  rep.robots = static_cast<int>(run.robots.size());
  std::filesystem::create_directories(req.out / "stages");
  RemoveStaleTemporaries(req.out);  // of a process that was killed
  StageRunner runner(req.force, &rep.stages, &rep.warnings, io.log);
  ProcessContext c{run, req, io, runner, req.out / "stages", RunConfigYaml(run), {run.t0, run.dt, run.Tolerance()}, {}};
  c.upstream.Add("measurements v3").Add(c.options);
  for (const auto& v : req.variants) c.upstream.Add(v);

  CheckCalibration(c);
  rep.steps = OdometryStage(c);
  if (rep.steps < 2) throw InputError(run.dir / "run.yaml", 0, "the run has fewer than 2 steps");
  DetectStages(c);
  TruthStage(c, rep.steps);
  const MeasurementSet set = MeasurementStage(c, rep.steps, &rep);
  WriteProcessYaml(req, run, rep.steps);
  if (!req.estimate) return rep;
  const std::vector<EstimateTask> tasks = EstimateTasks(req);
  EstimateStage(c, tasks, rep);
  ReportStage(c, set, tasks, &rep);
  return rep;
}

}  // namespace mrloc
