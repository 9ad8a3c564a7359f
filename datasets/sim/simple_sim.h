// A minimal simulator: r robots on interleaved 3D loops, noisy inter-time poses and inter-robot
// pose measurements between robots within range. It writes the spec's measurement set with
// truth.csv and meta.yaml. Later studies (zig-zag paths, VMF noise) grow out of this.
//
// Noise model: a measured pose is the true one right-multiplied by (Exp(n_R), n_t), with n_R and
// n_t zero-mean Gaussian with per-axis standard deviations below. Random numbers come from
// std::mt19937_64 and libstdc++'s distributions, so a seed reproduces a trial exactly with the
// same standard library.
#pragma once

#include <cstdint>

#include "estimate/graph/measurement_set.h"

namespace mrloc {

struct SimpleSimOptions {
  int robots = 5;                   // team size r (1..100)
  int steps = 200;                  // last step K; the set has steps 0..K
  double dt = 0.2;                  // seconds per step (recorded in meta.yaml)
  double speed = 0.5;               // m/s along each loop
  double radius = 4.0;              // m, radius of each robot's loop
  double spacing = 3.0;             // m between neighbouring loop centres (along x)
  double climb = 0.5;               // m, amplitude of the vertical oscillation
  double range = 7.0;               // m; robots closer than this can measure each other
  double drop_fraction = 0.25;      // fraction of the potential inter-robot measurements dropped
  bool both_directions = false;     // if true, i→j and j→i are separate potential measurements
  double odom_rot_sigma = 0.01;     // rad per axis, inter-time rotation noise
  double odom_trans_sigma = 0.01;   // m per axis, inter-time translation noise
  double meas_rot_sigma = 0.01;     // rad per axis, inter-robot rotation noise
  double meas_trans_sigma = 0.01;   // m per axis, inter-robot translation noise
  double initial_rot_sigma = 0;     // rad per axis, noise of initial.csv about the truth
  double initial_trans_sigma = 0;   // m per axis, noise of initial.csv about the truth

  // Throws UsageError naming the first bad field.
  void Validate() const;
};

// True pose of robot `robot` (1-based) at time t: position on its loop, body x along the velocity,
// body z as close to world up as the velocity allows.
SE3 SimpleSimTruePose(const SimpleSimOptions& options, int robot, double t);

// One trial. `seed` drives all noise and drops.
MeasurementSet SimulateSimple(const SimpleSimOptions& options, std::uint64_t seed);

}  // namespace mrloc
