#include "estimate/estimators/dr.h"

#include "estimate/common/check.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

void DeadReckoningOptions::Validate() const {
  descent.Validate();
  ValidateLandmarkGate(landmark_gate, "dr");
}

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
  MRLOC_CHECK(in.k > 0 || in.rows.inter_time.empty(), "inter-time rows at k = 0");
  std::size_t updated = 0;
  for (const InterTimeRow& r : in.rows.inter_time) {
    auto it = T_0i_.find(r.robot);
    MRLOC_CHECK(it != T_0i_.end(), "unknown robot " << r.robot);
    it->second = it->second * r.T_prev_curr;
    ++updated;
  }
  MRLOC_CHECK(in.k == 0 || updated == T_0i_.size(),
              "step " << in.k << " has inter-time rows for " << updated << " of " << T_0i_.size()
                      << " robots");
  StepOutput out;
  // Landmark sightings: each robot's own graph {0, i} (local_graph.h without neighbours).
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : in.rows.landmark) {
    auto it = T_0i_.find(r.observer);
    MRLOC_CHECK(it != T_0i_.end(), "unknown robot " << r.observer);
    if (LandmarkGatePasses(r, it->second, options_.landmark_gate)) seen[r.observer].push_back(r);
    else ++out.landmarks_gated;
  }
  for (const auto& [robot, rows] : seen) {
    SE3& T = T_0i_.at(robot);
    out.solves.push_back(SolveLocalGraph({robot, T, {}, {}, rows}, options_.descent, &T));
  }
  out.T_0i = T_0i_;
  return out;
}

}  // namespace mrloc
