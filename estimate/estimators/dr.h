// Dead reckoning (`dr`): every robot composes its k = 0 prior with its own inter-time
// measurements, T_0i(k) = T_0i(k-1) · T̂_{i(k-1) i(k)} (Knuth & Barooah Sec. 2, Assumption 1).
// Inter-robot measurements are ignored. This is the baseline every estimator is compared with.
#pragma once

#include "estimate/estimator.h"

namespace mrloc {

struct DeadReckoningOptions {
  // No options; kept so that every estimator is configured the same way.
  void Validate() const {}
};

class DeadReckoning final : public Estimator {
 public:
  explicit DeadReckoning(DeadReckoningOptions options = {});
  std::string Name() const override { return "dr"; }
  void Reset(const std::map<int, SE3>& initial) override;
  StepOutput Step(const StepInput& in) override;

 private:
  DeadReckoningOptions options_;
  std::map<int, SE3> T_0i_;
  int next_k_ = 0;
};

}  // namespace mrloc
