#include "estimate/graph/project.h"

#include "estimate/common/check.h"

namespace mrloc {

MeasurementSet ProjectMeasurementSet(const MeasurementSet& set, MeasurementType to) {
  MRLOC_CHECK(to != MeasurementType::kPose, "projection to pose");
  MeasurementSet out = set;
  for (InterRobotRow& row : out.inter_robot) {
    const auto* pose = std::get_if<PoseMeasurement>(&row.z);
    if (!pose) continue;
    auto z = ProjectPose(*pose, to);
    if (!z) {
      throw InputError(set.source / "inter_robot.csv", row.source_line,
                       "pose of robot " + std::to_string(row.target) + " seen by robot " +
                           std::to_string(row.observer) +
                           " has zero translation, so it has no bearing");
    }
    if (row.cov.size() > 0) row.cov = *ProjectPoseCovariance(*pose, row.cov, to);  // exists where z does
    row.z = *z;  // last: `pose` points into it
  }
  if (out.outliers) {  // the planted rows keep their lines and take their projected type
    for (OutlierRow& o : *out.outliers)
      if (o.type == MeasurementType::kPose) o.type = to;
  }
  return out;
}

}  // namespace mrloc
