#include "estimate/estimators/ekf.h"

#include <algorithm>

#include "estimate/estimators/local_graph.h"

namespace mrloc {

Ekf::Ekf(EkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Ekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Ekf::Step(const StepInput& in) {
  RequireCovariances(in, "ekf", "its noise model (a filter)");
  if (in.k > 0) filter_.Predict(in);
  StepOutput out;
  std::vector<FilterRow> all = filter_.InterRobotRows(in);
  for (FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated))
    all.push_back(std::move(row));
  // Each row gated on its own innovation at the prediction, then one update with those kept.
  std::vector<FilterRow> rows;
  for (FilterRow& row : all) {
    if (filter_.InnovationPasses(row, options_.chi2_gate)) rows.push_back(std::move(row));
    else out.rejected.push_back(row.id);
  }
  std::sort(out.rejected.begin(), out.rejected.end());
  filter_.Update(rows);
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
