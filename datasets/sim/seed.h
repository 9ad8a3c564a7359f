// Deterministic per-trial seeds: trial t of a study with master seed S uses TrialSeed(S, t),
// so any single trial can be re-run alone and gives the same data.
#pragma once

#include <cstdint>

namespace mrloc {

// SplitMix64 finaliser (Steele, Lea & Flood 2014): a bijective mix of 64 bits.
constexpr std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

constexpr std::uint64_t TrialSeed(std::uint64_t master_seed, std::uint64_t trial) {
  return SplitMix64(SplitMix64(master_seed) ^ trial);
}

}  // namespace mrloc
