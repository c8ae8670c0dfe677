#include "tgboa/core/latency_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace tgboa::core {

int LatencyHistogram::bucket_of(std::int64_t us) noexcept {
  if (us < 0) us = 0;
  if (us < kLinearLimitUs) return static_cast<int>(us);
  // Octave o >= 0 covers [128 * 2^o, 128 * 2^(o+1)) us in kSubBuckets steps.
  const int msb = 63 - std::countl_zero(static_cast<std::uint64_t>(us));  // >= 7
  const int octave = msb - 7;
  if (octave >= kOctaves) return kBuckets - 1;
  const int sub = static_cast<int>((us >> (msb - 6)) & (kSubBuckets - 1));
  return kLinearLimitUs + octave * kSubBuckets + sub;
}

double LatencyHistogram::bucket_low_us(int bucket) noexcept {
  if (bucket < kLinearLimitUs) return bucket;
  const int octave = (bucket - kLinearLimitUs) / kSubBuckets;
  const int sub = (bucket - kLinearLimitUs) % kSubBuckets;
  const double base = 128.0 * std::ldexp(1.0, octave);
  return base + sub * base / kSubBuckets;
}

double LatencyHistogram::bucket_high_us(int bucket) noexcept {
  if (bucket < kLinearLimitUs) return bucket + 1.0;
  const int octave = (bucket - kLinearLimitUs) / kSubBuckets;
  const double base = 128.0 * std::ldexp(1.0, octave);
  return bucket_low_us(bucket) + base / kSubBuckets;
}

void LatencyHistogram::record_ns(std::int64_t duration_ns) noexcept {
  if (duration_ns < 0) duration_ns = 0;
  ++buckets_[static_cast<std::size_t>(bucket_of(duration_ns / 1000))];
  ++count_;
  sum_ns_ += static_cast<double>(duration_ns);
  max_ns_ = std::max(max_ns_, duration_ns);
  min_ns_ = std::min(min_ns_, duration_ns);
}

void LatencyHistogram::merge(const LatencyHistogram& other) noexcept {
  for (std::size_t i = 0; i < buckets_.size(); ++i) buckets_[i] += other.buckets_[i];
  count_ += other.count_;
  sum_ns_ += other.sum_ns_;
  max_ns_ = std::max(max_ns_, other.max_ns_);
  min_ns_ = std::min(min_ns_, other.min_ns_);
}

void LatencyHistogram::reset() noexcept { *this = LatencyHistogram{}; }

double LatencyHistogram::percentile_us(double q) const noexcept {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // Rank of the sample at quantile q (nearest-rank definition).
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  if (rank >= count_) return max_us();  // the largest sample is known exactly
  std::uint64_t seen = 0;
  for (int b = 0; b < kBuckets; ++b) {
    seen += buckets_[static_cast<std::size_t>(b)];
    if (seen >= rank) {
      const double mid = b < kLinearLimitUs ? b + 0.5 : 0.5 * (bucket_low_us(b) + bucket_high_us(b));
      return std::clamp(mid, min_us(), max_us());
    }
  }
  return max_us();
}

std::uint64_t LatencyHistogram::count_above_us(double threshold_us) const noexcept {
  std::uint64_t n = 0;
  for (int b = 0; b < kBuckets; ++b) {
    if (bucket_low_us(b) >= threshold_us) n += buckets_[static_cast<std::size_t>(b)];
  }
  return n;
}

}  // namespace tgboa::core
