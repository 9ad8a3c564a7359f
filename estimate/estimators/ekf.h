// `ekf`: the centralized EKF that the distributed MAP paper compares against (Nerurkar,
// Roumeliotis & Martinelli 2009, Sec. VI, approach 1; Roumeliotis & Bekey 2002): one filter over
// the joint state of all robots, propagated with every robot's odometry and updated, at each
// step, with all of that step's measurements at once, linearized at the prediction. It reports
// a covariance per estimate.
//
// It shares the state, prediction and update of iekf (joint_filter.h): the error state of the
// weighted cost's local coordinates, F and G of the prediction, the Joseph update with whitened
// residuals and the attitude reset. The difference is the update: iekf processes the rows of a
// step one at a time, relinearizing after each; ekf stacks them, as the paper's EKF (and its
// O(N⁴) cost for N(N−1) measurements per step) assumes; with more rows than states the update
// is computed in information form (joint_filter.cpp), the same in exact arithmetic. Every row
// needs a covariance.
#pragma once

#include "estimate/estimator.h"
#include "estimate/estimators/joint_filter.h"

namespace mrloc {

// The landmark gate and the known prior's sigma (joint_filter.h).
struct EkfOptions : JointFilterOptions {
  void Validate() const { JointFilterOptions::Validate("ekf"); }
};

class Ekf final : public RegisteredEstimator<Ekf> {
 public:
  static constexpr std::string_view kName = "ekf";
  static constexpr std::string_view kDescription =
      "centralized EKF over every robot's pose, one update per step with all its measurements (Nerurkar 2009)";
  static constexpr EstimatorTraits kTraits{.uses_landmarks = true, .gives_covariance = true};
  static constexpr bool kRunByDefault = false;
  using Options = EkfOptions;

  explicit Ekf(EkfOptions options = {});
  void Reset(const Priors& priors) override;
  StepOutput Step(const StepInput& in) override;
  const Eigen::MatrixXd& P() const { return filter_.P(); }

 private:
  EkfOptions options_;
  JointPoseFilter filter_;
};

}  // namespace mrloc
