// Dead reckoning (`dr`): every robot composes its k = 0 prior with its own inter-time
// measurements, T_0i(k) = T_0i(k-1) · T̂_{i(k-1) i(k)} (Knuth & Barooah Sec. 2, Assumption 1).
// Inter-robot measurements are ignored. This is the baseline every estimator is compared with.
//
// With landmarks (`--landmarks`), each robot alone corrects its prediction with its own landmark
// sightings at k: Algorithm 1 on {0, i} with the prior edge (0, i) and the landmark edges (Sec. 8),
// i.e. drpgo's local graph without neighbours. This is the non-cooperative baseline for runs with
// a landmark map; without landmark rows it is plain dead reckoning.
#pragma once

#include "estimate/estimator.h"
#include "estimate/estimators/local_graph.h"

namespace mrloc {

// With landmarks only: Algorithm 1 on each robot's graph {0, i}, as drpgo's (local_graph.h).
struct DeadReckoningOptions : LocalGraphOptions {
  void Validate() const { LocalGraphOptions::Validate("dr"); }
};

class DeadReckoning final : public RegisteredEstimator<DeadReckoning> {
 public:
  static constexpr std::string_view kName = "dr";
  static constexpr std::string_view kDescription =
      "dead reckoning: compose initial.csv with the inter-time measurements";
  static constexpr EstimatorTraits kTraits{.uses_inter_robot = false, .uses_landmarks = true};
  static constexpr bool kRunByDefault = true;
  using Options = DeadReckoningOptions;

  explicit DeadReckoning(DeadReckoningOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;

 private:
  DeadReckoningOptions options_;
  std::map<int, SE3> T_0i_;
  std::map<int, PriorCovariance> cov_;  // covariance weighting of the landmark solves
  int next_k_ = 0;
};

}  // namespace mrloc
