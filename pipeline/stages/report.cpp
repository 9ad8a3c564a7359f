// Stage 7: evaluation (evaluate/errors.h) of every estimate against the set's truth →
// errors.csv, the per-robot table and report.md (evaluate/report.h), and paths.png.
#include "datasets/io/csv.h"
#include "datasets/io/measurement_io.h"
#include "estimate/registry.h"
#include "evaluate/errors.h"
#include "evaluate/plot.h"
#include "evaluate/report.h"
#include "evaluate/tables.h"
#include "pipeline/stages/stages.h"

namespace mrloc {
namespace {

// Robot `robot`'s positions in `poses`, steps 0..K.
PlotSeries PathOf(const std::string& label, const PoseTable& poses, int robot, int K) {
  PlotSeries s;
  s.label = label;
  for (int k = 0; k <= K; ++k) {
    const auto it = poses.find(PoseId{robot, k});
    if (it == poses.end()) continue;
    s.x.push_back(it->second.translation().x());
    s.y.push_back(it->second.translation().y());
  }
  return s;
}

}  // namespace

void ReportStage(ProcessContext& c, const MeasurementSet& set, const std::vector<EstimateTask>& tasks,
                 ProcessReport* rep) {
  c.runner.Always("evaluation and report", [&](std::vector<std::string>&) {
    const RunConfig& run = c.run;
    const ProcessRequest& req = c.req;
    const PoseTable& truth = *set.truth;
    const int K = rep->steps - 1;
    std::string errors = "variant,estimator,k,robot,ex,ey,ez,e_pos,e_rot\n";
    std::vector<RunErrorRow> table;
    std::vector<PlotSeries> series{PathOf("true", truth, req.plot_robot, K)};
    for (const auto& t : tasks) {
      const std::string measurements = t.variant == "-" ? "none" : t.variant;
      const PoseTable est = ReadPoseTable(t.out);
      const auto errs = ComputeErrors(truth, est);
      for (const auto& e : errs) {
        CsvLineWriter w(&errors);
        w.Str(measurements).Str(t.estimator).Int(e.id.k).Int(e.id.robot);
        w.Double(e.e_t.x()).Double(e.e_t.y()).Double(e.e_t.z()).Double(e.e_t.norm()).Double(e.e_rot);
        w.End();
      }
      table.push_back({t.estimator, measurements, PerRobotErrors(errs)});
      // Drawn: the non-cooperative baseline and the distributed estimates.
      const EstimatorTraits traits = GetEstimator(t.estimator).traits;
      if (!traits.uses_inter_robot || traits.distributed)
        series.push_back(PathOf(t.variant == "-" ? t.estimator : t.estimator + ", " + t.variant, est, req.plot_robot, K));
    }
    WriteFileAtomic(req.out / "errors.csv", errors);
    PlotOptions po;
    po.title = "robot " + std::to_string(req.plot_robot) + " in the world frame: " + run.name;
    po.x_label = "x (m)";
    po.y_label = "y (m)";
    po.equal_axes = true;  // a metre as long on x as on y
    WriteLinePlot(req.out / "paths.png", series, po);
    std::vector<int> robots;
    for (const auto& rc : run.robots) robots.push_back(rc.id);
    rep->markdown = RunErrorTable(robots, table);
    RunReport r;
    r.name = run.name;
    r.run_dir = req.run_dir.string();
    r.robots = static_cast<int>(run.robots.size());
    r.steps = rep->steps;
    r.dt = run.dt;
    r.inter_robot_rows = rep->inter_robot_rows;
    r.landmark_rows = rep->landmark_rows;
    r.truth_rows = rep->truth_rows;
    r.truth_source = std::string(NameOf(run.truth_source));
    r.plot_robot = req.plot_robot;
    r.error_table = rep->markdown;
    r.warnings = rep->warnings;
    for (const auto& s : rep->stages) r.stages.push_back({s.name, s.cached});
    WriteFileAtomic(req.out / "report.md", FormatRunReport(r));
  });
}

}  // namespace mrloc
