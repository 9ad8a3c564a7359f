// The joint error-state Kalman filter over every robot's pose, shared by iekf (iekf.h: one
// measurement at a time) and ekf (ekf.h: all of a step's measurements in one update). The state,
// error state, prediction, update, injection and reset are those derived in iekf.h:
//   state   q_i (unit quaternion), t_i (frame 0) per robot; error e_i = [δt_i; δθ_i] with
//           t = t̂ + δt, R = R̂·Exp(δθ) — the local coordinates of the weighted cost (cost.h);
//   predict e ← F e + G ν, F = [I, −R̂[t_Û]×; 0, R_Ûᵀ], G = [R̂⁺, 0; 0, I];
//   update  whitened residuals r and Jacobians H of the weighted cost's edges (unit noise):
//           S = HPHᵀ + I, K = PHᵀS⁻¹, δ = −Kr, Joseph form, injection, and the attitude reset
//           P ← Γ P Γᵀ, Γ_i = blockdiag(I, AttitudeResetJacobian(δθ_i)).
// Reported covariance: of ξ in T̂·Exp(ξ), Cov(ξ) = A P_ii Aᵀ, A = diag(R̂ᵀ, I).
#pragma once

#include <map>
#include <span>
#include <vector>

#include "estimate/estimator.h"
#include "estimate/graph/cost.h"
#include "estimate/graph/epgo_cost.h"

namespace mrloc {

// The attitude reset's Jacobian ∂θ'/∂θ at θ = δθ, for the error after the injection
// q̂⁺ = q̂ ⊗ δq(δθ), δq(θ) = normalize([1; ½θ]): δq(θ') = δq(δθ)⁻¹ ⊗ δq(θ). In Gibbs vectors
// (½θ), with a = ½δθ, it is exactly (I − [a]×)/(1 + ‖a‖²); Solà (2017, eq. 287) keeps the first
// order, I − [a]×. The factor keeps its singular values ≤ 1: without it a gross outlier's large
// correction multiplies P by up to 1 + ‖a‖², and repeated ones drive it indefinite.
Mat3 AttitudeResetJacobian(const Vec3& delta_theta);

// The options iekf and ekf share (each names itself in Validate's messages).
struct JointFilterOptions {
  // rad; > 0: leave out landmark sightings further than this from the prediction's direction
  // (graph/gate.h); 0: use every sighting
  double landmark_gate = 0;
  // m and rad per axis: the initial covariance of a robot whose initial pose has none (known)
  double known_prior_sigma = CostOptions{}.known_prior_sigma;
  // χ² innovation gate quantile p in (0, 1); 0: off. A row whose innovation r has
  // rᵀ(H P Hᵀ + I)⁻¹r > χ²_d(p) (whitened: R = I) is left out of the update (docs/estimators.md)
  double chi2_gate = 0;

  // Throws UsageError naming the first bad field; `who` names the estimator.
  void Validate(const char* who) const;
  void VisitFields(FieldVisitor& v) {
    v("landmark_gate", landmark_gate);
    v("known_prior_sigma", known_prior_sigma);
    v("chi2_gate", chi2_gate);
  }
};

// One measurement for an update: its whitened cost edge (variable 0 is robot_u, 1 robot_v) and
// the robots at its ends; robot_v = 0 for a landmark (a known frame).
struct FilterRow {
  CostEdge edge;
  int robot_u = 0;
  int robot_v = 0;
  RejectedRow id{};  // the row it came from, should a gate reject it
};

// The whitened cost edge of a measurement z (covariance cov) from robot_u to robot_v, or to the
// landmark p_0l when kind is kLandmark (BuildCost with covariance weighting, graph.h).
FilterRow MakeFilterRow(int robot_u, int robot_v, const Measurement& z, bool landmark, int landmark_id,
                        const Vec3& p_0l, const Covariance& cov);

class JointPoseFilter {
 public:
  // Every robot's prior; a robot without a covariance gets known_prior_sigma² per axis.
  void Reset(const Priors& priors, double known_prior_sigma);
  // Composes each robot's inter-time row of step in.k (k > 0) and propagates P.
  void Predict(const StepInput& in);
  // One update with `rows` stacked, linearized at the current estimate. With `part` (in the error
  // state's coordinates, P's size): a part of the prior covariance carried through the same gain,
  // part ← Γ((I − KH) part (I − KH)ᵀ + KKᵀ)Γᵀ: the posterior's share from that part of the prior
  // and from the rows' noise (split covariance intersection, sci_ekf.h).
  void Update(std::span<const FilterRow> rows, Eigen::MatrixXd* part = nullptr);
  // The error-state covariance, block diagonal, of per-robot covariances of ξ (zero where none).
  Eigen::MatrixXd ErrorStateCovariance(const std::map<int, Mat6>& cov) const;
  // Robot's block of an error-state covariance M, as a covariance of ξ in T̂·Exp(ξ).
  Mat6 XiCovarianceOf(int robot, const Eigen::MatrixXd& M) const;
  // The χ² innovation gate of `row` at the current state and covariance (p = 0: passes).
  bool InnovationPasses(const FilterRow& row, double p) const;
  bool Has(int robot) const { return index_.count(robot) > 0; }
  SE3 Pose(int robot) const { return x_[static_cast<std::size_t>(index_.at(robot))].ToSE3(); }
  // Every robot's pose and covariance (of ξ in T̂·Exp(ξ)).
  void Report(StepOutput* out) const;
  // The joint error-state covariance, blocks in robot id order.
  const Eigen::MatrixXd& P() const { return P_; }
  // The joint covariance of every robot's ξ (in T̂_i·Exp(ξ_i)), blocks in robot id order, cross
  // blocks included: the getter reads it at the current estimate, the setter replaces P with it.
  Eigen::MatrixXd XiCovariance() const;
  void SetXiCovariance(const Eigen::MatrixXd& S);
  // The rows of step in.k's inter-robot measurements (CHECKs that both robots are known).
  std::vector<FilterRow> InterRobotRows(const StepInput& in) const;
  // The rows of step in.k's landmark sightings, gated against the current estimate by `gate`
  // (graph/gate.h); *gated receives how many were left out.
  std::vector<FilterRow> LandmarkRows(const StepInput& in, double gate, long* gated) const;

 private:
  int Block(int robot) const { return 6 * index_.at(robot); }
  // The rows' stacked whitened residuals r and Jacobians H in the state's error coordinates at
  // the current state (H has no rows when the rows have none).
  void Linearize(std::span<const FilterRow> rows, Eigen::MatrixXd* H, Eigen::VectorXd* r) const;
  std::map<int, int> index_;  // robot → its block
  std::vector<QuatPose> x_;   // by block
  Eigen::MatrixXd P_;
};

// One robot's own landmark sightings of a step (a filter of that robot alone): gated by `gate`
// (rad) against *T (graph/gate.h), then applied one at a time by the update above from (*T, *P),
// P of ξ in T·Exp(ξ). With `part` (of ξ too), that share of *P is carried through the same gains
// with the rows' noise (Update's part). Returns how many the gate left out.
long UpdateOwnLandmarks(int robot, std::span<const LandmarkRow> rows, double gate, SE3* T, Mat6* P,
                        Mat6* part = nullptr);

}  // namespace mrloc
