#pragma once
// Counter-based random numbers for the seeded blocks of this folder (GaussianNoiseSource,
// JitteredHold): the k-th draw of a stream is a pure function of (seed, stream, k), so a block
// needs no RNG state in its context, equal seeds give equal runs, and a draw does not depend on
// which events ran before it. splitmix64's finaliser (Steele, Lea & Flood) hashes the counter.
// Not installed.

#include <cmath>
#include <cstdint>
#include <numbers>

namespace dac::systems::internal {

inline std::uint64_t Mix64(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// 64 random bits, draw `k` of stream `stream` under `seed`.
inline std::uint64_t CounterBits(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  return Mix64(Mix64(Mix64(seed) ^ stream) ^ k);
}

/// Uniform in [0, 1).
inline double CounterUniform(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  return static_cast<double>(CounterBits(seed, stream, k) >> 11) * 0x1.0p-53;
}

/// Standard normal (Box–Muller on draws 2k and 2k + 1 of the stream).
inline double CounterNormal(std::uint64_t seed, std::uint64_t stream, std::uint64_t k) {
  const double u1 = 1.0 - CounterUniform(seed, stream, 2 * k);  // (0, 1]
  const double u2 = CounterUniform(seed, stream, 2 * k + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace dac::systems::internal
