// SO3/SE3: every Jacobian against finite differences at identity, near identity, near π and
// random points (fixed seed), exp/log round trips, and quaternion sign handling.
#include <gtest/gtest.h>

#include "common/test_util.h"

#include <cmath>
#include <numbers>
#include <random>

#include "estimate/common/error.h"
#include "estimate/lie/se3.h"

namespace mrloc {
namespace {

constexpr double kPi = std::numbers::pi;

// 5-point central difference (error O(h⁴)) of f: R^In → R^Out at 0.
template <int In, int Out, typename F>
Eigen::Matrix<double, Out, In> NumericJacobian(F f, double h = 1e-5) {
  Eigen::Matrix<double, Out, In> J;
  for (int i = 0; i < In; ++i) {
    Eigen::Matrix<double, In, 1> e = Eigen::Matrix<double, In, 1>::Zero();
    e[i] = h;
    J.col(i) = (-f(2 * e) + 8 * f(e) - 8 * f(-e) + f(-2 * e)) / (12 * h);
  }
  return J;
}

struct LiePoint {
  std::string name;
  Vec3 w;    // tangent of the rotation (and Exp input)
  Vec3 rho;  // translation part of the SE(3) tangent
  Vec3 p;    // a point to act on
};

std::vector<LiePoint> Points() {
  std::mt19937_64 rng(20261214);
  std::normal_distribution<double> n(0, 1);
  auto unit = [&] { return Vec3(n(rng), n(rng), n(rng)).normalized(); };
  std::vector<LiePoint> pts = {
      {"identity", Vec3::Zero(), Vec3::Zero(), Vec3(0.3, -0.2, 0.5)},
      {"near_identity_1e9", 1e-9 * unit(), Vec3(1e-9, 0, 2e-9), Vec3(1, 2, 3)},
      {"near_identity_1e5", 1e-5 * unit(), Vec3(0.1, -0.3, 0.2), Vec3(-1, 0.5, 2)},
      {"at_series_switch", 0.2 * unit(), Vec3(0.5, 0.1, -0.4), Vec3(0.2, 0.2, -1)},
      {"near_pi", (kPi - 1e-4) * unit(), Vec3(1, -2, 0.5), Vec3(0.7, -0.1, 0.3)},
      {"near_pi_axis_x", (kPi - 1e-3) * Vec3::UnitX(), Vec3(0, 1, 0), Vec3(1, 1, 1)},
  };
  for (int i = 0; i < 4; ++i) {
    std::uniform_real_distribution<double> angle(0.01, kPi - 0.01);
    pts.push_back({"random_" + std::to_string(i), angle(rng) * unit(),
                   Vec3(n(rng), n(rng), n(rng)), Vec3(n(rng), n(rng), n(rng))});
  }
  return pts;
}

class LieJacobians : public ::testing::TestWithParam<LiePoint> {
 protected:
  const Vec3 w = GetParam().w;
  const SO3 R = SO3::Exp(w);
  const SO3 B = SO3::Exp(Vec3(0.4, -1.1, 0.7));
  const Vec3 p = GetParam().p;
  const Vec6 xi = (Vec6() << GetParam().rho, w).finished();
  const SE3 T = SE3::Exp(xi);
  const SE3 TB = SE3(B, Vec3(0.3, -2, 1.5));
};

constexpr double kTol = 1e-8;

TEST_P(LieJacobians, SO3Exp) {
  Mat3 J;
  const SO3 E = SO3::Exp(w, &J);
  auto f = [&](const Vec3& d) { return SO3::Exp(w + d).Minus(E); };
  EXPECT_LT((J - NumericJacobian<3, 3>(f)).norm(), kTol);
}

TEST_P(LieJacobians, SO3Log) {
  Mat3 J;
  const Vec3 l = R.Log(&J);
  auto f = [&](const Vec3& d) { return Vec3(R.Plus(d).Log() - l); };
  EXPECT_LT((J - NumericJacobian<3, 3>(f)).norm(), kTol);
}

TEST_P(LieJacobians, SO3Inverse) {
  Mat3 J;
  const SO3 I = R.Inverse(&J);
  auto f = [&](const Vec3& d) { return R.Plus(d).Inverse().Minus(I); };
  EXPECT_LT((J - NumericJacobian<3, 3>(f)).norm(), kTol);
}

TEST_P(LieJacobians, SO3Compose) {
  Mat3 Ja, Jb;
  const SO3 C = R.Compose(B, &Ja, &Jb);
  auto fa = [&](const Vec3& d) { return R.Plus(d).Compose(B).Minus(C); };
  auto fb = [&](const Vec3& d) { return R.Compose(B.Plus(d)).Minus(C); };
  EXPECT_LT((Ja - NumericJacobian<3, 3>(fa)).norm(), kTol);
  EXPECT_LT((Jb - NumericJacobian<3, 3>(fb)).norm(), kTol);
}

TEST_P(LieJacobians, SO3Act) {
  Mat3 JR, Jp;
  const Vec3 y = R.Act(p, &JR, &Jp);
  auto fR = [&](const Vec3& d) { return Vec3(R.Plus(d).Act(p) - y); };
  auto fp = [&](const Vec3& d) { return Vec3(R.Act(p + d) - y); };
  EXPECT_LT((JR - NumericJacobian<3, 3>(fR)).norm(), kTol);
  EXPECT_LT((Jp - NumericJacobian<3, 3>(fp)).norm(), kTol);
}

TEST_P(LieJacobians, SO3PlusMinus) {
  const Vec3 d0(0.1, -0.2, 0.05);
  Mat3 Js, Jd;
  const SO3 P = R.Plus(d0, &Js, &Jd);
  auto fs = [&](const Vec3& d) { return R.Plus(d).Plus(d0).Minus(P); };
  auto fd = [&](const Vec3& d) { return R.Plus(d0 + d).Minus(P); };
  EXPECT_LT((Js - NumericJacobian<3, 3>(fs)).norm(), kTol);
  EXPECT_LT((Jd - NumericJacobian<3, 3>(fd)).norm(), kTol);

  Mat3 Ma, Mb;
  const Vec3 m = B.Minus(R, &Ma, &Mb);  // Log(R⁻¹B); B is not near R's antipode
  auto ga = [&](const Vec3& d) { return Vec3(B.Plus(d).Minus(R) - m); };
  auto gb = [&](const Vec3& d) { return Vec3(B.Minus(R.Plus(d)) - m); };
  if (m.norm() < kPi - 1e-2) {
    EXPECT_LT((Ma - NumericJacobian<3, 3>(ga)).norm(), kTol);
    EXPECT_LT((Mb - NumericJacobian<3, 3>(gb)).norm(), kTol);
  }
}

TEST_P(LieJacobians, SE3Exp) {
  Mat6 J;
  const SE3 E = SE3::Exp(xi, &J);
  auto f = [&](const Vec6& d) { return SE3::Exp(xi + d).Minus(E); };
  EXPECT_LT((J - NumericJacobian<6, 6>(f)).norm(), kTol) << J << "\n\n" << NumericJacobian<6, 6>(f);
}

TEST_P(LieJacobians, SE3Log) {
  Mat6 J;
  const Vec6 l = T.Log(&J);
  auto f = [&](const Vec6& d) { return Vec6(T.Plus(d).Log() - l); };
  EXPECT_LT((J - NumericJacobian<6, 6>(f)).norm(), kTol);
}

TEST_P(LieJacobians, SE3InverseComposeAct) {
  Mat6 Ji;
  const SE3 I = T.Inverse(&Ji);
  auto fi = [&](const Vec6& d) { return T.Plus(d).Inverse().Minus(I); };
  EXPECT_LT((Ji - NumericJacobian<6, 6>(fi)).norm(), kTol);

  Mat6 Ja, Jb;
  const SE3 C = T.Compose(TB, &Ja, &Jb);
  auto fa = [&](const Vec6& d) { return T.Plus(d).Compose(TB).Minus(C); };
  auto fb = [&](const Vec6& d) { return T.Compose(TB.Plus(d)).Minus(C); };
  EXPECT_LT((Ja - NumericJacobian<6, 6>(fa)).norm(), kTol);
  EXPECT_LT((Jb - NumericJacobian<6, 6>(fb)).norm(), kTol);

  Mat36 JT;
  Mat3 Jp;
  const Vec3 y = T.Act(p, &JT, &Jp);
  auto fT = [&](const Vec6& d) { return Vec3(T.Plus(d).Act(p) - y); };
  auto fp = [&](const Vec3& d) { return Vec3(T.Act(p + d) - y); };
  EXPECT_LT((JT - NumericJacobian<6, 3>(fT)).norm(), kTol);
  EXPECT_LT((Jp - NumericJacobian<3, 3>(fp)).norm(), kTol);
}

TEST_P(LieJacobians, SE3PlusMinus) {
  const Vec6 d0 = (Vec6() << 0.2, -0.1, 0.3, 0.1, 0.05, -0.2).finished();
  Mat6 Js, Jd;
  const SE3 P = T.Plus(d0, &Js, &Jd);
  auto fs = [&](const Vec6& d) { return T.Plus(d).Plus(d0).Minus(P); };
  auto fd = [&](const Vec6& d) { return T.Plus(d0 + d).Minus(P); };
  EXPECT_LT((Js - NumericJacobian<6, 6>(fs)).norm(), kTol);
  EXPECT_LT((Jd - NumericJacobian<6, 6>(fd)).norm(), kTol);

  Mat6 Ma, Mb;
  const Vec6 m = TB.Minus(T, &Ma, &Mb);
  auto ga = [&](const Vec6& d) { return Vec6(TB.Plus(d).Minus(T) - m); };
  auto gb = [&](const Vec6& d) { return Vec6(TB.Minus(T.Plus(d)) - m); };
  if (m.tail<3>().norm() < kPi - 1e-2) {
    EXPECT_LT((Ma - NumericJacobian<6, 6>(ga)).norm(), 1e-7);
    EXPECT_LT((Mb - NumericJacobian<6, 6>(gb)).norm(), 1e-7);
  }
}

TEST_P(LieJacobians, RoundTrips) {
  EXPECT_LT((SO3::Exp(w).Log() - w).norm(), 1e-12 * std::max(1.0, w.norm()));
  EXPECT_TRUE(SO3::Exp(R.Log()).IsApprox(R, 1e-13));
  EXPECT_LT((SE3::Exp(xi).Log() - xi).norm(), 1e-9);
  EXPECT_TRUE(SE3::Exp(T.Log()).IsApprox(T, 1e-12));
  EXPECT_NEAR(R.Angle(), w.norm(), 1e-12);
  EXPECT_NEAR(SO3::Distance(B, B * R), w.norm(), 1e-12);
  EXPECT_NEAR(SO3::Distance(B * R, B), w.norm(), 1e-12);
  EXPECT_LT((SO3::Hat(w) * p - w.cross(p)).norm(), 1e-15);
  EXPECT_LT((SO3::Vee(SO3::Hat(w)) - w).norm(), 1e-15);
  EXPECT_LT((SE3::Vee(SE3::Hat(xi)) - xi).norm(), 1e-15);
  // The quaternion reproduces the matrix and is in the canonical sign.
  const Eigen::Quaterniond q = R.ToQuaternion();
  EXPECT_GE(q.w(), 0);
  EXPECT_TRUE(SO3::FromQuaternion(q).IsApprox(R, 1e-13));
  EXPECT_TRUE(SO3::FromQuaternion(Eigen::Quaterniond(-q.coeffs())).IsApprox(R, 1e-13));
  // Action agrees with the 4x4 matrix; Adjoint agrees with its definition.
  EXPECT_LT(((T.matrix() * p.homogeneous()).head<3>() - T * p).norm(), 1e-12);
  const Vec6 v = (Vec6() << 0.1, 0.2, -0.3, 0.4, -0.5, 0.6).finished();
  EXPECT_LT((SE3::Vee(T.matrix() * SE3::Hat(v) * T.Inverse().matrix()) - T.Adjoint() * v).norm(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Points, LieJacobians, ::testing::ValuesIn(Points()),
                         [](const auto& p) { return p.param.name; });

TEST(SO3, LogAtExactlyPiHasAnglePi) {
  for (const Vec3& axis : {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 1, 1).normalized()}) {
    const SO3 R = SO3::Exp(kPi * axis);
    const Vec3 l = R.Log();
    EXPECT_NEAR(l.norm(), kPi, 1e-12);
    EXPECT_NEAR(std::abs(l.normalized().dot(axis)), 1.0, 1e-12);
    EXPECT_TRUE(SO3::Exp(l).IsApprox(R, 1e-12));
  }
}

TEST(SO3, NearPiLogIsAccurate) {
  // Trace-based formulas lose ~1e-8 here; the quaternion path keeps full accuracy.
  const Vec3 axis = Vec3(0.3, -0.4, 0.866).normalized();
  for (double eps : {1e-3, 1e-6, 1e-9}) {
    const Vec3 w = (kPi - eps) * axis;
    EXPECT_LT((SO3::Exp(w).Log() - w).norm(), 1e-11) << eps;
  }
}

TEST(SO3, QuaternionSignIsCanonical) {
  // qw < 0 in, qw >= 0 out; qw == 0: the first non-zero of (qx,qy,qz) is positive.
  const SO3 R = SO3::FromQuaternion(-0.5, 0.5, -0.5, 0.5);
  const auto q = R.ToQuaternion();
  EXPECT_NEAR(q.w(), 0.5, 1e-15);
  EXPECT_NEAR(q.x(), -0.5, 1e-15);
  const auto h = SO3::FromQuaternion(0, 0, -1, 0).ToQuaternion();  // 180° about y
  EXPECT_EQ(h.w(), 0);
  EXPECT_NEAR(h.y(), 1, 1e-15);
  const auto h2 = SO3::FromQuaternion(0, 0, -0.6, 0.8).ToQuaternion();
  EXPECT_GT(h2.y(), 0);
  EXPECT_LT(h2.z(), 0);
  // Non-unit input is normalised.
  EXPECT_TRUE(SO3::FromQuaternion(2, 0, 0, 0).IsApprox(SO3::Identity(), 1e-15));
}

TEST(SO3, HamiltonConvention) {
  // q = (cos 45°, 0, 0, sin 45°) is +90° about z: it maps x to y.
  const double c = std::sqrt(0.5);
  const SO3 R = SO3::FromQuaternion(c, 0, 0, c);
  EXPECT_LT((R * Vec3::UnitX() - Vec3::UnitY()).norm(), 1e-15);
}

TEST(SO3, FromMatrixRejectsNonRotations) {
  EXPECT_THROW(SO3::FromMatrix(2 * Mat3::Identity()), InternalError);
  EXPECT_THROW(SO3::FromMatrix(-Mat3::Identity()), InternalError);
}

TEST(SE3, ConventionMapsFrameVIntoFrameU) {
  // T_uv = (R_uv, t_uv), p_u = R_uv p_v + t_uv; T_uw = T_uv T_vw.
  const SE3 T_uv(SO3::FromAxisAngle(Vec3::UnitZ(), kPi / 2), Vec3(1, 0, 0));
  const SE3 T_vw(SO3::Identity(), Vec3(0, 2, 0));
  EXPECT_LT(((T_uv * T_vw) * Vec3::Zero() - Vec3(-1, 0, 0)).norm(), 1e-15);
  EXPECT_TRUE((T_uv * T_uv.Inverse()).IsApprox(SE3::Identity(), 1e-15));
}

}  // namespace
}  // namespace mrloc
