// Stage 6: the estimators on the measurement sets (`mrloc estimate` per run, on the worker pool,
// stopping at the first error). An estimator that ignores inter-robot rows runs once, and on
// each landmark variant if it uses landmarks; the others run on every variant, a pose-only one
// (mrpt) on the pose variant only (registry.h RunsOnVariant).
#include "estimate/graph/variant.h"
#include "estimate/registry.h"
#include "pipeline/stages/stages.h"
#include "pipeline/worker_pool.h"

namespace mrloc {

std::vector<EstimateTask> EstimateTasks(const ProcessRequest& req) {
  std::vector<EstimateTask> tasks;
  for (const auto& e : req.estimators) {
    const EstimatorTraits traits = GetEstimator(e).traits;
    if (!traits.uses_inter_robot) tasks.push_back({"-", e, req.out / "estimates" / (e + ".csv")});
    for (const auto& v : req.variants)
      if ((traits.uses_inter_robot || (traits.uses_landmarks && VariantUsesLandmarks(v))) && RunsOnVariant(e, v))
        tasks.push_back({v, e, req.out / "estimates" / (v + "_" + e + ".csv")});
  }
  return tasks;
}

void EstimateStage(ProcessContext& c, const std::vector<EstimateTask>& tasks, const ProcessReport& report) {
  const ProcessRequest& req = c.req;
  Fingerprint fp;
  fp.Add("estimates v1").Add(c.upstream.Hex());
  for (const auto& t : tasks) fp.Add(t.variant + "/" + t.estimator);
  if (req.config) fp.File(*req.config);
  c.runner.Cached("estimators (" + std::to_string(tasks.size()) + " runs)", req.out / "estimates", fp.Hex(),
                  [&](std::vector<std::string>&) {
                    ParallelFor(static_cast<long>(tasks.size()), req.jobs, OnError::kStop, [&](long i, int) {
                      const EstimateTask& t = tasks[i];
                      EstimateRequest er;
                      er.meas_dir = t.variant == "-" || t.variant == "pose" ? report.measurements
                                                                            : req.out / "measurements" / t.variant;
                      er.estimator = t.estimator;
                      er.out = t.out;
                      er.config = req.config;
                      er.landmarks = VariantUsesLandmarks(t.variant);
                      RunEstimate(er, CommandIo{nullptr, false});
                    });
                  });
}

}  // namespace mrloc
