// A measurement's noise model: its covariance in the measurement's own tangent space
// (docs/formats.md §2.1), carried with every row from the sensors to the estimators. Right
// perturbations everywhere:
//   pose         6×6 of ξ = [ρ; φ] in T·Exp(ξ)
//   orientation  3×3 of φ in R·Exp(φ)
//   position     3×3 of δ in t + δ (observer frame)
//   bearing      2×2 of β in τ ⊕ β = (τ + B(τ)β)/‖τ + B(τ)β‖, B(τ) the tangent basis below
//   distance     1×1 of δ in d + δ
// An empty covariance means none was given: the papers' unit weights.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "estimate/graph/measurement.h"

namespace mrloc {

using Covariance = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

// The tangent dimension of a measurement type: 6, 3, 3, 2, 1.
int TangentDim(MeasurementType type);
// Cells of its upper triangle: 21, 6, 6, 3, 1.
inline int TriangleCells(int dim) { return dim * (dim + 1) / 2; }

// The tangent basis of the unit vector τ: b1 = (e × τ)/‖e × τ‖ with e the coordinate axis least
// aligned with τ (the first of the smallest |τ_e|), b2 = τ × b1. Columns b1, b2; (b1, b2, τ) is
// right-handed and orthonormal.
Eigen::Matrix<double, 3, 2> BearingBasis(const Vec3& tau);

// The covariance of ProjectPose(z, to) when z has covariance `cov` (first order, the Jacobian of
// each part at z): orientation Σφφ; position R Σρρ Rᵀ; bearing BᵀR Σρρ RᵀB/‖t‖²; distance
// τᵀR Σρρ Rᵀτ. nullopt where ProjectPose has none (a bearing of a zero translation).
std::optional<Covariance> ProjectPoseCovariance(const PoseMeasurement& z, const Mat6& cov, MeasurementType to);

// The smallest variance a covariance may have in any direction: σ = 1e-12 (a picometre, a
// picoradian), finer than any sensor; below it the information matrix (≥ 1e24) swamps every other
// term of a cost in double precision.
inline constexpr double kMinCovarianceEigenvalue = 1e-24;
// The largest condition number λmax/λmin a covariance may have: beyond it the matrix is singular
// in double precision and its inverse meaningless.
inline constexpr double kMaxCovarianceCondition = 1e15;

// Empty if `cov` is dim×dim, finite, free of subnormal entries, symmetric (to 1e-9 of its largest
// entry) and positive definite with every eigenvalue ≥ kMinCovarianceEigenvalue and a condition
// number ≤ kMaxCovarianceCondition; otherwise what is wrong, for an error message.
std::string CovarianceProblem(const Covariance& cov, int dim);

// The upper triangle row by row, and back (symmetric).
std::vector<double> UpperTriangle(const Covariance& cov);
Covariance FromUpperTriangle(const std::vector<double>& cells, int dim);

// The covariance of T_a·T_ab, first order, when T_a·Exp(ξa) and T_ab·Exp(ξb) are independent:
// T_a Exp(ξa) T_ab Exp(ξb) = T_a T_ab Exp(Ad(T_ab⁻¹)ξa) Exp(ξb), so
// P = Ad(T_ab⁻¹) P_a Ad(T_ab⁻¹)ᵀ + P_ab (dead reckoning's propagation).
Mat6 ComposeCovariance(const Mat6& P_a, const SE3& T_ab, const Mat6& P_ab);

// diag(R, I): maps ξ = [ρ; φ] of T·Exp(ξ) to the retraction's [δ_t; δ_R] (δ_t = Rρ, δ_R = φ) when R
// is T's rotation, and a measured pose's ξ to its residual (r ≈ Aξ, cost.h). Rᵀ gives the inverse.
inline Mat6 RotationBlockDiag(const Mat3& R) {
  Mat6 A = Mat6::Identity();
  A.topLeftCorner<3, 3>() = R;
  return A;
}

// L with LᵀL = cov⁻¹ (the square-root information), so that ‖L r‖² = rᵀ cov⁻¹ r. CHECKs that
// cov is positive definite.
Covariance SqrtInformation(const Covariance& cov);

}  // namespace mrloc
