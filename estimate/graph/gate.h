// An outlier gate for landmark sightings. Real recordings misread barcodes now and then (MR.CLAM
// Dataset 7: 8 of 16,067 landmark bearings are off by more than 0.5 rad, some by π), and with the
// paper's unweighted cost one such sighting pulls a robot by about its range. A sighting of a
// direction (bearing or position) is gated by the angle between the measured direction and the one
// predicted from the robot's current estimate; distances are not gated.
#pragma once

#include <functional>
#include <span>
#include <vector>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

// Whether sighting r passes a gate of `max_angle` rad with robot pose T_0i; max_angle <= 0: every
// sighting passes. A sighting from the landmark's own position cannot be gated and passes.
bool LandmarkGatePasses(const LandmarkRow& r, const SE3& T_0i, double max_angle);

// The sightings of `rows` that pass the gate against their observer's pose pose_of(observer),
// appended to *kept in order; returns how many were left out. The one gate loop every estimator
// uses.
long GateLandmarks(std::span<const LandmarkRow> rows, const std::function<const SE3&(int)>& pose_of,
                   double max_angle, std::vector<LandmarkRow>* kept);

// Throws UsageError unless 0 <= gate <= π; `who` names the estimator.
void ValidateLandmarkGate(double gate, const char* who);

}  // namespace mrloc
