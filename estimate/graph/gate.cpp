#include "estimate/graph/gate.h"

#include <cmath>
#include <numbers>
#include <string>

#include "estimate/common/error.h"

namespace mrloc {

bool LandmarkGatePasses(const LandmarkRow& r, const SE3& T_0i, double max_angle) {
  if (max_angle <= 0) return true;
  Vec3 measured;
  if (const auto* b = std::get_if<BearingMeasurement>(&r.z)) measured = b->tau_ij;
  else if (const auto* p = std::get_if<PositionMeasurement>(&r.z)) measured = p->t_ij;
  else return true;  // distance
  const Vec3 predicted = T_0i.rotation().Inverse() * Vec3(r.p_0l - T_0i.translation());
  if (predicted.norm() == 0 || measured.norm() == 0) return true;
  return std::atan2(predicted.cross(measured).norm(), predicted.dot(measured)) <= max_angle;
}

long GateLandmarks(std::span<const LandmarkRow> rows, const std::function<const SE3&(int)>& pose_of,
                   double max_angle, std::vector<LandmarkRow>* kept) {
  long gated = 0;
  for (const LandmarkRow& r : rows) {
    if (LandmarkGatePasses(r, pose_of(r.observer), max_angle)) kept->push_back(r);
    else ++gated;
  }
  return gated;
}

void ValidateLandmarkGate(double gate, const char* who) {
  if (!(gate >= 0 && gate <= std::numbers::pi))
    throw UsageError(std::string(who) + ": landmark_gate must be in [0, pi] rad");
}

}  // namespace mrloc
