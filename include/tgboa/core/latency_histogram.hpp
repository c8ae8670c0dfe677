#pragma once
// A fixed-size log-linear histogram of durations (HdrHistogram's idea, two
// significant digits): exact to 1 us below 128 us, then 64 buckets per power
// of two (relative error < 1.6%) up to ~35 minutes. Recording is O(1) with no
// allocation, so the hot path may record; percentiles are computed on read.
// Not thread-safe: each thread records into its own and they are merged.

#include <array>
#include <cstdint>

namespace tgboa::core {

class LatencyHistogram {
 public:
  static constexpr int kSubBuckets = 64;
  static constexpr int kLinearLimitUs = 2 * kSubBuckets;  // exact below this
  static constexpr int kOctaves = 26;
  static constexpr int kBuckets = kLinearLimitUs + kOctaves * kSubBuckets;

  void record_ns(std::int64_t duration_ns) noexcept;
  void merge(const LatencyHistogram& other) noexcept;
  void reset() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double max_us() const noexcept { return static_cast<double>(max_ns_) / 1e3; }
  [[nodiscard]] double min_us() const noexcept { return count_ ? static_cast<double>(min_ns_) / 1e3 : 0.0; }
  [[nodiscard]] double mean_us() const noexcept {
    return count_ ? sum_ns_ / 1e3 / static_cast<double>(count_) : 0.0;
  }
  // Value at quantile q in [0, 1] (bucket midpoint, clamped to [min, max]), in us.
  [[nodiscard]] double percentile_us(double q) const noexcept;
  // Fraction of samples above threshold_us.
  [[nodiscard]] std::uint64_t count_above_us(double threshold_us) const noexcept;

 private:
  static int bucket_of(std::int64_t us) noexcept;
  static double bucket_low_us(int bucket) noexcept;
  static double bucket_high_us(int bucket) noexcept;

  std::array<std::uint64_t, kBuckets> buckets_{};
  std::uint64_t count_ = 0;
  double sum_ns_ = 0.0;  // double: a wild input (a clock years off) must not overflow it
  std::int64_t max_ns_ = 0;
  std::int64_t min_ns_ = INT64_MAX;
};

}  // namespace tgboa::core
