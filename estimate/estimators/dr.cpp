#include "estimate/estimators/dr.h"

#include "estimate/common/check.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

DeadReckoning::DeadReckoning(DeadReckoningOptions options) : options_(options) {
  options_.Validate();
}

void DeadReckoning::Reset(const std::map<int, SE3>& initial) {
  T_0i_ = initial;
  next_k_ = 0;
}

StepOutput DeadReckoning::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order, expected " << next_k_);
  ++next_k_;
  for (const auto& [robot, z] : OdometryOf(in, T_0i_)) T_0i_.at(robot) = T_0i_.at(robot) * *z;
  StepOutput out;
  // Landmark sightings: each robot's own graph {0, i} (local_graph.h without neighbours).
  std::vector<LandmarkRow> kept;
  out.landmarks_gated = GateLandmarks(
      in.rows.landmark, [&](int robot) -> const SE3& { return T_0i_.at(robot); }, options_.landmark_gate, &kept);
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : kept) seen[r.observer].push_back(r);
  for (const auto& [robot, rows] : seen) {
    SE3& T = T_0i_.at(robot);
    out.solves.push_back(SolveLocalGraph({robot, T, {}, {}, rows}, options_.descent, &T));
  }
  out.T_0i = T_0i_;
  return out;
}

}  // namespace mrloc
