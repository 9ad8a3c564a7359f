// One robot's trajectory in the formats evo and the field's scripts read (docs/formats.md §10):
// TUM, "timestamp tx ty tz qx qy qz qw" per line, and KITTI, the 3×4 matrix [R | t] row-major,
// 12 numbers per line. Both are space separated, one pose per step in step order.
#pragma once

#include <string>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Robot `robot`'s rows of `poses` as TUM lines, timestamp k·dt s with 6 decimals, after a "#"
// header line naming the columns. Empty if the robot has no row.
std::string FormatTum(const PoseTable& poses, int robot, double dt);
// Robot `robot`'s rows of `poses` as KITTI lines (no header: the format has none).
std::string FormatKitti(const PoseTable& poses, int robot);

}  // namespace mrloc
