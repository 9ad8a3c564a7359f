// report.md of `mrloc process` (docs/run-format.md §Outputs): what the run held, the per-robot
// error table, the paths plot, every warning, and the stages with what was cached.
#pragma once

#include <string>
#include <vector>

namespace mrloc {

struct RunReport {
  std::string name;          // the run's name
  std::string run_dir;
  int robots = 0;
  int steps = 0;             // K + 1
  double dt = 0;
  long inter_robot_rows = 0;
  long landmark_rows = 0;
  long truth_rows = 0;
  std::string truth_source;  // overhead | file
  int plot_robot = 1;        // drawn in paths.png
  std::string error_table;   // RunErrorTable
  std::vector<std::string> warnings;
  struct Stage {
    std::string name;
    bool cached = false;
  };
  std::vector<Stage> stages;
};

std::string FormatRunReport(const RunReport& report);

}  // namespace mrloc
