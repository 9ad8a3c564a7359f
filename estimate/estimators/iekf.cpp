#include "estimate/estimators/iekf.h"

#include <algorithm>

#include "estimate/estimators/local_graph.h"

namespace mrloc {

Iekf::Iekf(IekfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Iekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Iekf::Step(const StepInput& in) {
  RequireCovariances(in, "iekf", "its noise model (a filter)");
  if (in.k > 0) filter_.Predict(in);
  StepOutput out;
  // One row at a time, each gated on its innovation at the state the previous rows left.
  auto update = [&](const FilterRow& row) {
    if (filter_.InnovationPasses(row, options_.chi2_gate)) filter_.Update(std::span(&row, 1));
    else out.rejected.push_back(row.id);
  };
  for (const FilterRow& row : filter_.InterRobotRows(in)) update(row);
  for (const FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated)) update(row);
  std::sort(out.rejected.begin(), out.rejected.end());
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
