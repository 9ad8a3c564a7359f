#include "estimate/estimators/dr.h"

#include <algorithm>

#include "estimate/common/check.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

DeadReckoning::DeadReckoning(DeadReckoningOptions options) : options_(options) {
  options_.Validate();
}

void DeadReckoning::Reset(const Priors& priors) {
  T_0i_ = priors.T_0i;
  cov_.clear();
  for (const auto& [robot, T] : T_0i_) cov_[robot].P = PriorCovariance::Initial(priors, robot, options_);
  next_k_ = 0;
}

StepOutput DeadReckoning::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == next_k_, "step " << in.k << " out of order, expected " << next_k_);
  ++next_k_;
  if (options_.NeedsCovariance() && !in.rows.landmark.empty())
    RequireCovariances(in, "dr", options_.CovarianceReason());
  for (const auto& [robot, row] : OdometryRowsOf(in, T_0i_)) {
    T_0i_.at(robot) = T_0i_.at(robot) * row->T_prev_curr;
    if (options_.NeedsCovariance() && row->cov.size() > 0) cov_.at(robot).Propagate(*row, options_);
  }
  StepOutput out;
  // Landmark sightings: each robot's own graph {0, i} (local_graph.h without neighbours).
  std::vector<LandmarkRow> kept;
  out.landmarks_gated = GateLandmarks(
      in.rows.landmark, [&](int robot) -> const SE3& { return T_0i_.at(robot); }, options_.landmark_gate, &kept);
  std::map<int, std::vector<LandmarkRow>> seen;
  for (const LandmarkRow& r : kept) seen[r.observer].push_back(r);
  for (const auto& [robot, rows] : seen) {
    SE3& T = T_0i_.at(robot);
    std::vector<RejectedRow> rejected;
    out.solves.push_back(
        SolveLocalGraph({robot, T, {}, {}, rows, cov_.at(robot).P, {}, in.k}, options_, &T, nullptr, &rejected));
    out.rejected.insert(out.rejected.end(), rejected.begin(), rejected.end());
  }
  std::sort(out.rejected.begin(), out.rejected.end());
  out.T_0i = T_0i_;
  return out;
}

}  // namespace mrloc
