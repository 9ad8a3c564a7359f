// Ground truth given as a file of timed poses (docs/run-format.md §Ground truth), resampled at
// the polling steps.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <vector>

#include "estimate/lie/se3.h"

namespace mrloc {

struct TruthSample {
  double t = 0;
  SE3 T_world_body;
};
using TruthSamples = std::map<int, std::vector<TruthSample>>;  // robot → samples in time order

// Reads t,robot,x,y,z,qw,qx,qy,qz or t,robot,x,y,heading (planar, z = 0). A robot's time going
// backwards is an InputError at its line; a repeated time keeps the first row and is counted in
// *duplicates.
TruthSamples ReadTruthSamples(const std::filesystem::path& file, long* duplicates);

// Geodesic interpolation: rotation a·Exp(f·Log(a⁻¹b)), translation linear; f in [0, 1].
SE3 InterpolatePose(const SE3& a, const SE3& b, double f);

// The pose at t: a sample within 1e-9 s of t, else interpolated between the samples around t
// when they are at most `max_span` apart; none otherwise (a gap, or outside the samples).
std::optional<SE3> TruthAt(const std::vector<TruthSample>& samples, double t, double max_span);

}  // namespace mrloc
