#pragma once
// NTP-epoch time as carried by the RFC 6051 header extension. GStreamer's
// reference timestamp meta (caps timestamp/x-ntp) holds nanoseconds since
// 1900-01-01 00:00 UTC; these helpers convert to and from the Unix epoch and
// read the realtime clock. Any thread.

#include <cstdint>
#include <ctime>

namespace tgboa::ingest {

// Seconds between the NTP epoch (1900) and the Unix epoch (1970).
inline constexpr std::int64_t kNtpUnixOffsetS = 2'208'988'800;
inline constexpr std::int64_t kNsPerS = 1'000'000'000;

[[nodiscard]] constexpr std::int64_t unix_to_ntp_ns(std::int64_t unix_ns) noexcept {
  return unix_ns + kNtpUnixOffsetS * kNsPerS;
}
[[nodiscard]] constexpr std::int64_t ntp_to_unix_ns(std::int64_t ntp_ns) noexcept {
  return ntp_ns - kNtpUnixOffsetS * kNsPerS;
}

// CLOCK_REALTIME as NTP-epoch nanoseconds: what a sender stamps at capture.
[[nodiscard]] inline std::int64_t realtime_ntp_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return unix_to_ntp_ns(static_cast<std::int64_t>(ts.tv_sec) * kNsPerS + ts.tv_nsec);
}

}  // namespace tgboa::ingest
