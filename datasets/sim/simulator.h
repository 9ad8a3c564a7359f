// The scenario simulator: r robots on 3D paths, noisy inter-time poses, and inter-robot
// measurements of one type between robots within range. It writes the spec's measurement set
// with truth.csv and meta.yaml. It covers the scenarios of Knuth & Barooah Sec. 6–7:
//
//   path      what                                                   paper
//   loops     interleaved 3D loops (mrloc's default sample)           –
//   zigzag    five distinct 3D zig-zags, side by side                 Fig. 3(a), Sec. 6.1–6.2
//   setpoint  random walks that tend to a moving set point            Sec. 6.4, Fig. 10(a)
//   parallel  straight, roughly parallel lines                        Sec. 7
//   sinusoid  3D sinusoids                                            Sec. 6.3
//
// Body x points along the velocity, body z as close to world up as the velocity allows.
//
// Neighbour rule (Sec. 6.1): robots closer than `range` can measure each other, and a fraction
// `drop_fraction` of those potential measurements is dropped at random.
//
// Noise: a measured rotation is the true one right-multiplied by a noise rotation, drawn either
// from VMF(identity, κ) on unit quaternions (Wood's exact sampler, vmf.h) or as Exp(n) with
// Gaussian n. Translations get additive Gaussian noise. A bearing is rotated by a noise rotation
// of the inter-robot model, and a distance gets Gaussian noise (then clamped at 0). For the
// distributed MAP paper's setting (Nerurkar et al. 2009, Sec. VI: σ_v = 2 % v, σ_ω = 1°/s,
// σ_d = 2 % d, distance and bearing to every robot) the noise can also grow with the speed and the
// distance (odom_speed_fraction, odom_yaw_rate_sigma, distance_fraction), and a bearing row can
// come with a distance row (with_distance). Each row's covariance is the one it was drawn with.
//
// Outliers (outliers.h): `outlier_fraction` of the inter-robot rows become gross errors, listed
// in outliers.csv, which only scoring reads.
//
// Randomness comes from three streams: the noise of each trial (its seed), the drop pattern and
// the random paths. The last two can be held fixed across trials (`neighbour_seed`,
// `path_seed`), as the paper does, so that only the noise varies from run to run. The streams
// use std::mt19937_64 and libstdc++'s distributions, so a seed reproduces a trial exactly with
// the same standard library.
#pragma once

#include <span>
#include <string_view>

#include <cstdint>
#include <string>

#include "estimate/common/fields.h"
#include "estimate/graph/measurement_set.h"

namespace mrloc {

// The robots' true paths (the table above).
enum class SimPath { kLoops, kZigzag, kSetpoint, kParallel, kSinusoid };
inline constexpr std::string_view kSimPathNames[] = {"loops", "zigzag", "setpoint", "parallel", "sinusoid"};
inline std::span<const std::string_view> EnumNames(SimPath) { return kSimPathNames; }

// The rotation noise of inter-time rows and of inter-robot rotations and bearings.
enum class RotationNoiseModel {
  kGaussian,  // Exp(σ·n), n ~ N(0, I₃)
  kVmf,       // von Mises–Fisher on unit quaternions, concentration κ (vmf.h)
};
inline constexpr std::string_view kRotationNoiseModelNames[] = {"gaussian", "vmf"};
inline std::span<const std::string_view> EnumNames(RotationNoiseModel) { return kRotationNoiseModelNames; }

struct SimOptions {
  int robots = 5;                   // team size r (1..100)
  int steps = 200;                  // last step K; the set has steps 0..K
  double dt = 0.2;                  // seconds per step
  SimPath path = SimPath::kLoops;   // loops | zigzag | setpoint | parallel | sinusoid
  double speed = 0.5;               // m/s along each path
  double radius = 4.0;              // loops: loop radius (m); setpoint: set-point orbit radius
  double spacing = 3.0;             // m between neighbouring robots' paths (across the motion)
  double climb = 0.5;               // m, amplitude of the vertical motion
  double amplitude = 2.0;           // zigzag, sinusoid: m, amplitude of the lateral motion
  double period = 20.0;             // zigzag, sinusoid: s, period of the lateral motion
  std::int64_t path_seed = -1;      // setpoint: >= 0 holds the random paths fixed across trials
  double range = 7.0;               // m; robots closer than this can measure each other
  double drop_fraction = 0.25;      // fraction of the potential inter-robot measurements dropped
  std::int64_t neighbour_seed = -1; // >= 0 holds the drop pattern fixed across trials
  bool both_directions = false;     // if true, i→j and j→i are separate potential measurements
  int measurement_every = 1;        // inter-robot measurements only at steps k with k % this == 0
                                    // (ΔT = measurement_every·dt; Fig. 9)
  MeasurementType type = MeasurementType::kPose;  // inter-robot measurement type written
  RotationNoiseModel rotation_noise = RotationNoiseModel::kGaussian;  // gaussian | vmf
  double odom_rot_sigma = 0.01;     // gaussian: rad per axis, inter-time rotation noise
  double meas_rot_sigma = 0.01;     // gaussian: rad per axis, inter-robot rotation and bearing noise
  double odom_kappa = 1e4;          // vmf: concentration of the inter-time rotation noise
  double meas_kappa = 1e4;          // vmf: concentration of the inter-robot rotation and bearing noise
  double odom_trans_sigma = 0.01;   // m per axis, inter-time translation noise
  double meas_trans_sigma = 0.01;   // m per axis, inter-robot translation noise
  double distance_sigma = 0.01;     // m, inter-robot distance noise
  // The velocity-proportional noise of Nerurkar et al. (2009), Sec. VI (0: off):
  double odom_speed_fraction = 0;   // σ_v = this·v: noise σ_v·dt along body x of each inter-time translation
  double odom_yaw_rate_sigma = 0;   // σ_ω (rad/s): noise σ_ω·dt about body z of each inter-time rotation
  double distance_fraction = 0;     // σ_d = this·d, combined with distance_sigma: sqrt(σ² + (this·d)²)
  bool with_distance = false;       // type bearing: each bearing row also gets a distance row of the pair
  double initial_rot_sigma = 0;     // rad per axis, noise of initial.csv about the truth
  double initial_trans_sigma = 0;   // m per axis, noise of initial.csv about the truth
  // Gross errors (outliers.h): this fraction of the inter-robot rows, [0, 0.9], listed in
  // outliers.csv (written when > 0); the inliers do not depend on it
  double outlier_fraction = 0;
  OutlierKind outlier_kind = OutlierKind::kMixed;  // wrong_robot | flip | uniform | mixed (outliers.h)

  // Throws UsageError naming the first bad field.
  void Validate() const;
  // The fields above, for config files and the values in effect (estimate/common/fields.h).
  void VisitFields(FieldVisitor& v) {
    v("robots", robots);
    v("steps", steps);
    v("dt", dt);
    v("path", path);
    v("speed", speed);
    v("radius", radius);
    v("spacing", spacing);
    v("climb", climb);
    v("amplitude", amplitude);
    v("period", period);
    v("path_seed", path_seed);
    v("range", range);
    v("drop_fraction", drop_fraction);
    v("neighbour_seed", neighbour_seed);
    v("both_directions", both_directions);
    v("measurement_every", measurement_every);
    v("type", type);
    v("rotation_noise", rotation_noise);
    v("odom_rot_sigma", odom_rot_sigma);
    v("meas_rot_sigma", meas_rot_sigma);
    v("odom_kappa", odom_kappa);
    v("meas_kappa", meas_kappa);
    v("odom_trans_sigma", odom_trans_sigma);
    v("meas_trans_sigma", meas_trans_sigma);
    v("distance_sigma", distance_sigma);
    v("odom_speed_fraction", odom_speed_fraction);
    v("odom_yaw_rate_sigma", odom_yaw_rate_sigma);
    v("distance_fraction", distance_fraction);
    v("with_distance", with_distance);
    v("initial_rot_sigma", initial_rot_sigma);
    v("initial_trans_sigma", initial_trans_sigma);
    v("outlier_fraction", outlier_fraction);
    v("outlier_kind", outlier_kind);
  }
};

// The true trajectory T_0i(k) of every robot, k = 0..K. `seed` drives the random paths
// (setpoint) unless path_seed >= 0.
PoseTable SimTrajectory(const SimOptions& options, std::uint64_t seed);

// One trial. `seed` drives the noise, and the drops and paths unless their seeds are fixed.
MeasurementSet Simulate(const SimOptions& options, std::uint64_t seed);

// Trial t of a study with master seed S: Simulate(options, TrialSeed(S, t)), with the trial
// number and master seed recorded in meta.yaml.
MeasurementSet SimulateTrial(const SimOptions& options, std::uint64_t master_seed, int trial);

// The directory name of trial t: "trial_NNNN".
std::string TrialName(int trial);

}  // namespace mrloc
