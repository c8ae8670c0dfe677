#include "tgboa/vision/otsu.hpp"

#include <algorithm>
#include <cfloat>
#include <cstring>

#include "simd_rows.hpp"

namespace tgboa::vision {

void compute_histogram(const core::GrayView& gray, Histogram& out) noexcept { detail::histogram(gray, out); }

int otsu_threshold(const Histogram& histogram) noexcept {
  // The arithmetic below follows OpenCV's getThreshVal_Otsu_8u operation for
  // operation (same order, same FLT_EPSILON guards, strict '>'), which is what
  // makes the result identical rather than merely close.
  std::uint64_t total = 0;
  for (const auto h : histogram) total += h;
  if (total == 0) return 0;
  const double scale = 1.0 / static_cast<double>(total);
  double mu = 0.0;
  for (int i = 0; i < 256; ++i) mu += i * static_cast<double>(histogram[static_cast<std::size_t>(i)]);
  mu *= scale;
  double mu1 = 0.0;
  double q1 = 0.0;
  double max_sigma = 0.0;
  int max_val = 0;
  constexpr double kEps = static_cast<double>(FLT_EPSILON);
  for (int i = 0; i < 256; ++i) {
    const double p_i = histogram[static_cast<std::size_t>(i)] * scale;
    mu1 *= q1;
    q1 += p_i;
    const double q2 = 1.0 - q1;
    if (std::min(q1, q2) < kEps || std::max(q1, q2) > 1.0 - kEps) continue;
    mu1 = (mu1 + i * p_i) / q1;
    const double mu2 = (mu - q1 * mu1) / q2;
    const double sigma = q1 * q2 * (mu1 - mu2) * (mu1 - mu2);
    if (sigma > max_sigma) {
      max_sigma = sigma;
      max_val = i;
    }
  }
  return max_val;
}

ClassMeans class_means(const Histogram& histogram, int threshold) noexcept {
  double n_lo = 0, s_lo = 0, n_hi = 0, s_hi = 0;
  for (int i = 0; i < 256; ++i) {
    const auto h = static_cast<double>(histogram[static_cast<std::size_t>(i)]);
    if (i <= threshold) {
      n_lo += h;
      s_lo += h * i;
    } else {
      n_hi += h;
      s_hi += h * i;
    }
  }
  ClassMeans m;
  m.below = n_lo > 0 ? s_lo / n_lo : (n_hi > 0 ? s_hi / n_hi : 0.0);
  m.above = n_hi > 0 ? s_hi / n_hi : m.below;
  return m;
}

int otsu_threshold(const core::GrayView& gray) noexcept {
  Histogram h{};
  compute_histogram(gray, h);
  return otsu_threshold(h);
}

BinarizeDecision Binarizer::decide(const core::GrayView& gray) noexcept {
  compute_histogram(gray, histogram_);
  const int threshold = otsu_threshold(histogram_);
  low_contrast_ = false;
  if (min_contrast_levels_ > 0) {
    const ClassMeans m = class_means(histogram_, threshold);
    if (m.above - m.below < min_contrast_levels_) {
      low_contrast_ = true;
      double weighted = 0.0;
      double count = 0.0;
      for (std::size_t i = 0; i < histogram_.size(); ++i) {
        weighted += static_cast<double>(i) * static_cast<double>(histogram_[i]);
        count += static_cast<double>(histogram_[i]);
      }
      const double mean = count > 0.0 ? weighted / count : 0.0;
      const bool filled = uniform_object_level_ <= 255 &&
                          (polarity_ == Polarity::kBright ? mean >= uniform_object_level_
                                                          : mean <= 255.0 - uniform_object_level_);
      return BinarizeDecision{threshold, filled ? BinarizeDecision::Fill::kFull : BinarizeDecision::Fill::kEmpty};
    }
  }
  return BinarizeDecision{threshold, BinarizeDecision::Fill::kThreshold};
}

int Binarizer::process(const core::GrayView& gray, core::ImageBuffer& mask) noexcept {
  const BinarizeDecision d = decide(gray);
  mask.reshape(gray.width_px, gray.height_px);  // no allocation when reserved
  if (d.fill != BinarizeDecision::Fill::kThreshold) {
    std::memset(mask.data(), d.fill == BinarizeDecision::Fill::kFull ? 0xFF : 0x00, gray.pixel_count());
  } else {
    detail::threshold_rows(gray, static_cast<std::uint8_t>(d.threshold), polarity_ == Polarity::kDark, mask.data(),
                           static_cast<std::size_t>(gray.width_px));
  }
  return d.threshold;
}

}  // namespace tgboa::vision
