// The commands that exchange data with the field's tools (docs/formats.md §10):
// `mrloc export INPUT... --format tum|kitti|g2o --out DIR` and `mrloc import g2o FILE --out DIR`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "datasets/io/g2o_io.h"
#include "pipeline/commands.h"

namespace mrloc {

// tum, kitti: each INPUT is a pose file (estimates or truth, formats.md §3) or a directory: a
// `mrloc process` output (its estimates/*.csv and measurements/pose/truth.csv) or a measurement
// set (its truth.csv). Each robot of each file becomes DIR/<file stem>_robot<i>.txt.
// g2o: one INPUT, a measurement set or a process output (its measurements/pose), becomes
// DIR/graph.g2o and DIR/graph_ids.csv (FormatG2o).
// DIR/export.yaml records the values in effect and every file written.
struct ExportRequest {
  std::vector<std::filesystem::path> inputs;
  std::string format;             // tum | kitti | g2o
  std::filesystem::path out;
  std::optional<double> dt;       // tum: s per step; default the set's meta.yaml dt, else 1 (steps)
};
struct ExportReport {
  std::vector<std::filesystem::path> written;
  double dt = 1;                  // tum: the step used for timestamps
  std::string dt_source;          // "--dt", the meta.yaml it came from, or "none: timestamps are steps"
  std::map<std::string, long> skipped;  // g2o: rows without a g2o edge, by file and type
  bool prior_covariance_dropped = false;
};
ExportReport RunExport(const ExportRequest& request, const CommandIo& io);

// mrloc import g2o FILE --out MEAS_DIR (G2oToMeasurementSet): the set, with meta.yaml recording
// the source, the robot → vertex id map (g2o_ids), the anchors, the sigmas and the other tags.
struct ImportG2oRequest {
  std::filesystem::path file;
  std::filesystem::path out;
  G2oReadOptions read;
  G2oImportOptions import;
};
struct ImportG2oReport {
  int dim = 3;
  long vertices = 0;
  long edges = 0;
  std::vector<long> anchors;
  std::map<std::string, long> other;  // lines of other tags, by tag: reported, not converted
};
ImportG2oReport RunImportG2o(const ImportG2oRequest& request);

}  // namespace mrloc
