// The stages of `mrloc process`, in the order pipeline/process.cpp runs them (docs/run-format.md
// §Stages). Each reads the run and the outputs of the stages before it. The cached ones run
// through the StageRunner and write into their own folder: OUT/stages/{odometry, detect_I,
// truth}, OUT/measurements, OUT/estimates.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "datasets/io/steps.h"
#include "estimate/graph/measurement_set.h"
#include "pipeline/detect_command.h"
#include "pipeline/process.h"
#include "pipeline/run.h"
#include "pipeline/stage.h"

namespace mrloc {

struct ProcessContext {
  const RunConfig& run;
  const ProcessRequest& req;
  const CommandIo& io;
  StageRunner& runner;
  std::filesystem::path stages;  // OUT/stages
  std::string options;           // the run's values in effect (RunConfigYaml), in every fingerprint
  StepClock clock;               // the run's steps
  Fingerprint upstream;          // of every stage that feeds the measurement set
};

// Every camera and the target map read and agree with the images (not cached).
void CheckCalibration(ProcessContext& c);
// Wheel odometry (with gyro, VO) → stages/odometry/inter_time.csv with covariances; the steps.
int OdometryStage(ProcessContext& c);
// Each robot's camera → stages/detect_I/inter_robot.csv (pose rows).
void DetectStages(ProcessContext& c);
// A `mrloc detect` request on one of the run's image lists, associated with the run's steps.
DetectRequest RunDetectRequest(const ProcessContext& c, const std::string& images, const std::string& camera,
                               const std::filesystem::path& out);
// Ground truth at steps 0..steps−1 → stages/truth/truth.csv.
void TruthStage(ProcessContext& c, int steps);
// The measurement set OUT/measurements/pose and its projections OUT/measurements/VARIANT;
// returns the set, with the counts in *report.
MeasurementSet MeasurementStage(ProcessContext& c, int steps, ProcessReport* report);

// One estimator run of process: on the pose set or a variant ("-": the estimator ignores
// inter-robot rows and runs once).
struct EstimateTask {
  std::string variant, estimator;
  std::filesystem::path out;   // OUT/estimates/[VARIANT_]ESTIMATOR.csv
};
// The runs, from the estimators' traits.
std::vector<EstimateTask> EstimateTasks(const ProcessRequest& req);
void EstimateStage(ProcessContext& c, const std::vector<EstimateTask>& tasks, const ProcessReport& report);
// errors.csv, paths.png and report.md (not cached).
void ReportStage(ProcessContext& c, const MeasurementSet& set, const std::vector<EstimateTask>& tasks,
                 ProcessReport* report);

}  // namespace mrloc
