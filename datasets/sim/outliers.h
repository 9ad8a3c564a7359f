// Planted gross errors for outlier-rejection studies (docs/formats.md §5, docs/estimators.md
// "Outlier rejection"). A chosen fraction of a set's inter-robot rows is replaced by errors of the
// kinds real recordings show:
//   wrong_robot  the row keeps its measurement but names another robot as the target (a misread
//                barcode or tag id); needs 3 or more robots
//   flip         pose and orientation: the other branch of the planar-target (IPPE) ambiguity,
//                the target's rotation reflected about the line of sight; position and bearing:
//                the direction reversed (MR.CLAM's bearings off by π); a distance cannot flip and
//                gets a uniform value instead
//   uniform      a uniform random value of the row's type: a rotation uniform on SO(3), a
//                translation uniform in the cube [−range, range]³, a bearing uniform on the
//                sphere, a distance uniform in [0, range]
//   mixed        each outlier one of the kinds that apply to it, at random
// The outliers come from their own random stream, so a set's inliers are the same rows, with the
// same noise, at every fraction.
#pragma once

#include <cstdint>
#include <vector>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

struct OutlierOptions {
  double fraction = 0;                      // fraction of the inter-robot rows made outliers, [0, 0.9]
  OutlierKind kind = OutlierKind::kMixed;   // wrong_robot | flip | uniform | mixed
  double range = 7.0;                       // m: the scale of uniform translations and distances
};

// The IPPE flip of a relative pose T_ij: with n the target axis (±x, ±y, ±z of R_ij) that faces
// the observer most and v = t/‖t‖, the rotation becomes Exp(2θ·â)·R_ij, â = n × (−v)/‖·‖,
// θ = max(∠(n, −v), 15°): n is mirrored about the line of sight, by at least 30°. The
// translation is kept.
SE3 FlipPose(const SE3& T_ij);

// Replaces round(fraction · rows) of set->inter_robot, chosen uniformly, by outliers (above), and
// returns them, in row order, with line = source_line. `robots` is the team size. The rows must
// carry their source_line.
std::vector<OutlierRow> InjectOutliers(const OutlierOptions& options, int robots, std::uint64_t seed,
                                       MeasurementSet* set);

}  // namespace mrloc
