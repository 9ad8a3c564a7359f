#include "estimate/estimators/iekf.h"

#include "estimate/estimators/local_graph.h"

namespace mrloc {

Iekf::Iekf(IekfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Iekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Iekf::Step(const StepInput& in) {
  RequireCovariances(in, "iekf");
  if (in.k > 0) filter_.Predict(in);
  for (const FilterRow& row : filter_.InterRobotRows(in)) filter_.Update(std::span(&row, 1));
  StepOutput out;
  for (const FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated))
    filter_.Update(std::span(&row, 1));
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
