#include "estimate/estimators/epgo.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/gate.h"

namespace mrloc {

void EpgoOptions::Validate(const char* who) const {
  solver.Validate(who);
  ValidateLandmarkGate(landmark_gate, who);
  if (!(known_prior_sigma > 0)) throw UsageError(std::string(who) + ": known_prior_sigma must be > 0");
}

Epgo::Epgo(EpgoOptions options) : options_(std::move(options)) { options_.Validate(); }

void Epgo::Reset(const Priors& priors) {
  initial_ = priors.T_0i;
  initial_cov_ = priors.cov;
  graph_ = MeasurementGraph();
  values_.clear();
}

StepOutput Epgo::Step(const StepInput& in) {
  MRLOC_CHECK(in.k == graph_.step() + 1, "step " << in.k << " out of order");
  // Warm start: the previous solution, composed with odometry for the new nodes, keeping each
  // chain's quaternion signs continuous.
  const auto odometry = OdometryOf(in, initial_);
  std::map<int, QuatPose> warm;
  for (const auto& [robot, T] : initial_)
    warm[robot] = in.k == 0 ? QuatPose::FromSE3(T)
                            : Compose(values_[graph_.IndexOf({robot, in.k - 1})], *odometry.at(robot));
  StepOutput out;
  std::map<int, SE3> warm_se3;
  for (const auto& [robot, x] : warm) warm_se3[robot] = x.ToSE3();
  const std::size_t old_nodes = graph_.nodes().size();
  out.landmarks_gated = GrowGatedGraph(
      initial_, in.rows, [&](int robot) -> const SE3& { return warm_se3.at(robot); }, options_.landmark_gate,
      &graph_, initial_cov_);
  values_.resize(graph_.nodes().size());
  for (std::size_t u = old_nodes; u < graph_.nodes().size(); ++u) {
    const PoseId id = graph_.nodes()[u];
    values_[u] = id.robot == 0 ? QuatPose{} : warm.at(id.robot);
  }
  EpgoGraphCost g = BuildEpgoCost(graph_, options_.Cost());
  std::vector<QuatPose> x(g.cost.num_nodes());
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) x[g.variable[u]] = values_[u];
  out.solves.push_back(MinimizeEpgo(&g.cost, &x, options_.solver));
  for (std::size_t u = 0; u < g.variable.size(); ++u)
    if (g.variable[u] != kGroundedIndex) values_[u] = x[g.variable[u]];
  for (const auto& [robot, T] : initial_) out.T_0i[robot] = values_[graph_.IndexOf({robot, in.k})].ToSE3();
  return out;
}

}  // namespace mrloc
