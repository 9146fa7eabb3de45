#pragma once
/// Counter-based random numbers: the value for (seed, stream, index) does not depend on the
/// order or thread in which it is drawn, so parallel simulation stays deterministic.
#include <cmath>
#include <cstdint>

namespace pose {

/// SplitMix64 finaliser: a bijective 64-bit mix with good avalanche.
constexpr uint64_t mix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// Uniform double in (0, 1) for a counter triple.
inline double uniformFromCounter(uint64_t seed, uint64_t stream, uint64_t index) {
  const uint64_t bits = mix64(mix64(mix64(seed) ^ stream) ^ index);
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

/// Standard normal for a counter triple (Box–Muller on two independent uniforms).
inline double gaussianFromCounter(uint64_t seed, uint64_t stream, uint64_t index) {
  const double u1 = uniformFromCounter(seed, stream, 2 * index);
  const double u2 = uniformFromCounter(seed, stream, 2 * index + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
}

}  // namespace pose
