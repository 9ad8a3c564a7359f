// Projection of pose measurements to their parts (docs/formats.md §2, `mrloc project`): the
// orientation R_ij, the position t_ij, the bearing t_ij/‖t_ij‖ or the distance ‖t_ij‖, as in
// the experiments of Knuth & Barooah Sec. 7 ("obtained by projecting the relative pose").
#pragma once

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Replaces every inter-robot pose row by its `to` part, and its covariance, if it has one, by the
// covariance of that part (ProjectPoseCovariance, noise.h); other rows are kept as they are.
// `to` must not be kPose (CHECK). A pose with zero translation has no bearing: InputError at
// its source line.
MeasurementSet ProjectMeasurementSet(const MeasurementSet& set, MeasurementType to);

}  // namespace mrloc
