#include "datasets/sim/simple_sim.h"

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "datasets/io/csv.h"
#include "estimate/common/error.h"

namespace mrloc {

void SimpleSimOptions::Validate() const {
  auto fail = [](const std::string& what) { throw UsageError("simulate: " + what); };
  if (robots < 1 || robots > 100) fail("robots must be in 1..100");
  if (steps < 0) fail("steps must be >= 0");
  if (!(dt > 0)) fail("dt must be > 0");
  if (!(speed > 0)) fail("speed must be > 0");
  if (!(radius > 0)) fail("radius must be > 0");
  if (!(spacing >= 0) || !(climb >= 0) || !(range >= 0)) fail("spacing, climb and range must be >= 0");
  if (!(drop_fraction >= 0 && drop_fraction <= 1)) fail("drop_fraction must be in [0, 1]");
  for (double s : {odom_rot_sigma, odom_trans_sigma, meas_rot_sigma, meas_trans_sigma,
                   initial_rot_sigma, initial_trans_sigma}) {
    if (!(s >= 0) || !std::isfinite(s)) fail("noise standard deviations must be finite and >= 0");
  }
}

SE3 SimpleSimTruePose(const SimpleSimOptions& o, int robot, double t) {
  const double w = o.speed / o.radius;
  const double phase = 2 * std::numbers::pi * (robot - 1) / o.robots;
  const double a = w * t + phase;
  const Vec3 c(o.spacing * (robot - 1), 0, 1);
  const Vec3 p = c + Vec3(o.radius * std::cos(a), o.radius * std::sin(a), o.climb * std::sin(2 * a));
  const Vec3 v(-o.radius * w * std::sin(a), o.radius * w * std::cos(a),
               2 * w * o.climb * std::cos(2 * a));
  const Vec3 x = v.normalized();
  const Vec3 y = Vec3::UnitZ().cross(x).normalized();
  Mat3 R;
  R << x, y, x.cross(y);
  return SE3(SO3::FromMatrix(R), p);
}

namespace {

SE3 Perturb(const SE3& T, double rot_sigma, double trans_sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  const Vec3 dr(n(rng), n(rng), n(rng));
  const Vec3 dt(n(rng), n(rng), n(rng));
  return SE3(T.rotation() * SO3::Exp(rot_sigma * dr), T.translation() + trans_sigma * dt);
}

}  // namespace

MeasurementSet SimulateSimple(const SimpleSimOptions& o, std::uint64_t seed) {
  o.Validate();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0, 1);
  MeasurementSet set;
  PoseTable truth;
  for (int k = 0; k <= o.steps; ++k) {
    for (int i = 1; i <= o.robots; ++i) truth[{i, k}] = SimpleSimTruePose(o, i, k * o.dt);
  }
  for (int i = 1; i <= o.robots; ++i) {
    set.initial[i] = Perturb(truth[{i, 0}], o.initial_rot_sigma, o.initial_trans_sigma, rng);
  }
  for (int k = 0; k <= o.steps; ++k) {
    if (k > 0) {
      for (int i = 1; i <= o.robots; ++i) {
        const SE3 T = truth[{i, k - 1}].Inverse() * truth[{i, k}];
        set.inter_time.push_back({k, i, Perturb(T, o.odom_rot_sigma, o.odom_trans_sigma, rng), 0});
      }
    }
    for (int i = 1; i <= o.robots; ++i) {
      for (int j = 1; j <= o.robots; ++j) {
        if (i == j || (!o.both_directions && j < i)) continue;
        const SE3& Ti = truth[{i, k}];
        const SE3& Tj = truth[{j, k}];
        if ((Ti.translation() - Tj.translation()).norm() >= o.range) continue;
        if (uniform(rng) < o.drop_fraction) continue;
        const SE3 T_ij = Ti.Inverse() * Tj;
        set.inter_robot.push_back(
            {k, i, j, PoseMeasurement{Perturb(T_ij, o.meas_rot_sigma, o.meas_trans_sigma, rng)}, 0});
      }
    }
  }
  set.truth = std::move(truth);
  std::ostringstream meta;
  const auto f = [](double v) { return FormatDouble(v); };
  meta << "# mrloc measurement set (interfaces.md §2)\n"
       << "generator: mrloc simulate (simple loops)\n"
       << "robots: " << o.robots << "\n"
       << "steps: " << o.steps + 1 << "  # k = 0.." << o.steps << "\n"
       << "dt: " << f(o.dt) << "\n"
       << "seed: " << seed << "\n"
       << "noise:\n"
       << "  model: right-multiplied Gaussian (rotation Exp(n), translation additive)\n"
       << "  odom_rot_sigma: " << f(o.odom_rot_sigma) << "\n"
       << "  odom_trans_sigma: " << f(o.odom_trans_sigma) << "\n"
       << "  meas_rot_sigma: " << f(o.meas_rot_sigma) << "\n"
       << "  meas_trans_sigma: " << f(o.meas_trans_sigma) << "\n"
       << "  initial_rot_sigma: " << f(o.initial_rot_sigma) << "\n"
       << "  initial_trans_sigma: " << f(o.initial_trans_sigma) << "\n"
       << "range: " << f(o.range) << "\n"
       << "drop_fraction: " << f(o.drop_fraction) << "\n";
  set.meta_yaml = meta.str();
  return set;
}

}  // namespace mrloc
