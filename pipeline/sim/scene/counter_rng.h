#pragma once
// Counter-based random numbers: every draw is a pure function of (seed, stream, a, b), so results
// do not depend on the order or the thread in which rays are processed. Streams keep the draws of
// different effects independent.
#include <cmath>
#include <cstdint>

#include "sim/random.h"

namespace metroloc::sim {

enum class RngStream : std::uint64_t {
  kLidarNoise = 1,  // range and intensity noise (a pair of normals)
  kLidarDropout = 2,
  kCameraNoise = 4,
  kLiningRing = 5,
  kFixture = 6,
  kTexture = 7,
  kSurfaceSample = 8,
};

// mix64 (SplitMix64's finaliser) comes from sim/random.h, shared with the rest of the simulator.
inline std::uint64_t counterHash(std::uint64_t seed, RngStream stream, std::uint64_t a, std::uint64_t b = 0) {
  return mix64(mix64(mix64(seed ^ (static_cast<std::uint64_t>(stream) << 56)) ^ a) ^ mix64(b + 0x632BE59BD9B4E019ull));
}

// Uniform in [0, 1), 53 bits.
inline double uniform01(std::uint64_t h) { return static_cast<double>(h >> 11) * 0x1.0p-53; }

// Two independent standard normal draws from one hash (both halves of Box-Muller).
inline void standardNormalPair(std::uint64_t h, double& a, double& b) {
  const double u1 = (static_cast<double>(h >> 32) + 1.0) * 0x1.0p-32;  // (0, 1]
  const double u2 = static_cast<double>(h & 0xFFFFFFFFull) * 0x1.0p-32;
  const double r = std::sqrt(-2.0 * std::log(u1));
  a = r * std::cos(2.0 * M_PI * u2);
  b = r * std::sin(2.0 * M_PI * u2);
}

}  // namespace metroloc::sim
