#pragma once
// Nanoseconds between two steady_clock readings, as the benchmark records store them. Private to src/bench.

#include <chrono>
#include <cstdint>

namespace tgboa::bench::detail {

inline std::int64_t since_ns(std::chrono::steady_clock::time_point t0, std::chrono::steady_clock::time_point t1) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count();
}

}  // namespace tgboa::bench::detail
