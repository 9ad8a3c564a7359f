// SE(3), rigid transforms, as a concrete double type.
//
// Tangent vectors are ξ = [ρ; φ] (translation first, as Sophus and manif). Perturbations are on
// the right: T ⊕ ξ = T·Exp(ξ). Jacobians J_out_in follow the convention of so3.h.
#pragma once

#include "estimate/lie/so3.h"

namespace mrloc {

// T_uv = (R_uv, t_uv): maps a point expressed in frame v into frame u, p_u = R_uv p_v + t_uv.
class SE3 {
 public:
  SE3() : t_(Vec3::Zero()) {}
  SE3(const SO3& R, const Vec3& t) : R_(R), t_(t) {}

  static SE3 Identity() { return SE3(); }

  const SO3& rotation() const { return R_; }
  const Vec3& translation() const { return t_; }
  Mat4 matrix() const;

  static Mat4 Hat(const Vec6& xi);
  static Vec6 Vee(const Mat4& X);

  // Exp([ρ; φ]) = (Exp(φ), Jl(φ)ρ); J_out_xi = Jr(ξ).
  static SE3 Exp(const Vec6& xi, Mat6* J_out_xi = nullptr);
  // J_out_self = Jr⁻¹(Log).
  Vec6 Log(Mat6* J_out_self = nullptr) const;

  SE3 Inverse(Mat6* J_out_self = nullptr) const;
  SE3 Compose(const SE3& b, Mat6* J_out_self = nullptr, Mat6* J_out_b = nullptr) const;
  SE3 operator*(const SE3& b) const { return SE3(R_ * b.R_, R_ * b.t_ + t_); }
  // T·p = R p + t.
  Vec3 Act(const Vec3& p, Mat36* J_out_self = nullptr, Mat3* J_out_p = nullptr) const;
  Vec3 operator*(const Vec3& p) const { return R_ * p + t_; }

  SE3 Plus(const Vec6& xi, Mat6* J_out_self = nullptr, Mat6* J_out_xi = nullptr) const;
  Vec6 Minus(const SE3& b, Mat6* J_out_self = nullptr, Mat6* J_out_b = nullptr) const;

  // Ad(T) with Ad(T)ξ = vee(T hat(ξ) T⁻¹): [[R, hat(t)R], [0, R]].
  Mat6 Adjoint() const;
  static Mat6 RightJacobian(const Vec6& xi);
  static Mat6 RightJacobianInverse(const Vec6& xi);

  bool IsApprox(const SE3& other, double tol = 1e-12) const;

 private:
  SO3 R_;
  Vec3 t_;
};

}  // namespace mrloc
