// Time → step association (docs/run-format.md §Steps): a row at time t belongs to step
// k = round((t − t0)/dt) when |t − t0 − k·dt| ≤ tolerance. One rule for camera frames, timed
// measurement files and overhead truth, so every stage associates the same way.
#pragma once

#include <cmath>
#include <optional>

namespace mrloc {

struct StepClock {
  double t0 = 0;         // time of step 0, s
  double dt = 0.2;       // polling period, s
  double tolerance = 0;  // max |t − t0 − k·dt|, s

  double TimeOf(long k) const { return t0 + static_cast<double>(k) * dt; }
  // The step t belongs to: k >= 0 within the tolerance, or none.
  std::optional<long> StepOf(double t) const {
    const long k = std::lround((t - t0) / dt);
    if (k < 0 || std::abs(t - t0 - static_cast<double>(k) * dt) > tolerance) return std::nullopt;
    return k;
  }
  // Whether t lies within steps 0..K, widened by the tolerance.
  bool InSpan(double t, long K) const { return t >= t0 - tolerance && t <= TimeOf(K) + tolerance; }
};

}  // namespace mrloc
