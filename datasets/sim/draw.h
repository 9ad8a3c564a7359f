// Random vectors drawn in an order every compiler keeps. The order in which a function's arguments
// are evaluated is unspecified, so Vec3(n(rng), n(rng), n(rng)) drew its coordinates last first
// under gcc and first first under clang, and the two builds simulated different sets. Draw3 fixes
// gcc's order (z, then y, then x), so the sets gcc wrote before stay as they were.
#pragma once

#include <random>

#include "estimate/lie/types.h"

namespace mrloc {

template <class Distribution>
Vec3 Draw3(Distribution& d, std::mt19937_64& rng) {
  const double z = d(rng);
  const double y = d(rng);
  const double x = d(rng);
  return Vec3(x, y, z);
}

}  // namespace mrloc
