// counter_rng.hpp: counter-based random numbers keyed by (seed, particle id, step, stream),
// so a particle draws the same numbers on 1 or N threads and on any backend (docs/physics.md 8.3).
// The mixer is SplitMix64's finaliser (Steele, Lea & Flood 2014), applied to each key word in
// turn; it passes BigCrush as a counter-based generator when the counter varies.
#pragma once
#include <cstdint>
#include "kokkos_compat.hpp"

namespace spoutflow {

KOKKOS_INLINE_FUNCTION std::uint64_t splitmix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

struct CounterRng {
  std::uint64_t key;
  KOKKOS_INLINE_FUNCTION CounterRng(std::uint64_t seed, std::uint64_t id, std::uint64_t step, std::uint64_t stream)
      : key(splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ id) ^ step) ^ stream)) {}
  // k-th 64-bit draw of this key
  KOKKOS_INLINE_FUNCTION std::uint64_t bits(std::uint64_t k) const { return splitmix64(key ^ splitmix64(k)); }
  // uniform in [0, 1) with 53 random bits
  KOKKOS_INLINE_FUNCTION double uniform(std::uint64_t k) const { return double(bits(k) >> 11) * 0x1.0p-53; }
};

}  // namespace spoutflow
