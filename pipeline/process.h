// mrloc process RUN_DIR --out DIR: a recorded run through every stage (docs/run-format.md):
// odometry fusion, detection and relative poses, ground truth, the measurement set and its
// projections, the estimators, evaluation and a report. Stages are cached by a fingerprint of
// their inputs and options; a stage reruns only when those changed.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "estimate/registry.h"
#include "pipeline/commands.h"
#include "pipeline/stage.h"

namespace mrloc {

struct ProcessRequest {
  std::filesystem::path run_dir;
  std::filesystem::path out;
  std::vector<std::string> estimators = DefaultEstimators();  // registered names (estimate/registry.h)
  // pose (the relative poses as measured) and their projections
  std::vector<std::string> variants{"pose", "orientation", "position", "bearing", "distance"};
  std::optional<std::filesystem::path> config;  // estimator sections
  int jobs = 0;                 // worker threads for detection and estimation; 0 = every core
  bool force = false;           // rerun every stage
  bool estimate = true;         // false: stop after the measurement sets (mrloc batch does the rest)
  int plot_robot = 1;           // the robot drawn in paths.png and listed first
};

struct ProcessReport {
  std::vector<StageStatus> stages;
  std::vector<std::string> warnings;  // counted problems, one line each
  int robots = 0;
  int steps = 0;                      // K + 1
  long inter_robot_rows = 0;
  long landmark_rows = 0;             // landmark sightings in the measurement set (all types)
  long truth_rows = 0;
  std::filesystem::path measurements; // OUT/measurements/pose
  std::string markdown;               // the report's error table
};

ProcessReport RunProcess(const ProcessRequest& request, const CommandIo& io);

}  // namespace mrloc
