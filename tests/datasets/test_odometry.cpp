// Wheel odometry: exact arcs (closed forms), tick interpolation, covariance against Monte Carlo,
// gyro fusion, and bad streams.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "common/test_util.h"
#include "datasets/odometry/diff_drive.h"

namespace mrloc {
namespace {

std::vector<OdometrySample> Velocity(double v, double w, double t0, double t1, double step) {
  std::vector<OdometrySample> s;
  for (double t = t0; t <= t1 + 1e-12; t += step) s.push_back({t, v, w, 0});
  return s;
}

TEST(Odometry, ConstantTwistIsAnExactArc) {
  OdometryIntegrator odo(OdometryKind::kVelocity, {}, Velocity(0.5, 0.2, 0, 2, 0.01));
  const PlanarIncrement inc = odo.Between(0.3, 1.3);
  EXPECT_NEAR(inc.theta, 0.2, 1e-12);
  EXPECT_NEAR(inc.x, 0.5 / 0.2 * std::sin(0.2), 1e-12);
  EXPECT_NEAR(inc.y, 0.5 / 0.2 * (1 - std::cos(0.2)), 1e-12);
  // Straight: ω = 0 exactly.
  OdometryIntegrator line(OdometryKind::kVelocity, {}, Velocity(1.0, 0.0, 0, 1, 0.1));
  const PlanarIncrement l = line.Between(0.05, 0.95);
  EXPECT_NEAR(l.x, 0.9, 1e-12);
  EXPECT_EQ(l.y, 0.0);
}

// k_turn: turning in place by 1.5 rad (v = 0) leaves the position with variance k_turn·1.5 on
// each axis and no other noise, in closed form; without turning it adds nothing.
TEST(Odometry, TurningInPlaceAddsPositionNoisePerRadian) {
  WheelOdometryParams p;
  p.k_wheel = p.k_yaw = p.k_yaw_per_m = 0;
  p.k_turn = 4e-4;
  const PlanarIncrement spin = OdometryIntegrator(OdometryKind::kVelocity, p, Velocity(0, 0.5, 0, 4, 0.05)).Between(0, 3);
  EXPECT_NEAR(spin.cov(0, 0), 4e-4 * 1.5, 1e-15);
  EXPECT_NEAR(spin.cov(1, 1), 4e-4 * 1.5, 1e-15);
  EXPECT_EQ(spin.cov(0, 1), 0);
  EXPECT_EQ(spin.cov(2, 2), 0);
  const PlanarIncrement line = OdometryIntegrator(OdometryKind::kVelocity, p, Velocity(1, 0, 0, 4, 0.05)).Between(0, 3);
  EXPECT_EQ(line.cov.norm(), 0);
  p.k_turn = -1;
  EXPECT_THROW(p.Validate(), UsageError);
}

TEST(Odometry, TicksInterpolatedAndComposed) {
  WheelOdometryParams p;
  p.wheel_radius = 0.1;
  p.track_width = 0.4;
  p.ticks_per_rev = 1000;
  const double m_per_tick = 2 * M_PI * 0.1 / 1000;
  // Left 100 ticks/s, right 120 ticks/s, sampled every 0.1 s.
  std::vector<OdometrySample> s;
  for (int i = 0; i <= 30; ++i) s.push_back({0.1 * i, 100.0 * 0.1 * i, 120.0 * 0.1 * i, i + 2});
  OdometryIntegrator odo(OdometryKind::kTicks, p, s);
  const double ta = 0.25, tb = 2.05;  // not on samples
  const PlanarIncrement inc = odo.Between(ta, tb);
  const double vl = 100 * m_per_tick, vr = 120 * m_per_tick;
  const double v = 0.5 * (vl + vr), w = (vr - vl) / 0.4, T = tb - ta;
  EXPECT_NEAR(inc.theta, w * T, 1e-12);
  EXPECT_NEAR(inc.x, v / w * std::sin(w * T), 1e-12);
  EXPECT_NEAR(inc.y, v / w * (1 - std::cos(w * T)), 1e-12);
  // Between(a, c) = Between(a, b) ∘ Between(b, c).
  const SE3 ab = odo.Between(ta, 1.0).ToSE3(), bc = odo.Between(1.0, tb).ToSE3();
  EXPECT_TRUE((ab * bc).IsApprox(inc.ToSE3(), 1e-12));
  // Turning in place.
  std::vector<OdometrySample> spin;
  for (int i = 0; i <= 10; ++i) spin.push_back({0.1 * i, -50.0 * i, 50.0 * i, 0});
  const PlanarIncrement sp = OdometryIntegrator(OdometryKind::kTicks, p, spin).Between(0, 1);
  EXPECT_NEAR(sp.theta, 2 * 500 * m_per_tick / 0.4, 1e-12);
  EXPECT_NEAR(sp.x, 0, 1e-12);
  EXPECT_NEAR(sp.y, 0, 1e-12);
}

// The propagated covariance against the spread of increments integrated from noisy wheel travel.
TEST(Odometry, CovarianceMatchesMonteCarlo) {
  WheelOdometryParams p;
  p.ticks_per_rev = 1e9;  // no quantisation: only the slip model
  p.k_wheel = 4e-4;
  std::vector<OdometrySample> s;
  const double m_per_tick = 2 * M_PI * p.wheel_radius / p.ticks_per_rev;
  for (int i = 0; i <= 40; ++i) {
    const double t = 0.1 * i;  // curving: left 0.3 m/s, right 0.4 m/s
    s.push_back({t, 0.3 * t / m_per_tick, 0.4 * t / m_per_tick, 0});
  }
  const PlanarIncrement inc = OdometryIntegrator(OdometryKind::kTicks, p, s).Between(0, 4);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0, 1);
  const int draws = 20000;
  std::vector<Eigen::Vector3d> xs;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int d = 0; d < draws; ++d) {
    PlanarIncrement x;
    for (int i = 0; i < 40; ++i) {
      const double dl = 0.03 + std::sqrt(p.k_wheel * 0.03) * N(rng);
      const double dr = 0.04 + std::sqrt(p.k_wheel * 0.04) * N(rng);
      ComposeArc(&x, 0.5 * (dl + dr), (dr - dl) / p.track_width, Eigen::Matrix2d::Zero());
    }
    xs.emplace_back(x.x, x.y, x.theta);
    mean += xs.back() / draws;
  }
  Eigen::Matrix3d emp = Eigen::Matrix3d::Zero();
  for (const auto& x : xs) emp += (x - mean) * (x - mean).transpose() / (draws - 1);
  for (int r = 0; r < 3; ++r) {
    EXPECT_NEAR(emp(r, r), inc.cov(r, r), 0.05 * inc.cov(r, r)) << r;
    for (int c = 0; c < r; ++c)
      EXPECT_NEAR(emp(r, c), inc.cov(r, c), 0.05 * std::sqrt(inc.cov(r, r) * inc.cov(c, c))) << r << c;
  }
  // The 6×6 tangent covariance: the planar part rotated into the end frame.
  const Mat6 S = inc.TangentCovariance();
  const double c = std::cos(inc.theta), sn = std::sin(inc.theta);
  Eigen::Matrix2d R;
  R << c, -sn, sn, c;
  EXPECT_LT((R.transpose() * inc.cov.topLeftCorner<2, 2>() * R - S.topLeftCorner<2, 2>()).norm(), 1e-15);
  EXPECT_EQ(S(5, 5), inc.cov(2, 2));
  EXPECT_GT(S.ldlt().vectorD().minCoeff(), 0);
}

TEST(Odometry, GyroFusionWeightsByCovariance) {
  OdometryIntegrator odo(OdometryKind::kVelocity, {}, Velocity(0.5, 0.2, 0, 3, 0.05));
  const PlanarIncrement wheel = odo.Between(0, 2);
  PlanarIncrement exact = wheel, loose = wheel;
  FuseYaw(&exact, 0.45, 1e-14);  // a near-perfect gyro decides θ
  EXPECT_NEAR(exact.theta, 0.45, 1e-6);
  EXPECT_LT(exact.cov(2, 2), 1e-12);
  EXPECT_NE(exact.y, wheel.y);  // correlated with θ
  FuseYaw(&loose, 0.45, 1e6);   // a useless one changes nothing
  EXPECT_NEAR(loose.theta, wheel.theta, 1e-6);
  // Equal variances: halfway.
  PlanarIncrement half = wheel;
  FuseYaw(&half, wheel.theta + 0.1, wheel.cov(2, 2));
  EXPECT_NEAR(half.theta, wheel.theta + 0.05, 1e-12);
  EXPECT_NEAR(half.cov(2, 2), wheel.cov(2, 2) / 2, 1e-15);
  // Gyro integration (zero-order hold).
  const std::vector<OdometrySample> g{{0, 0.1, 0, 0}, {1, 0.3, 0, 0}, {2, 0.0, 0, 0}};
  EXPECT_NEAR(IntegrateGyro(g, 0.5, 1.5), 0.05 + 0.15, 1e-15);
}

TEST(Odometry, VisualOdometryFusionWeightsByCovariance) {
  OdometryIntegrator odo(OdometryKind::kVelocity, {}, Velocity(0.5, 0.2, 0, 3, 0.05));
  const PlanarIncrement wheel = odo.Between(0, 2);
  const Eigen::Vector3d z(wheel.x + 0.02, wheel.y - 0.01, wheel.theta + 0.03);
  PlanarIncrement same = wheel;
  FuseIncrement(&same, z, wheel.cov);  // equal covariance: halfway, covariance halved
  EXPECT_NEAR(same.x, wheel.x + 0.01, 1e-12);
  EXPECT_NEAR(same.y, wheel.y - 0.005, 1e-12);
  EXPECT_NEAR(same.theta, wheel.theta + 0.015, 1e-12);
  EXPECT_LT((same.cov - wheel.cov / 2).norm(), 1e-15);
  PlanarIncrement sharp = wheel;
  FuseIncrement(&sharp, z, 1e-12 * Eigen::Matrix3d::Identity());
  EXPECT_NEAR(sharp.x, z(0), 1e-8);
  EXPECT_NEAR(sharp.theta, z(2), 1e-8);
  test::TempDir tmp;
  test::WriteText(tmp / "vo.csv", "t0,t1,x,y,theta,var_x,var_y,var_theta\n0,0.2,0.04,0,0.01,1e-6,1e-6,1e-6\n0.2,0.1,0,0,0,1,1,1\n");
  try {
    ReadVisualOdometry(tmp / "vo.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
}

TEST(Odometry, BadStreams) {
  test::TempDir tmp;
  test::WriteText(tmp / "back.csv", "t,v,omega\n0,1,0\n0.2,1,0\n0.1,1,0\n");
  try {
    ReadOdometry(tmp / "back.csv", OdometryKind::kVelocity);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("does not increase"), std::string::npos) << e.what();
  }
  test::WriteText(tmp / "dup.csv", "t,left_ticks,right_ticks\n0,0,0\n0,5,5\n");
  EXPECT_THROW(ReadOdometry(tmp / "dup.csv", OdometryKind::kTicks), InputError);
  test::WriteText(tmp / "hdr.csv", "t,v\n0,1\n");
  EXPECT_THROW(ReadOdometry(tmp / "hdr.csv", OdometryKind::kVelocity), InputError);
  // Gaps are reported.
  OdometryIntegrator odo(OdometryKind::kVelocity, {}, {{0, 1, 0, 0}, {0.1, 1, 0, 0}, {3.1, 1, 0, 0}, {3.2, 1, 0, 0}});
  ASSERT_EQ(odo.Gaps().size(), 1u);
  EXPECT_NEAR(odo.Gaps()[0].second, 3.0, 1e-12);
}

}  // namespace
}  // namespace mrloc
