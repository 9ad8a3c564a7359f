#include "estimate/estimators/dr.h"

#include "estimate/common/check.h"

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
  out.T_0i = T_0i_;
  return out;
}

}  // namespace mrloc
