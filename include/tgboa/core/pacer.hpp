#pragma once
// Absolute-deadline pacing on CLOCK_MONOTONIC: tick k is due at
// start + k * period, so pacing never drifts however long each iteration
// takes. A late wake-up is followed by immediate catch-up ticks (the next
// deadline is already due); late_ticks() counts wake-ups more than a whole
// period late (a deadline missed).
//
// Threading: a Pacer belongs to the one thread that calls wait_next(); the
// accessors may be read by that thread, or by another after it has joined.
// No allocation, no locks; wait_next() sleeps with clock_nanosleep(TIMER_ABSTIME)
// and retries on EINTR.

#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "tgboa/core/clock.hpp"

namespace tgboa::core {

class Pacer {
 public:
  // Period = round(1e9 / rate_hz) ns; the first deadline is one period after
  // construction (or after restart()). Throws std::invalid_argument unless
  // rate_hz is finite and positive.
  explicit Pacer(double rate_hz) : Pacer(period_of(rate_hz), 0) {}

  [[nodiscard]] static Pacer from_period_ns(std::int64_t period_ns) {
    if (period_ns <= 0) throw std::invalid_argument("pacer period must be positive");
    return Pacer(period_ns, 0);
  }

  // Starts counting deadlines from now again (e.g. after a start-up pause);
  // the statistics are kept.
  void restart() noexcept { deadline_ns_ = monotonic_ns(); }

  // Sleeps until the next deadline and returns how late the wake-up was
  // (now - deadline, ns; >= 0 normally, a few us on a quiet machine).
  std::int64_t wait_next() noexcept {
    deadline_ns_ += period_ns_;
    const timespec ts{static_cast<time_t>(deadline_ns_ / 1'000'000'000),
                      static_cast<long>(deadline_ns_ % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
    const std::int64_t lateness = monotonic_ns() - deadline_ns_;
    ++ticks_;
    if (lateness > period_ns_) ++late_ticks_;
    if (lateness > max_lateness_ns_) max_lateness_ns_ = lateness;
    return lateness;
  }

  [[nodiscard]] std::int64_t period_ns() const noexcept { return period_ns_; }
  // The deadline of the last tick waited for (CLOCK_MONOTONIC ns), or the
  // start time before the first wait_next().
  [[nodiscard]] std::int64_t deadline_ns() const noexcept { return deadline_ns_; }
  [[nodiscard]] std::uint64_t ticks() const noexcept { return ticks_; }
  [[nodiscard]] std::uint64_t late_ticks() const noexcept { return late_ticks_; }
  [[nodiscard]] std::int64_t max_lateness_ns() const noexcept { return max_lateness_ns_; }

 private:
  Pacer(std::int64_t period_ns, int /*tag*/) noexcept : period_ns_(period_ns), deadline_ns_(monotonic_ns()) {}

  static std::int64_t period_of(double rate_hz) {
    if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) throw std::invalid_argument("pacer rate must be positive");
    const auto p = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
    if (p <= 0) throw std::invalid_argument("pacer rate is too high");
    return p;
  }

  std::int64_t period_ns_;
  std::int64_t deadline_ns_;
  std::uint64_t ticks_ = 0;
  std::uint64_t late_ticks_ = 0;
  std::int64_t max_lateness_ns_ = 0;
};

}  // namespace tgboa::core
