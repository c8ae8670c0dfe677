#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "tgboa/core/latency_histogram.hpp"

namespace tgboa::core {
namespace {

TEST(LatencyHistogram, PercentilesTrackExactQuantilesWithinTwoPercent) {
  std::mt19937 rng(3);
  std::lognormal_distribution<double> dist(5.0, 1.2);  // ~150 us median, long tail
  std::vector<double> us;
  LatencyHistogram h;
  for (int i = 0; i < 20000; ++i) {
    const double v = dist(rng);
    us.push_back(std::floor(v));
    h.record_ns(static_cast<std::int64_t>(v * 1000.0));
  }
  std::sort(us.begin(), us.end());
  for (const double q : {0.5, 0.9, 0.99, 0.999}) {
    const double exact = us[static_cast<std::size_t>(std::ceil(q * us.size())) - 1];
    EXPECT_NEAR(h.percentile_us(q), exact, std::max(1.0, 0.02 * exact)) << q;
  }
  EXPECT_EQ(h.count(), 20000u);
  EXPECT_NEAR(h.max_us(), us.back(), 1.0);  // us[] holds whole microseconds
}

TEST(LatencyHistogram, ExactBelow128UsAndClampedToExtremes) {
  LatencyHistogram h;
  for (int i = 0; i < 100; ++i) h.record_ns(42'000);
  EXPECT_DOUBLE_EQ(h.percentile_us(0.5), 42.0);
  h.record_ns(5'000'000'000'000);  // 5000 s: past the last octave, still counted
  EXPECT_EQ(h.count(), 101u);
  EXPECT_DOUBLE_EQ(h.max_us(), 5e9);
  EXPECT_DOUBLE_EQ(h.percentile_us(1.0), 5e9);
  h.record_ns(-5);  // clock step: counted as 0
  for (int i = 0; i < 1000; ++i) h.record_ns(INT64_MAX / 4);  // a sender clock years off must not overflow the mean
  EXPECT_GT(h.mean_us(), 0.0);
  EXPECT_DOUBLE_EQ(h.min_us(), 0.0);
}

TEST(LatencyHistogram, MergeEqualsRecordingEverything) {
  LatencyHistogram a, b, all;
  for (int i = 0; i < 1000; ++i) {
    (i % 2 ? a : b).record_ns(i * 7919);
    all.record_ns(i * 7919);
  }
  a.merge(b);
  for (const double q : {0.1, 0.5, 0.99}) EXPECT_DOUBLE_EQ(a.percentile_us(q), all.percentile_us(q));
  EXPECT_EQ(a.count(), all.count());
  EXPECT_EQ(LatencyHistogram{}.percentile_us(0.5), 0.0);
}

}  // namespace
}  // namespace tgboa::core
