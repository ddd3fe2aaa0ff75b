// Rng: the library's one random number generator, and portable draws from it, so that a seed
// gives the same numbers with every standard library (std:: distributions are not portable).
#pragma once

#include <cmath>
#include <cstdint>
#include <istream>
#include <ostream>
#include <random>

namespace lookaround {

/// 64-bit Mersenne twister: standard, fully specified, and its state streams to text.
using Rng = std::mt19937_64;

/// Uniform integer in [0, n), n > 0; rejection sampling so it is unbiased.
inline std::uint64_t uniform_index(Rng& rng, std::uint64_t n) {
  const std::uint64_t limit = Rng::max() - (Rng::max() % n + 1) % n;
  std::uint64_t x;
  do x = rng();
  while (x > limit);
  return x % n;
}
/// A uniform integer in [0, n) from `rng`.
inline int uniform_int(Rng& rng, int n) {
  return static_cast<int>(uniform_index(rng, static_cast<std::uint64_t>(n)));
}

/// Uniform double in [0, 1) with 53 random bits.
inline double uniform01(Rng& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

/// Uniform double in [lo, hi).
inline double uniform(Rng& rng, double lo, double hi) {
  return lo + (hi - lo) * uniform01(rng);
}

/// Standard normal by Box-Muller (one value per call; simple and portable).
inline double normal01(Rng& rng) {
  double u1 = uniform01(rng);
  while (u1 <= 0.0) u1 = uniform01(rng);
  const double u2 = uniform01(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

/// A generator derived from a seed and a stream number, for independent per-item streams.
inline Rng derived_rng(std::uint64_t seed, std::uint64_t stream) {
  std::seed_seq seq{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                    static_cast<std::uint32_t>(stream), static_cast<std::uint32_t>(stream >> 32)};
  return Rng(seq);
}

}  // namespace lookaround
