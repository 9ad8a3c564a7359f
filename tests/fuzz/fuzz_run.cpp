// run.yaml (docs/run-format.md) and the streams it names: LoadRunConfig, then each robot's
// odometry, gyro and visual-odometry files and the ground-truth file through their readers.
// Samples that come back are finite, and truth quaternions unit.
#include <cmath>

#include "datasets/io/truth.h"
#include "datasets/odometry/diff_drive.h"
#include "pipeline/run.h"
#include "tests/fuzz/fuzz_util.h"

using namespace mrloc;

MRLOC_FUZZ_TARGET {
  const auto dir = fuzz::WriteArchive(data, size, {"run.yaml", "odometry.csv", "odometry2.csv", "gyro.csv", "vo.csv",
                                                   "truth.csv", "targets.yaml", "relative.csv"});
  const RunConfig run = LoadRunConfig(dir);
  for (const RunRobotConfig& robot : run.robots) {
    for (const OdometrySample& s : ReadOdometry(run.Path(robot.odometry), robot.odometry_type))
      fuzz::Require(std::isfinite(s.t) && std::isfinite(s.a) && std::isfinite(s.b), "odometry sample not finite");
    if (!robot.gyro.empty())
      for (const OdometrySample& s : ReadGyro(run.Path(robot.gyro)))
        fuzz::Require(std::isfinite(s.t) && std::isfinite(s.a), "gyro sample not finite");
    if (!robot.visual_odometry.empty())
      for (const VisualOdometryRow& r : ReadVisualOdometry(run.Path(robot.visual_odometry)))
        fuzz::Require(std::isfinite(r.t0) && std::isfinite(r.t1) && r.z.allFinite() && r.var.allFinite() &&
                          (r.var.array() > 0).all(),
                      "visual odometry row not finite or variance not positive");
  }
  if (run.truth_source == TruthSource::kFile && !run.truth_file.empty()) {
    long duplicates = 0;
    for (const auto& [robot, samples] : ReadTruthSamples(run.Path(run.truth_file), &duplicates))
      for (const TruthSample& s : samples)
        fuzz::Require(std::isfinite(s.t), "truth time not finite"), fuzz::RequirePose(s.T_world_body, "truth");
  }
}
