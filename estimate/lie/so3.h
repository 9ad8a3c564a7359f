// SO(3), the rotation group, as a concrete double type.
//
// Perturbations are on the right (local frame): R ⊕ δ = R·Exp(δ), b ⊖ a = Log(a⁻¹·b). This is the
// retraction of Knuth & Barooah eq. (6), R exp(Rᵀξ) with Rᵀξ = hat(δ), and their metric (10),
// ½Tr(ξᵀξ) = ‖δ‖². Every optional Jacobian J_out_in is d(out ⊖ out₀)/dδ_in for in ⊕ δ_in
// (manif's convention); pass nullptr (the default) to skip it.
#pragma once

#include "estimate/lie/types.h"

namespace mrloc {

// R_uv: rotates a vector expressed in frame v into frame u (v_u = R_uv v_v).
class SO3 {
 public:
  SO3() : R_(Mat3::Identity()) {}

  static SO3 Identity() { return SO3(); }
  // From a rotation matrix; CHECKs that it is orthonormal with det +1 to 1e-6.
  static SO3 FromMatrix(const Mat3& R);
  // From a quaternion (Hamilton, w + xi + yj + zk), normalised here; CHECKs a non-zero norm.
  static SO3 FromQuaternion(double qw, double qx, double qy, double qz);
  static SO3 FromQuaternion(const Eigen::Quaterniond& q);
  // Rotation of `angle` radians about `axis` (normalised here).
  static SO3 FromAxisAngle(const Vec3& axis, double angle);

  // Unit quaternion in the canonical sign: qw >= 0; when qw == 0, the first non-zero of
  // (qx, qy, qz) is positive.
  Eigen::Quaterniond ToQuaternion() const;
  const Mat3& matrix() const { return R_; }

  // hat(w) v = w × v.
  static Mat3 Hat(const Vec3& w);
  // Inverse of Hat on the skew-symmetric part of M.
  static Vec3 Vee(const Mat3& M);

  // Exp(w) = exp(hat(w)), Rodrigues; J_out_w = Jr(w).
  static SO3 Exp(const Vec3& w, Mat3* J_out_w = nullptr);
  // Log ∈ the closed ball of radius π; stable near 0 and near π. J_out_self = Jr⁻¹(Log).
  Vec3 Log(Mat3* J_out_self = nullptr) const;
  // Rotation angle ‖Log‖ ∈ [0, π].
  double Angle() const;

  SO3 Inverse(Mat3* J_out_self = nullptr) const;
  SO3 Compose(const SO3& b, Mat3* J_out_self = nullptr, Mat3* J_out_b = nullptr) const;
  SO3 operator*(const SO3& b) const { return SO3(R_ * b.R_); }
  // R·p.
  Vec3 Act(const Vec3& p, Mat3* J_out_self = nullptr, Mat3* J_out_p = nullptr) const;
  Vec3 operator*(const Vec3& p) const { return R_ * p; }

  // R·Exp(d).
  SO3 Plus(const Vec3& d, Mat3* J_out_self = nullptr, Mat3* J_out_d = nullptr) const;
  // Log(b⁻¹·this).
  Vec3 Minus(const SO3& b, Mat3* J_out_self = nullptr, Mat3* J_out_b = nullptr) const;

  // Right Jacobian Jr(w) and its inverse; Jl(w) = Jr(-w).
  static Mat3 RightJacobian(const Vec3& w);
  static Mat3 RightJacobianInverse(const Vec3& w);
  static Mat3 LeftJacobian(const Vec3& w) { return RightJacobian(-w); }
  static Mat3 LeftJacobianInverse(const Vec3& w) { return RightJacobianInverse(-w); }

  // Geodesic distance d(p, q) = ‖Log(pᵀq)‖ (Knuth & Barooah eq. (2)), in [0, π].
  static double Distance(const SO3& p, const SO3& q);

  bool IsApprox(const SO3& other, double tol = 1e-12) const;

 private:
  explicit SO3(const Mat3& R) : R_(R) {}
  Mat3 R_;
};

}  // namespace mrloc
