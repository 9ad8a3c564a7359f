// outliers.csv (docs/formats.md §2): which inter-robot rows of a simulated set are planted gross
// errors, `line,k,observer,target,type,kind`. Only scoring reads it (batch's rejection precision
// and recall); estimators never do.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Reads `path` against the set's inter-robot rows: each line must name a row of inter_robot.csv
// (its source_line) with the same k, observer, target and type, once, in increasing order; kind is
// wrong_robot, flip or uniform. Every problem is an InputError at its line.
std::vector<OutlierRow> ReadOutliers(const std::filesystem::path& path, const std::vector<InterRobotRow>& rows);
std::string FormatOutliers(const std::vector<OutlierRow>& outliers);

}  // namespace mrloc
