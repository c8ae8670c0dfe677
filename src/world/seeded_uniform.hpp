#pragma once
// Uniform draws built from raw std::mt19937 outputs. The standard fixes the
// mt19937 sequence but not the algorithm of its distributions, so worlds and
// noise built this way are the same with every standard library.

#include <cstdint>
#include <random>

namespace tgboa::world::detail {

// [0, 1) with 53 random bits, from two 32-bit outputs.
[[nodiscard]] inline double uniform01(std::mt19937& rng) noexcept {
  const std::uint64_t hi = static_cast<std::uint64_t>(rng()) >> 5;  // 27 bits
  const std::uint64_t lo = static_cast<std::uint64_t>(rng()) >> 6;  // 26 bits
  return static_cast<double>((hi << 26) | lo) * 0x1.0p-53;
}

[[nodiscard]] inline double uniform(std::mt19937& rng, double lo, double hi) noexcept {
  return lo + (hi - lo) * uniform01(rng);
}

// An integer in [-amplitude, amplitude]; amplitude >= 0 and small (noise levels).
[[nodiscard]] inline int symmetric_int(std::mt19937& rng, int amplitude) noexcept {
  const auto span = static_cast<std::uint64_t>(2 * amplitude + 1);
  // The modulo bias is below 2^-24 for spans of a few hundred: irrelevant for noise.
  return static_cast<int>(static_cast<std::uint64_t>(rng()) % span) - amplitude;
}

}  // namespace tgboa::world::detail
