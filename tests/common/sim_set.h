// A simulated measurement set written to a directory, for CLI and config tests.
#pragma once

#include <filesystem>

#include "datasets/io/measurement_io.h"
#include "datasets/sim/simulator.h"

namespace mrloc::test {

// The default simulator with `robots` robots and steps 0..`steps`, trial `seed`, written to dir.
inline void WriteSimulatedSet(const std::filesystem::path& dir, int robots, int steps, std::uint64_t seed) {
  SimOptions o;
  o.robots = robots;
  o.steps = steps;
  WriteMeasurementSet(dir, Simulate(o, seed));
}

}  // namespace mrloc::test
