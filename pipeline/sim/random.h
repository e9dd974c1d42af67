#pragma once
// Counter-based random numbers: a value depends only on (seed, stream, index), never on the order
// in which they are drawn, so parallel simulation is deterministic for any thread count.
#include <cmath>
#include <cstdint>

namespace metroloc::sim {

// SplitMix64 finaliser (Steele, Lea, Flood 2014): a good 64-bit mixing function.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint64_t stream) : key_(mix64(seed ^ mix64(stream + 0x632be59bd9b4e019ULL))) {}
  std::uint64_t bits(std::uint64_t index) const { return mix64(key_ ^ mix64(index)); }
  // Uniform in (0, 1).
  double uniform(std::uint64_t index) const { return ((bits(index) >> 11) + 0.5) * (1.0 / 9007199254740992.0); }
  // Standard normal (Box-Muller on two counters).
  double normal(std::uint64_t index) const {
    const double u1 = uniform(2 * index), u2 = uniform(2 * index + 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }

 private:
  std::uint64_t key_;
};

}  // namespace metroloc::sim
