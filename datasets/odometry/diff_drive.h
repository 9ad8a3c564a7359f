// Wheel odometry → inter-time relative poses T_{i(k-1) i(k)} between polling instants
// (docs/run-format.md §Odometry). Differential drive, exact arc model, propagated covariance,
// optional fusion of a gyro (yaw rate) stream by covariance weighting.
#pragma once

#include <span>
#include <string_view>

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "estimate/lie/se3.h"

namespace mrloc {

enum class OdometryKind {
  kTicks,     // t,left_ticks,right_ticks: cumulative encoder counts
  kVelocity,  // t,v,omega: forward speed (m/s) and yaw rate (rad/s), held until the next sample
};
inline constexpr std::string_view kOdometryKindNames[] = {"ticks", "velocity"};
inline std::span<const std::string_view> EnumNames(OdometryKind) { return kOdometryKindNames; }

struct WheelOdometryParams {
  double wheel_radius = 0.0975;  // m (Pioneer P3-DX)
  double track_width = 0.381;    // m, distance between the wheels' contact points
  double ticks_per_rev = 500;    // encoder counts per wheel revolution (ticks only)
  // Noise: each wheel's travel d has variance k_wheel·|d| (slip, Chong & Kleeman 1997) plus the
  // quantisation of its two tick readings, 2·(one tick)²/12. For t,v,omega streams: var(ds) =
  // k_wheel·|ds| and var(dθ) = k_yaw·|dθ| + k_yaw_per_m·|ds|.
  double k_wheel = 1e-4;         // m²/m
  double k_yaw = 1e-4;           // rad²/rad
  double k_yaw_per_m = 1e-4;     // rad²/m
  // m²/rad: var(x) and var(y) per radian turned, each sub-step's turn adding k_turn·|dθ|·I₂ to
  // the position (scrub, a tracked point off the axle: turning in place moves it); 0: none
  double k_turn = 0;
  double max_gap = 1.0;          // s: a longer gap between samples is reported
  void Validate() const;         // throws UsageError
};

struct OdometrySample {
  double t = 0;
  double a = 0, b = 0;  // ticks: left, right; velocity: v, omega
  long line = 0;        // in its file, for messages
};

// A planar increment in the start frame, and its covariance in (x, y, θ).
struct PlanarIncrement {
  double x = 0, y = 0, theta = 0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  SE3 ToSE3() const;     // (Rz(θ), (x, y, 0))
  // 6×6 covariance of ξ = [ρ; φ] in T·Exp(ξ): the planar part rotated into the end frame; the
  // out-of-plane part (z, roll, pitch) gets `out_of_plane_var`.
  Mat6 TangentCovariance(double out_of_plane_var = 1e-8) const;
};

// Reads t,left_ticks,right_ticks or t,v,omega (docs/run-format.md). Times must increase
// strictly; a duplicate or backward time is an InputError at its line.
std::vector<OdometrySample> ReadOdometry(const std::filesystem::path& path, OdometryKind kind);
// Gyro yaw-rate stream t,omega_z.
std::vector<OdometrySample> ReadGyro(const std::filesystem::path& path);

class OdometryIntegrator {
 public:
  OdometryIntegrator(OdometryKind kind, WheelOdometryParams params, std::vector<OdometrySample> samples);

  double t_begin() const;
  double t_end() const;
  // The increment over [ta, tb], ta ≤ tb, both within [t_begin, t_end] (CHECKed by the caller
  // via Covers). Tick counts are interpolated linearly at ta and tb.
  PlanarIncrement Between(double ta, double tb) const;
  bool Covers(double ta, double tb) const { return ta >= t_begin() && tb <= t_end() && ta <= tb; }
  // Gaps longer than max_gap: (start time, length).
  std::vector<std::pair<double, double>> Gaps() const;

 private:
  OdometryKind kind_;
  WheelOdometryParams p_;
  std::vector<OdometrySample> s_;
};

// Composes one arc (ds forward, dθ turn, with covariance U of (ds, dθ)) onto `inc`: exact arc.
void ComposeArc(PlanarIncrement* inc, double ds, double dtheta, const Eigen::Matrix2d& U);

// Fuses a gyro's yaw change over the same interval (variance var_gyro) into the wheel increment:
// a Kalman update with H = [0 0 1], so x and y move with their correlation to θ.
void FuseYaw(PlanarIncrement* inc, double dtheta_gyro, double var_gyro);

// Fuses a visual-odometry increment over the same interval (z = (x, y, θ) in the start frame,
// covariance R) into the wheel increment: a Kalman update with H = I.
void FuseIncrement(PlanarIncrement* inc, const Eigen::Vector3d& z, const Eigen::Matrix3d& R);

// A visual-odometry stream: rows t0,t1,x,y,theta,var_x,var_y,var_theta, each the planar motion
// from the body at t0 to the body at t1, in the t0 frame, with its variances.
struct VisualOdometryRow {
  double t0 = 0, t1 = 0;
  Eigen::Vector3d z = Eigen::Vector3d::Zero();
  Eigen::Vector3d var = Eigen::Vector3d::Zero();
  long line = 0;
};
std::vector<VisualOdometryRow> ReadVisualOdometry(const std::filesystem::path& path);

// ∫ omega dt over [ta, tb] from a gyro stream (zero-order hold).
double IntegrateGyro(const std::vector<OdometrySample>& gyro, double ta, double tb);

}  // namespace mrloc
