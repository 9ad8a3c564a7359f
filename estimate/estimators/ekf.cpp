#include "estimate/estimators/ekf.h"

#include "estimate/estimators/local_graph.h"

namespace mrloc {

Ekf::Ekf(EkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Ekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Ekf::Step(const StepInput& in) {
  RequireCovariances(in, "ekf");
  if (in.k > 0) filter_.Predict(in);
  StepOutput out;
  std::vector<FilterRow> rows = filter_.InterRobotRows(in);
  for (FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated))
    rows.push_back(std::move(row));
  filter_.Update(rows);
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
