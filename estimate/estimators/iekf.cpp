#include "estimate/estimators/iekf.h"

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/estimators/local_graph.h"
#include "estimate/graph/gate.h"

namespace mrloc {

Iekf::Iekf(IekfOptions options) : options_(std::move(options)) { options_.Validate(); }

void Iekf::Reset(const Priors& priors) { filter_.Reset(priors, options_.known_prior_sigma); }

StepOutput Iekf::Step(const StepInput& in) {
  RequireCovariances(in, "iekf");
  if (in.k > 0) filter_.Predict(in);
  for (const InterRobotRow& r : in.rows.inter_robot) {
    MRLOC_CHECK(filter_.Has(r.observer) && filter_.Has(r.target), "unknown robot in a row of step " << in.k);
    const FilterRow row = MakeFilterRow(r.observer, r.target, r.z, false, 0, Vec3::Zero(), r.cov);
    filter_.Update(std::span(&row, 1));
  }
  StepOutput out;
  for (const FilterRow& row : filter_.LandmarkRows(in, options_.landmark_gate, &out.landmarks_gated))
    filter_.Update(std::span(&row, 1));
  filter_.Report(&out);
  return out;
}

}  // namespace mrloc
