#include "estimate/estimators/depgo.h"

namespace mrloc {

DrpgoOptions DepgoOptions::Local() const {
  DrpgoOptions o;
  o.landmark_gate = landmark_gate;
  o.weighting = weighting;
  o.known_prior_sigma = known_prior_sigma;
  return o;
}

Depgo::Depgo(DepgoOptions options) : impl_((options.Validate(), options.Local()), options.solver, "depgo") {}

}  // namespace mrloc
