#pragma once
// Clocks for latency measurement. Every per-frame timestamp is CLOCK_MONOTONIC
// nanoseconds (immune to NTP steps); wall-clock (CLOCK_REALTIME) is only used
// to compare against a sender's capture time (RFC 6051 NTP stamps).
// Any thread may call; no allocation, no locks.

#include <time.h>

#include <cstdint>

namespace tgboa::core {

[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

[[nodiscard]] inline std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

[[nodiscard]] inline std::int64_t thread_cpu_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace tgboa::core
