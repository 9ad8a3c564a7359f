#include "estimate/estimators/ekf.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

Ekf::Ekf(EkfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Ekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Ekf::Step(const StepInput& in) {
  RequireCovariances(in, "ekf");
  if (in.k > 0) filter_.Predict(in);
  StepOutput out;
  std::vector<FilterRow> rows;
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(filter_.Has(r.observer) && filter_.Has(r.target), "unknown robot in a row of step " << in.k);
    rows.push_back(MakeFilterRow(r.observer, r.target, r.z, false, 0, Vec3::Zero(), r.cov));
  }
  for (FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated))
    rows.push_back(std::move(row));
  filter_.Update(rows);
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
