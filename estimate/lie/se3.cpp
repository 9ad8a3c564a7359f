#include "estimate/lie/se3.h"

#include "estimate/lie/series.h"

namespace mrloc {

using namespace lie_detail;

namespace {

// Barfoot's Q(ρ, φ), the upper-right block of the SE(3) left Jacobian (State Estimation for
// Robotics, eq. 7.86).
Mat3 BarfootQ(const Vec3& rho, const Vec3& phi) {
  const double t = phi.norm();
  const Mat3 P = SO3::Hat(phi);
  const Mat3 Rh = SO3::Hat(rho);
  const Mat3 PR = P * Rh;
  const Mat3 RP = Rh * P;
  const Mat3 PRP = PR * P;
  return 0.5 * Rh + ThetaMinusSinOverTheta3(t) * (PR + RP + PRP) +
         QCoefficient2(t) * (P * PR + RP * P - 3 * PRP) +
         QCoefficient3(t) * (PRP * P + P * PRP);
}

}  // namespace

Mat4 SE3::matrix() const {
  Mat4 M = Mat4::Identity();
  M.topLeftCorner<3, 3>() = R_.matrix();
  M.topRightCorner<3, 1>() = t_;
  return M;
}

Mat4 SE3::Hat(const Vec6& xi) {
  Mat4 X = Mat4::Zero();
  X.topLeftCorner<3, 3>() = SO3::Hat(xi.tail<3>());
  X.topRightCorner<3, 1>() = xi.head<3>();
  return X;
}

Vec6 SE3::Vee(const Mat4& X) {
  Vec6 xi;
  xi << X.topRightCorner<3, 1>(), SO3::Vee(X.topLeftCorner<3, 3>());
  return xi;
}

SE3 SE3::Exp(const Vec6& xi, Mat6* J_out_xi) {
  const Vec3 rho = xi.head<3>();
  const Vec3 phi = xi.tail<3>();
  if (J_out_xi) *J_out_xi = RightJacobian(xi);
  return SE3(SO3::Exp(phi), SO3::LeftJacobian(phi) * rho);
}

Vec6 SE3::Log(Mat6* J_out_self) const {
  const Vec3 phi = R_.Log();
  Vec6 xi;
  xi << SO3::LeftJacobianInverse(phi) * t_, phi;
  if (J_out_self) *J_out_self = RightJacobianInverse(xi);
  return xi;
}

SE3 SE3::Inverse(Mat6* J_out_self) const {
  if (J_out_self) *J_out_self = -Adjoint();
  const SO3 Ri = R_.Inverse();
  return SE3(Ri, -(Ri * t_));
}

SE3 SE3::Compose(const SE3& b, Mat6* J_out_self, Mat6* J_out_b) const {
  if (J_out_self) *J_out_self = b.Inverse().Adjoint();
  if (J_out_b) J_out_b->setIdentity();
  return *this * b;
}

Vec3 SE3::Act(const Vec3& p, Mat36* J_out_self, Mat3* J_out_p) const {
  if (J_out_self) {
    J_out_self->leftCols<3>() = R_.matrix();
    J_out_self->rightCols<3>() = -R_.matrix() * SO3::Hat(p);
  }
  if (J_out_p) *J_out_p = R_.matrix();
  return R_ * p + t_;
}

SE3 SE3::Plus(const Vec6& xi, Mat6* J_out_self, Mat6* J_out_xi) const {
  const SE3 E = Exp(xi, J_out_xi);
  if (J_out_self) *J_out_self = E.Inverse().Adjoint();
  return *this * E;
}

Vec6 SE3::Minus(const SE3& b, Mat6* J_out_self, Mat6* J_out_b) const {
  const Vec6 tau = (b.Inverse() * *this).Log();
  if (J_out_self) *J_out_self = RightJacobianInverse(tau);
  if (J_out_b) *J_out_b = -RightJacobianInverse(-tau);
  return tau;
}

Mat6 SE3::Adjoint() const {
  Mat6 A = Mat6::Zero();
  A.topLeftCorner<3, 3>() = R_.matrix();
  A.bottomRightCorner<3, 3>() = R_.matrix();
  A.topRightCorner<3, 3>() = SO3::Hat(t_) * R_.matrix();
  return A;
}

Mat6 SE3::RightJacobian(const Vec6& xi) {
  // Jr(ξ) = Jl(-ξ) = [[Jr(φ), Q(-ρ,-φ)], [0, Jr(φ)]].
  const Vec3 rho = xi.head<3>();
  const Vec3 phi = xi.tail<3>();
  const Mat3 Jr = SO3::RightJacobian(phi);
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = Jr;
  J.bottomRightCorner<3, 3>() = Jr;
  J.topRightCorner<3, 3>() = BarfootQ(-rho, -phi);
  return J;
}

Mat6 SE3::RightJacobianInverse(const Vec6& xi) {
  const Vec3 rho = xi.head<3>();
  const Vec3 phi = xi.tail<3>();
  const Mat3 Ji = SO3::RightJacobianInverse(phi);
  Mat6 J = Mat6::Zero();
  J.topLeftCorner<3, 3>() = Ji;
  J.bottomRightCorner<3, 3>() = Ji;
  J.topRightCorner<3, 3>() = -Ji * BarfootQ(-rho, -phi) * Ji;
  return J;
}

bool SE3::IsApprox(const SE3& other, double tol) const {
  return R_.IsApprox(other.R_, tol) && (t_ - other.t_).norm() <= tol;
}

}  // namespace mrloc
