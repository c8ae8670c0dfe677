#pragma once
// Clocks for latency measurement. Every per-frame timestamp is CLOCK_MONOTONIC
// nanoseconds (immune to NTP steps); wall-clock (CLOCK_REALTIME) is only used
// to compare against a sender's capture time (RFC 6051 NTP stamps).
// Any thread may call; no allocation, no locks.

#include <sys/resource.h>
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

// CPU time (user + system) consumed so far by the whole process, all threads,
// in seconds (getrusage RUSAGE_SELF; microsecond resolution). Subtract two
// readings to cost a run. Any thread may call.
[[nodiscard]] inline double process_cpu_s() noexcept {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return static_cast<double>(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
         static_cast<double>(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) / 1e6;
}

}  // namespace tgboa::core
