#include "tgboa/core/pacer.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <thread>

#include "tgboa/core/clock.hpp"

namespace tgboa::core {
namespace {

TEST(Pacer, RejectsNonPositiveRates) {
  EXPECT_THROW(Pacer(0.0), std::invalid_argument);
  EXPECT_THROW(Pacer(-5.0), std::invalid_argument);
  EXPECT_THROW((void)Pacer::from_period_ns(0), std::invalid_argument);
}

TEST(Pacer, RoundsThePeriod) {
  EXPECT_EQ(Pacer(90.0).period_ns(), 11'111'111);
  EXPECT_EQ(Pacer(60.0).period_ns(), 16'666'667);
  EXPECT_EQ(Pacer(1000.0).period_ns(), 1'000'000);
  EXPECT_EQ(Pacer::from_period_ns(123).period_ns(), 123);
}

// Deadlines are absolute: 20 ticks at 200 Hz end about 100 ms after start,
// never before, and the deadline grid is exact.
TEST(Pacer, TicksOnAbsoluteDeadlines) {
  Pacer p(200.0);
  const std::int64_t start = p.deadline_ns();
  for (int k = 1; k <= 20; ++k) {
    const std::int64_t late = p.wait_next();
    EXPECT_GE(late, 0);
    EXPECT_EQ(p.deadline_ns(), start + k * p.period_ns());
  }
  const std::int64_t elapsed = monotonic_ns() - start;
  EXPECT_GE(elapsed, 20 * p.period_ns());
  EXPECT_EQ(p.ticks(), 20u);
}

// A stall longer than a period makes the next tick late and counted; the
// ticks after it catch up at once rather than drifting.
TEST(Pacer, CountsLateTicksAndCatchesUp) {
  Pacer p(1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const std::int64_t late = p.wait_next();
  EXPECT_GT(late, p.period_ns());
  EXPECT_EQ(p.late_ticks(), 1u);
  EXPECT_GE(p.max_lateness_ns(), late);
  // The following deadlines are already due: they return without sleeping.
  const std::int64_t t0 = monotonic_ns();
  for (int k = 0; k < 5; ++k) (void)p.wait_next();
  EXPECT_LT(monotonic_ns() - t0, 8'000'000);
}

TEST(Pacer, RestartStartsTheGridFromNow) {
  Pacer p(100.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  const std::int64_t before = monotonic_ns();
  p.restart();
  EXPECT_GE(p.deadline_ns(), before);
  (void)p.wait_next();
  // Without restart() the first deadline would be 20 ms in the past.
  EXPECT_GE(p.deadline_ns(), before + p.period_ns());
}

TEST(Clock, ProcessCpuTimeGrowsWithWork) {
  const double t0 = process_cpu_s();
  volatile double x = 0.0;
  const std::int64_t until = monotonic_ns() + 30'000'000;
  while (monotonic_ns() < until) x = x + 1.0;
  const double spent = process_cpu_s() - t0;
  EXPECT_GT(spent, 0.0);
  EXPECT_LT(spent, 5.0);
}

}  // namespace
}  // namespace tgboa::core
