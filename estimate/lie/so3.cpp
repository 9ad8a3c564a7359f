#include "estimate/lie/so3.h"

#include <cmath>

#include "estimate/common/check.h"
#include "estimate/lie/series.h"

namespace mrloc {

using namespace lie_detail;

SO3 SO3::FromMatrix(const Mat3& R) {
  MRLOC_CHECK((R.transpose() * R - Mat3::Identity()).norm() < 1e-6 && R.determinant() > 0,
              "not a rotation matrix:\n" << R);
  return SO3(R);
}

SO3 SO3::FromQuaternion(double qw, double qx, double qy, double qz) {
  return FromQuaternion(Eigen::Quaterniond(qw, qx, qy, qz));
}

SO3 SO3::FromQuaternion(const Eigen::Quaterniond& q) {
  const double n = q.norm();
  MRLOC_CHECK(n > 0 && std::isfinite(n), "quaternion with norm " << n);
  return SO3(Eigen::Quaterniond(q.coeffs() / n).toRotationMatrix());
}

SO3 SO3::FromAxisAngle(const Vec3& axis, double angle) {
  const double n = axis.norm();
  MRLOC_CHECK(n > 0, "zero rotation axis");
  return Exp(axis / n * angle);
}

Eigen::Quaterniond SO3::ToQuaternion() const {
  Eigen::Quaterniond q(R_);
  q.normalize();
  bool flip = q.w() < 0;
  if (q.w() == 0) {
    for (double c : {q.x(), q.y(), q.z()}) {
      if (c != 0) {
        flip = c < 0;
        break;
      }
    }
  }
  if (flip) q.coeffs() = -q.coeffs();
  return q;
}

Mat3 SO3::Hat(const Vec3& w) {
  Mat3 W;
  W << 0, -w.z(), w.y(),  //
      w.z(), 0, -w.x(),   //
      -w.y(), w.x(), 0;
  return W;
}

Vec3 SO3::Vee(const Mat3& M) {
  return 0.5 * Vec3(M(2, 1) - M(1, 2), M(0, 2) - M(2, 0), M(1, 0) - M(0, 1));
}

Mat3 SO3::RightJacobian(const Vec3& w) {
  const double t = w.norm();
  const Mat3 W = Hat(w);
  return Mat3::Identity() - OneMinusCosOverTheta2(t) * W + ThetaMinusSinOverTheta3(t) * W * W;
}

Mat3 SO3::RightJacobianInverse(const Vec3& w) {
  const double t = w.norm();
  const Mat3 W = Hat(w);
  return Mat3::Identity() + 0.5 * W + JrInvCoefficient(t) * W * W;
}

SO3 SO3::Exp(const Vec3& w, Mat3* J_out_w) {
  const double t = w.norm();
  const Mat3 W = Hat(w);
  if (J_out_w) *J_out_w = RightJacobian(w);
  return SO3(Mat3::Identity() + SinOverTheta(t) * W + OneMinusCosOverTheta2(t) * W * W);
}

Vec3 SO3::Log(Mat3* J_out_self) const {
  // Through the quaternion: Eigen's conversion (Shepperd's method) keeps full relative accuracy
  // near 0 and near π, where formulas based on the trace do not.
  Eigen::Quaterniond q(R_);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 v = q.vec();
  const double n = v.norm();
  Vec3 w;
  if (n < 1e-8) {
    // 2·atan(n/qw)/n ≈ (2/qw)(1 - n²/(3qw²)); qw ≈ 1 here.
    w = (2 / q.w()) * (1 - n * n / (3 * q.w() * q.w())) * v;
  } else {
    w = (2 * std::atan2(n, q.w()) / n) * v;
  }
  if (J_out_self) *J_out_self = RightJacobianInverse(w);
  return w;
}

double SO3::Angle() const {
  // θ = atan2(sin θ, cos θ) with sin θ = ‖vee(R − Rᵀ)‖/2 and cos θ = (tr R − 1)/2: accurate in
  // absolute terms at every angle (near 0 sin θ carries full relative precision, near π cos θ).
  const Vec3 s(R_(2, 1) - R_(1, 2), R_(0, 2) - R_(2, 0), R_(1, 0) - R_(0, 1));
  return std::atan2(0.5 * s.norm(), 0.5 * (R_.trace() - 1));
}

SO3 SO3::Inverse(Mat3* J_out_self) const {
  if (J_out_self) *J_out_self = -R_;
  return SO3(R_.transpose());
}

SO3 SO3::Compose(const SO3& b, Mat3* J_out_self, Mat3* J_out_b) const {
  if (J_out_self) *J_out_self = b.R_.transpose();
  if (J_out_b) J_out_b->setIdentity();
  return SO3(R_ * b.R_);
}

Vec3 SO3::Act(const Vec3& p, Mat3* J_out_self, Mat3* J_out_p) const {
  if (J_out_self) *J_out_self = -R_ * Hat(p);
  if (J_out_p) *J_out_p = R_;
  return R_ * p;
}

SO3 SO3::Plus(const Vec3& d, Mat3* J_out_self, Mat3* J_out_d) const {
  const SO3 E = Exp(d, J_out_d);
  if (J_out_self) *J_out_self = E.R_.transpose();
  return SO3(R_ * E.R_);
}

Vec3 SO3::Minus(const SO3& b, Mat3* J_out_self, Mat3* J_out_b) const {
  const Vec3 tau = SO3(b.R_.transpose() * R_).Log();
  if (J_out_self) *J_out_self = RightJacobianInverse(tau);
  if (J_out_b) *J_out_b = -LeftJacobianInverse(tau);
  return tau;
}

double SO3::Distance(const SO3& p, const SO3& q) { return SO3(p.R_.transpose() * q.R_).Angle(); }

bool SO3::IsApprox(const SO3& other, double tol) const {
  return Distance(*this, other) <= tol;
}

}  // namespace mrloc
