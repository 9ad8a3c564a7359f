#include "estimate/estimator.h"

#include <stdexcept>

#include "estimate/common/check.h"
#include "estimate/common/error.h"
#include "estimate/graph/noise.h"

namespace mrloc {

std::string_view ToString(Termination t) {
  switch (t) {
    case Termination::kNotIterative: return "not_iterative";
    case Termination::kGradientTolerance: return "gradient_tolerance";
    case Termination::kMaxIterations: return "max_iterations";
    case Termination::kNoProgress: return "no_progress";
    case Termination::kFunctionTolerance: return "function_tolerance";
    case Termination::kStepTolerance: return "step_tolerance";
  }
  return "unknown";
}

std::string DescribeTraits(const EstimatorTraits& t) {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (on) s += (s.empty() ? "" : ", ") + std::string(name);
  };
  add(t.uses_inter_robot, "inter-robot");
  add(t.uses_landmarks, "landmarks");
  add(t.distributed, "distributed");
  add(t.gives_covariance, "covariance");
  add(t.gives_smoothed, "smoothed");
  add(t.pose_only, "pose only");
  return s.empty() ? "none" : s;
}

RunResult RunEstimator(Estimator& estimator, const MeasurementSet& set,
                       const StepProgress& progress) {
  if (!set.landmark_rows.empty() && !estimator.UsesLandmarks())
    throw UsageError(estimator.Name() + " does not use landmark sightings; run it without --landmarks");
  RunResult result;
  const auto steps = set.RowsByStep();
  const int K = static_cast<int>(steps.size()) - 1;
  estimator.Reset({set.initial, set.initial_cov});
  result.steps.reserve(steps.size());
  for (int k = 0; k <= K; ++k) {
    StepOutput out = estimator.Step({k, steps[k]});
    MRLOC_CHECK(out.T_0i.size() == set.initial.size(),
                estimator.Name() << " returned " << out.T_0i.size() << " robots at step " << k);
    for (auto& [robot, T] : out.T_0i) {
      MRLOC_CHECK(set.initial.count(robot), "unknown robot " << robot);
      result.estimates.emplace_hint(result.estimates.end(), PoseId{robot, k}, T);
    }
    for (const auto& [robot, P] : out.cov) {
      // A covariance the formats refuse (docs/formats.md §2.1) would make the estimates file
      // unreadable, and one such run would stop a whole batch's evaluation: the run fails here.
      if (const std::string why = CovarianceProblem(P, 6); !why.empty())
        throw std::runtime_error(estimator.Name() + ": robot " + std::to_string(robot) + "'s estimate at step " +
                                 std::to_string(k) + " has an unusable covariance (" + why +
                                 "): the estimator broke down numerically");
      result.covariances.emplace_hint(result.covariances.end(), PoseId{robot, k}, P);
    }
    out.T_0i.clear();
    out.cov.clear();
    result.steps.push_back(std::move(out));
    if (progress) progress(k, K);
  }
  result.smoothed = estimator.Smoothed();
  return result;
}

Mat6 InitialCovariance(const std::map<int, Mat6>& cov, int robot, double known_prior_sigma) {
  const auto it = cov.find(robot);
  return it != cov.end() ? it->second : Mat6(Mat6::Identity() * (known_prior_sigma * known_prior_sigma));
}

}  // namespace mrloc
