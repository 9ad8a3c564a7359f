#include "datasets/sim/simulator.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>

#include "datasets/io/csv.h"
#include "datasets/sim/draw.h"
#include "datasets/sim/outliers.h"
#include "datasets/sim/seed.h"
#include "datasets/sim/vmf.h"
#include "estimate/common/error.h"

namespace mrloc {

namespace {

constexpr double kPi = std::numbers::pi;

// Body frame from a velocity: x along v, z as close to world up as v allows.
SO3 HeadingFromVelocity(const Vec3& v, const SO3& fallback) {
  if (v.norm() < 1e-12) return fallback;
  const Vec3 x = v.normalized();
  Vec3 y = Vec3::UnitZ().cross(x);
  if (y.norm() < 1e-9) y = Vec3::UnitY();  // moving straight up
  y.normalize();
  Mat3 R;
  R << x, y, x.cross(y);
  return SO3::FromMatrix(R);
}

// Triangle wave with period 1 and range [−1, 1], and its derivative.
double Tri(double s) {
  const double f = s - std::floor(s);
  return f < 0.5 ? 4 * f - 1 : 3 - 4 * f;
}
double TriSlope(double s) { return (s - std::floor(s)) < 0.5 ? 4.0 : -4.0; }

// Closed-form paths: position and velocity of robot i (0-based) at time t.
void AnalyticPath(const SimOptions& o, int i, double t, Vec3* p, Vec3* v) {
  // Robot i's path does not depend on the team size (Fig. 5 compares teams of 1..5).
  const double lateral = o.spacing * i;
  if (o.path == SimPath::kLoops) {
    const double w = o.speed / o.radius;
    const double a = w * t + 2 * kPi * i / o.robots;
    *p = Vec3(o.spacing * i + o.radius * std::cos(a), o.radius * std::sin(a), 1 + o.climb * std::sin(2 * a));
    *v = Vec3(-o.radius * w * std::sin(a), o.radius * w * std::cos(a), 2 * w * o.climb * std::cos(2 * a));
  } else if (o.path == SimPath::kZigzag) {
    // Distinct zig-zags: each robot its own lateral and vertical period and phase.
    const double P = o.period * (1 + 0.15 * i), Q = 1.7 * o.period * (1 + 0.1 * i);
    const double phase = 0.2 * i;
    *p = Vec3(o.speed * t, lateral + o.amplitude * Tri(t / P + phase), 1 + o.climb * Tri(t / Q + phase));
    *v = Vec3(o.speed, o.amplitude * TriSlope(t / P + phase) / P, o.climb * TriSlope(t / Q + phase) / Q);
  } else if (o.path == SimPath::kSinusoid) {
    const double w = 2 * kPi / o.period, phase = 0.7 * i;
    *p = Vec3(o.speed * t, lateral + o.amplitude * std::sin(w * t + phase), 1 + o.climb * std::sin(0.5 * w * t + phase));
    *v = Vec3(o.speed, o.amplitude * w * std::cos(w * t + phase), 0.5 * w * o.climb * std::cos(0.5 * w * t + phase));
  } else {  // parallel: straight lines, headings a little apart
    const double heading = 0.01 * i;
    const Vec3 dir(std::cos(heading), std::sin(heading), 0);
    *p = Vec3(0, lateral, 0.3) + o.speed * t * dir;
    *v = o.speed * dir;
  }
}

// Sec. 6.4: every robot steps `speed·dt`, towards a moving set point with a probability that
// grows with its distance from it (min(1, d / (2·radius))), in a random direction otherwise.
std::vector<std::vector<Vec3>> SetpointPaths(const SimOptions& o, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> uniform(0, 1);
  std::vector<std::vector<Vec3>> pos(o.robots);
  for (int i = 0; i < o.robots; ++i) {
    pos[i].push_back(Vec3(o.spacing * i, 0, 1) + Draw3(n, rng).cwiseProduct(Vec3(1, 1, 0.2)));
  }
  const double step = o.speed * o.dt;
  for (int k = 1; k <= o.steps; ++k) {
    const double a = o.speed / (2 * o.radius) * k * o.dt;  // the set point orbits slowly
    const Vec3 target(2 * o.radius * std::cos(a), 2 * o.radius * std::sin(a), 1 + o.climb * std::sin(3 * a));
    for (int i = 0; i < o.robots; ++i) {
      const Vec3& p = pos[i].back();
      const Vec3 to = target - p;
      Vec3 dir;
      if (uniform(rng) < std::min(1.0, to.norm() / (2 * o.radius)) && to.norm() > 1e-9) {
        dir = to.normalized();
      } else {
        dir = Draw3(n, rng).cwiseProduct(Vec3(1, 1, 0.3)).normalized();
      }
      pos[i].push_back(p + step * dir);
    }
  }
  return pos;
}

SO3 RotationNoise(RotationNoiseModel model, double sigma, double kappa, std::mt19937_64& rng) {
  if (model == RotationNoiseModel::kVmf) return SampleVmfRotation(kappa, rng);
  std::normal_distribution<double> n(0, 1);
  return SO3::Exp(sigma * Draw3(n, rng));
}

// d + n, n ~ N(0, distance_sigma² + (distance_fraction·d)²), clamped at 0.
DistanceMeasurement NoisyDistance(const SimOptions& o, double d, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  const double sigma = o.distance_fraction > 0 ? std::hypot(o.distance_sigma, o.distance_fraction * d) : o.distance_sigma;
  return DistanceMeasurement{std::max(0.0, d + sigma * n(rng))};
}
Vec3 Gauss3(double sigma, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, sigma > 0 ? sigma : 1);
  return sigma > 0 ? Draw3(n, rng) : Vec3::Zero();
}

}  // namespace

void SimOptions::Validate() const {
  auto fail = [](const std::string& what) { throw UsageError("simulate: " + what); };
  if (robots < 1 || robots > 100) fail("robots must be in 1..100");
  if (steps < 0) fail("steps must be >= 0");
  if (!(dt > 0)) fail("dt must be > 0");
  if (!(speed > 0)) fail("speed must be > 0");
  if (!(radius > 0) || !(period > 0)) fail("radius and period must be > 0");
  if (!(spacing >= 0) || !(climb >= 0) || !(range >= 0) || !(amplitude >= 0)) {
    fail("spacing, climb, amplitude and range must be >= 0");
  }
  if (!(drop_fraction >= 0 && drop_fraction <= 1)) fail("drop_fraction must be in [0, 1]");
  if (measurement_every < 1) fail("measurement_every must be >= 1");
  if (!(odom_kappa > 0) || !(meas_kappa > 0)) fail("odom_kappa and meas_kappa must be > 0");
  if (with_distance && type != MeasurementType::kBearing) fail("with_distance needs type: bearing");
  if (!(outlier_fraction >= 0 && outlier_fraction <= 0.9)) fail("outlier_fraction must be in [0, 0.9]");
  if (outlier_kind == OutlierKind::kWrongRobot && robots < 3) fail("outlier_kind: wrong_robot needs robots >= 3");
  for (double s : {odom_rot_sigma, odom_trans_sigma, meas_rot_sigma, meas_trans_sigma, distance_sigma,
                   initial_rot_sigma, initial_trans_sigma, odom_speed_fraction, odom_yaw_rate_sigma,
                   distance_fraction}) {
    if (!(s >= 0) || !std::isfinite(s)) fail("noise standard deviations must be finite and >= 0");
  }
}

PoseTable SimTrajectory(const SimOptions& o, std::uint64_t seed) {
  PoseTable truth;
  if (o.path == SimPath::kSetpoint) {
    std::mt19937_64 path_rng(o.path_seed >= 0 ? SplitMix64(static_cast<std::uint64_t>(o.path_seed))
                                              : SplitMix64(seed ^ 0x70617468ULL));
    const auto pos = SetpointPaths(o, path_rng);
    for (int i = 0; i < o.robots; ++i) {
      SO3 R;
      for (int k = 0; k <= o.steps; ++k) {
        const Vec3 v = k < o.steps ? Vec3(pos[i][k + 1] - pos[i][k]) : Vec3(pos[i][k] - pos[i][k - (k > 0)]);
        R = HeadingFromVelocity(v, R);
        truth[{i + 1, k}] = SE3(R, pos[i][k]);
      }
    }
    return truth;
  }
  for (int i = 0; i < o.robots; ++i) {
    for (int k = 0; k <= o.steps; ++k) {
      Vec3 p, v;
      AnalyticPath(o, i, k * o.dt, &p, &v);
      truth[{i + 1, k}] = SE3(HeadingFromVelocity(v, SO3()), p);
    }
  }
  return truth;
}

namespace {

// Per-axis variance of the rotation noise: σ² (Gaussian) or the VMF tangent variance.
double RotationVariance(const SimOptions& o, double sigma, double kappa) {
  return o.rotation_noise == RotationNoiseModel::kVmf ? VmfTangentVariance(kappa) : sigma * sigma;
}

Mat6 PoseCovariance(double trans_var, double rot_var) {
  Mat6 c = Mat6::Zero();
  c.diagonal() << trans_var, trans_var, trans_var, rot_var, rot_var, rot_var;
  return c;
}

// The covariance of the noise each row was drawn with (docs/formats.md §2.1). A translation
// t + δ, δ ~ N(0, σ²I), of T = (R, t) is ρ = Jl(φ)⁻¹Rᵀδ in T·Exp(ξ): σ²I to first order, as δ is
// isotropic. A rotation R·ΔR is φ = Log(ΔR) exactly. A bearing Exp(φ)τ moves by φ × τ, whose
// tangent part is isotropic: var·I₂. A file whose noise has a zero variance gets none (its
// matrix would be singular); initial.csv gets one only when its pose is noisy.
//
// The velocity-proportional odometry noise adds (σ_v·dt)² along body x of the previous frame to
// the translation's δ (so Cov(ρ) = Rᵀ Σ_δ R with R the row's rotation) and (σ_ω·dt)² about body z
// to the rotation's. A distance's variance is distance_sigma² + (distance_fraction·d)², d true.
void AttachCovariances(const SimOptions& o, const PoseTable& truth, MeasurementSet* set) {
  const double odom_t = o.odom_trans_sigma * o.odom_trans_sigma;
  const double odom_r = RotationVariance(o, o.odom_rot_sigma, o.odom_kappa);
  if (odom_t > 0 && odom_r > 0) {
    for (InterTimeRow& r : set->inter_time) {
      Mat6 c = PoseCovariance(odom_t, odom_r);
      if (o.odom_speed_fraction > 0 || o.odom_yaw_rate_sigma > 0) {
        const SE3 T = truth.at({r.robot, r.k - 1}).Inverse() * truth.at({r.robot, r.k});
        const double sv = o.odom_speed_fraction * T.translation().norm(), sw = o.odom_yaw_rate_sigma * o.dt;
        Mat3 S = Mat3::Identity() * odom_t;
        S(0, 0) += sv * sv;
        const Mat3 R = r.T_prev_curr.rotation().matrix();
        c.topLeftCorner<3, 3>() = R.transpose() * S * R;
        c(5, 5) += sw * sw;
      }
      r.cov = c;
    }
  }
  const double meas_t = o.meas_trans_sigma * o.meas_trans_sigma;
  const double meas_r = RotationVariance(o, o.meas_rot_sigma, o.meas_kappa);
  Covariance meas = Covariance::Zero(1, 1);
  switch (o.type) {
    case MeasurementType::kPose: meas = PoseCovariance(meas_t, meas_r); break;
    case MeasurementType::kOrientation: meas = Covariance::Identity(3, 3) * meas_r; break;
    case MeasurementType::kPosition: meas = Covariance::Identity(3, 3) * meas_t; break;
    case MeasurementType::kBearing: meas = Covariance::Identity(2, 2) * meas_r; break;
    case MeasurementType::kDistance: meas = Covariance::Identity(1, 1) * (o.distance_sigma * o.distance_sigma); break;
  }
  const Covariance distance = Covariance::Identity(1, 1) * (o.distance_sigma * o.distance_sigma);
  for (InterRobotRow& r : set->inter_robot) {
    const bool is_distance = TypeOf(r.z) == MeasurementType::kDistance;
    Covariance c = meas;
    if (is_distance) c = distance;
    if (is_distance && o.distance_fraction > 0) {
      const double d = (truth.at({r.observer, r.k}).translation() - truth.at({r.target, r.k}).translation()).norm();
      c(0, 0) += (o.distance_fraction * d) * (o.distance_fraction * d);
    }
    if (c.diagonal().minCoeff() > 0) r.cov = c;
  }
  const double init_t = o.initial_trans_sigma * o.initial_trans_sigma, init_r = o.initial_rot_sigma * o.initial_rot_sigma;
  if (init_t > 0 && init_r > 0)
    for (const auto& [robot, T] : set->initial) set->initial_cov[robot] = PoseCovariance(init_t, init_r);
}

}  // namespace

MeasurementSet Simulate(const SimOptions& o, std::uint64_t seed) {
  o.Validate();
  std::mt19937_64 rng(seed);
  std::mt19937_64 drop_rng(o.neighbour_seed >= 0 ? SplitMix64(static_cast<std::uint64_t>(o.neighbour_seed))
                                                 : SplitMix64(seed ^ 0x64726f70ULL));
  std::uniform_real_distribution<double> uniform(0, 1);
  const MeasurementType type = o.type;
  MeasurementSet set;
  PoseTable truth = SimTrajectory(o, seed);
  for (int i = 1; i <= o.robots; ++i) {
    const SE3& T = truth[{i, 0}];
    // Translation noise first, then rotation (Draw3's order, draw.h).
    const Vec3 dt = Gauss3(o.initial_trans_sigma, rng);
    const SO3 dR = RotationNoise(RotationNoiseModel::kGaussian, o.initial_rot_sigma, 1, rng);
    set.initial[i] = SE3(T.rotation() * dR, T.translation() + dt);
  }
  for (int k = 0; k <= o.steps; ++k) {
    if (k > 0) {
      for (int i = 1; i <= o.robots; ++i) {
        const SE3 T = truth[{i, k - 1}].Inverse() * truth[{i, k}];
        SO3 dR = RotationNoise(o.rotation_noise, o.odom_rot_sigma, o.odom_kappa, rng);
        Vec3 dt = Gauss3(o.odom_trans_sigma, rng);
        if (o.odom_speed_fraction > 0 || o.odom_yaw_rate_sigma > 0) {  // Nerurkar et al. 2009, Sec. VI
          std::normal_distribution<double> n(0, 1);
          dt.x() += o.odom_speed_fraction * T.translation().norm() * n(rng);
          dR = dR * SO3::Exp(Vec3(0, 0, o.odom_yaw_rate_sigma * o.dt * n(rng)));
        }
        set.inter_time.push_back({k, i, SE3(T.rotation() * dR, T.translation() + dt), 0, {}});
      }
    }
    for (int i = 1; i <= o.robots; ++i) {
      for (int j = 1; j <= o.robots; ++j) {
        if (i == j || (!o.both_directions && j < i) || k % o.measurement_every != 0) continue;
        const SE3& Ti = truth[{i, k}];
        const SE3& Tj = truth[{j, k}];
        if ((Ti.translation() - Tj.translation()).norm() >= o.range) continue;
        if (uniform(drop_rng) < o.drop_fraction) continue;
        const SE3 T_ij = Ti.Inverse() * Tj;
        Measurement z;
        switch (type) {
          case MeasurementType::kPose: {
            const Vec3 dt = Gauss3(o.meas_trans_sigma, rng);  // translation first (draw.h)
            const SO3 dR = RotationNoise(o.rotation_noise, o.meas_rot_sigma, o.meas_kappa, rng);
            z = PoseMeasurement{SE3(T_ij.rotation() * dR, T_ij.translation() + dt)};
            break;
          }
          case MeasurementType::kOrientation:
            z = OrientationMeasurement{T_ij.rotation() *
                                       RotationNoise(o.rotation_noise, o.meas_rot_sigma, o.meas_kappa, rng)};
            break;
          case MeasurementType::kPosition:
            z = PositionMeasurement{T_ij.translation() + Gauss3(o.meas_trans_sigma, rng)};
            break;
          case MeasurementType::kBearing: {
            const Vec3 tau = T_ij.translation().normalized();
            z = BearingMeasurement{(RotationNoise(o.rotation_noise, o.meas_rot_sigma, o.meas_kappa, rng) * tau).normalized()};
            break;
          }
          case MeasurementType::kDistance: z = NoisyDistance(o, T_ij.translation().norm(), rng); break;
        }
        set.inter_robot.push_back({k, i, j, z, 0, {}});
        if (o.with_distance) {
          InterRobotRow d;
          d.k = k, d.observer = i, d.target = j;
          d.z = NoisyDistance(o, T_ij.translation().norm(), rng);
          set.inter_robot.push_back(std::move(d));
        }
      }
    }
  }
  for (std::size_t n = 0; n < set.inter_robot.size(); ++n) {
    set.inter_robot[n].source_line = static_cast<long>(n) + 2;  // the line the writer puts it on
  }
  AttachCovariances(o, truth, &set);  // an outlier claims its row's covariance, as a real one does
  if (o.outlier_fraction > 0) {  // outliers.csv only then: sets without outliers stay as they were
    set.outliers = InjectOutliers({o.outlier_fraction, o.outlier_kind, o.range}, o.robots,
                                  SplitMix64(seed ^ 0x6f75746cULL), &set);
  }
  set.truth = std::move(truth);
  const auto f = [](double v) { return FormatDouble(v); };
  std::ostringstream meta;
  meta << "# mrloc measurement set (docs/formats.md §2)\n"
       << "generator: mrloc simulate\n"
       << "path: " << NameOf(o.path) << "\n"
       << "robots: " << o.robots << "\n"
       << "steps: " << o.steps + 1 << "  # k = 0.." << o.steps << "\n"
       << "dt: " << f(o.dt) << "\n"
       << "seed: " << seed << "\n"
       << "type: " << NameOf(o.type) << "\n"
       << "noise:\n"
       << "  rotation: " << NameOf(o.rotation_noise) << "  # right-multiplied noise rotation\n";
  if (o.rotation_noise == RotationNoiseModel::kVmf) {
    meta << "  odom_kappa: " << f(o.odom_kappa) << "\n  meas_kappa: " << f(o.meas_kappa) << "\n";
  } else {
    meta << "  odom_rot_sigma: " << f(o.odom_rot_sigma) << "\n  meas_rot_sigma: " << f(o.meas_rot_sigma) << "\n";
  }
  meta << "  odom_trans_sigma: " << f(o.odom_trans_sigma) << "\n"
       << "  meas_trans_sigma: " << f(o.meas_trans_sigma) << "\n"
       << "  distance_sigma: " << f(o.distance_sigma) << "\n"
       << "  initial_rot_sigma: " << f(o.initial_rot_sigma) << "\n"
       << "  initial_trans_sigma: " << f(o.initial_trans_sigma) << "\n";
  if (o.odom_speed_fraction > 0 || o.odom_yaw_rate_sigma > 0 || o.distance_fraction > 0) {
    meta << "  odom_speed_fraction: " << f(o.odom_speed_fraction) << "\n"
         << "  odom_yaw_rate_sigma: " << f(o.odom_yaw_rate_sigma) << "\n"
         << "  distance_fraction: " << f(o.distance_fraction) << "\n";
  }
  if (o.with_distance) meta << "with_distance: true\n";
  if (o.outlier_fraction > 0) {
    meta << "outlier_fraction: " << f(o.outlier_fraction) << "\n"
         << "outlier_kind: " << NameOf(o.outlier_kind) << "  # outliers.csv lists them\n";
  }
  meta << "range: " << f(o.range) << "\n"
       << "drop_fraction: " << f(o.drop_fraction) << "\n"
       << "neighbour_seed: " << o.neighbour_seed << "\n"
       << "measurement_every: " << o.measurement_every << "\n"
       << "path_seed: " << o.path_seed << "\n";
  set.meta_yaml = meta.str();
  return set;
}

}  // namespace mrloc

namespace mrloc {

MeasurementSet SimulateTrial(const SimOptions& options, std::uint64_t master_seed, int trial) {
  MeasurementSet set = Simulate(options, TrialSeed(master_seed, static_cast<std::uint64_t>(trial)));
  *set.meta_yaml += "trial: " + std::to_string(trial) + "\nmaster_seed: " + std::to_string(master_seed) + "\n";
  return set;
}

std::string TrialName(int trial) {
  char name[32];
  std::snprintf(name, sizeof name, "trial_%04d", trial);
  return name;
}

}  // namespace mrloc
