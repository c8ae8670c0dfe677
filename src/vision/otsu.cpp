#include "tgboa/vision/otsu.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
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

BinarizeDecision::Band Binarizer::decide_band(const Histogram& h, Polarity polarity, int min_contrast_levels) noexcept {
  BinarizeDecision::Band band;
  band.threshold = otsu_threshold(h);
  double above = 0.0;
  double count = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    count += static_cast<double>(h[i]);
    if (static_cast<int>(i) > band.threshold) above += static_cast<double>(h[i]);
  }
  // Minority: the smaller class is the object; a tie keeps the paper's bright.
  band.dark = polarity == Polarity::kDark || (polarity == Polarity::kMinority && 2.0 * above > count);
  if (min_contrast_levels > 0) {
    const ClassMeans m = class_means(h, band.threshold);
    if (m.above - m.below < min_contrast_levels) {
      low_contrast_ = true;
      double weighted = 0.0;
      for (std::size_t i = 0; i < h.size(); ++i) weighted += static_cast<double>(i) * static_cast<double>(h[i]);
      const double mean = count > 0.0 ? weighted / count : 0.0;
      // A uniform band has no minority: it is never taken for one obstacle.
      const bool filled = uniform_object_level_ <= 255 && polarity != Polarity::kMinority &&
                          (polarity == Polarity::kBright ? mean >= uniform_object_level_
                                                         : mean <= 255.0 - uniform_object_level_);
      band.fill = filled ? BinarizeDecision::Fill::kFull : BinarizeDecision::Fill::kEmpty;
    }
  }
  return band;
}

namespace {
// The lowest level with at least half the pixels at or below it; 0 for none.
int median_level(const Histogram& h) noexcept {
  std::uint64_t total = 0;
  for (const auto c : h) total += c;
  const std::uint64_t half = (total + 1) / 2;
  std::uint64_t seen = 0;
  for (int i = 0; i < 256; ++i) {
    seen += h[static_cast<std::size_t>(i)];
    if (seen >= half && total > 0) return i;
  }
  return 0;
}
}  // namespace

int Binarizer::split_row_px(int height_px) const noexcept {
  if (horizon_ == Horizon::kNone) return BinarizeDecision::kNoSplit;
  const double cy = std::isnan(horizon_cy_px_) ? height_px / 2.0 : horizon_cy_px_;
  // Row v shows the sky when its centre v + 0.5 lies above cy.
  const double row = std::ceil(cy - 0.5);
  return static_cast<int>(std::clamp(row, 0.0, static_cast<double>(std::max(height_px, 0))));
}

void Binarizer::row_median_bounds(const core::GrayView& band, int y_begin, RowBounds& rows,
                                  Histogram& band_histogram) const noexcept {
  const bool below = ground_polarity_ != Polarity::kBright;  // darker than the row is an object
  const bool above = ground_polarity_ != Polarity::kDark;    // brighter than the row is an object
  // A row's counts in four interleaved tables, as in the frame's histogram: a
  // ground row repeats its levels, and with one table the increments of equal
  // neighbours would serialise on store-to-load forwarding. 16-bit counts
  // keep the four tables at 2 KiB; a table counts at most kChunkPx / 4 + 3
  // pixels before it is drained into h, and the drain clears it (vector
  // stores in the loop that reads it: cheaper than a separate fill a row).
  constexpr int kChunkPx = 4 * 65532;
  alignas(64) std::array<std::array<std::uint16_t, 256>, 4> sub{};
  std::array<std::uint32_t, 256> h{};
  band_histogram.fill(0);
  for (int y = 0; y < band.height_px; ++y) {
    const std::uint8_t* p = band.row(y);
    for (int x0 = 0; x0 < band.width_px; x0 += kChunkPx) {
      const int x1 = std::min(band.width_px, x0 + kChunkPx);
      int x = x0;
      for (; x + 4 <= x1; x += 4) {
        std::uint32_t w;
        std::memcpy(&w, p + x, 4);
        ++sub[0][w & 0xFF];
        ++sub[1][(w >> 8) & 0xFF];
        ++sub[2][(w >> 16) & 0xFF];
        ++sub[3][w >> 24];
      }
      for (; x < x1; ++x) ++sub[0][p[x]];
      // h is this row's: set by the first chunk, added to by the others.
      const std::uint32_t keep = x0 == 0 ? 0U : ~0U;
      for (std::size_t i = 0; i < h.size(); ++i) {
        std::uint32_t c = h[i] & keep;
        for (auto& t : sub) {
          c += t[i];
          t[i] = 0;
        }
        h[i] = c;
      }
    }
    for (std::size_t i = 0; i < h.size(); ++i) band_histogram[i] += h[i];
    // The median: the lowest level with at least half the row at or below it.
    const std::uint32_t half = (static_cast<std::uint32_t>(band.width_px) + 1) / 2;
    int median = 0;
    for (std::uint32_t seen = h[0]; seen < half; seen += h[static_cast<std::size_t>(++median)]) {
    }
    // The median absolute deviation: the smallest d with at least half the
    // row within [median - d, median + d].
    int mad = 0;
    for (std::uint32_t within = h[static_cast<std::size_t>(median)]; within < half;) {
      ++mad;
      if (median - mad >= 0) within += h[static_cast<std::size_t>(median - mad)];
      if (median + mad <= 255) within += h[static_cast<std::size_t>(median + mad)];
    }
    const int d = std::max(row_median_floor_levels_,
                           static_cast<int>(std::lround(row_median_k_ * 1.4826 * static_cast<double>(mad))));
    const auto row = static_cast<std::size_t>(y_begin + y);
    rows.lo[row] = static_cast<std::uint8_t>(below ? std::max(median - d, 0) : 0);
    rows.hi[row] = static_cast<std::uint8_t>(above ? std::min(median + d, 255) : 255);
  }
}

BinarizeDecision Binarizer::decide(const core::GrayView& gray) noexcept { return decide(gray, own_rows_); }

BinarizeDecision Binarizer::decide(const core::GrayView& gray, RowBounds& rows) noexcept {
  low_contrast_ = false;
  BinarizeDecision d;
  // The decision's first band: the whole frame, or the sky band.
  const auto first_band = [&d](const BinarizeDecision::Band& b) {
    d.threshold = b.threshold;
    d.fill = b.fill;
    d.dark = b.dark;
  };
  const int split = split_row_px(gray.height_px);
  if (split == BinarizeDecision::kNoSplit) {
    compute_histogram(gray, histogram_);
    first_band(decide_band(histogram_, polarity_, min_contrast_levels_));
    return d;
  }
  // Each band's histogram on its own rows; an empty band decides "no
  // objects" and is never looked at (its rows do not exist).
  const core::GrayView sky{gray.data, gray.width_px, split, gray.stride_bytes};
  const core::GrayView ground{gray.row(split), gray.width_px, gray.height_px - split, gray.stride_bytes};
  compute_histogram(sky, histogram_);
  // The row medians read the ground band anyway, and their histograms add up
  // to the band's, which the sky test needs: when the last frame was split,
  // they are made first and give the band's histogram.
  const bool row_median = ground_threshold_ == GroundThreshold::kRowMedian && ground.height_px > 0;
  const auto row_bounds = [&] {
    const auto height = static_cast<std::size_t>(gray.height_px);
    if (rows.lo.size() < height) {
      rows.lo.resize(height);
      rows.hi.resize(height);
    }
    row_median_bounds(ground, split, rows, ground_histogram_);
  };
  const bool rows_first = row_median && expect_split_;
  if (rows_first) {
    row_bounds();
  } else {
    compute_histogram(ground, ground_histogram_);
  }
  bool sky_seen = sky.height_px > 0 && ground.height_px > 0;
  if (sky_contrast_levels_ > 0 && sky_seen) {
    const double contrast = median_level(histogram_) - median_level(ground_histogram_);
    sky_contrast_average_ = std::isnan(sky_contrast_average_)
                                ? contrast
                                : sky_contrast_average_ + (contrast - sky_contrast_average_) / sky_contrast_frames_;
    sky_seen = sky_contrast_average_ >= sky_contrast_levels_;
  }
  expect_split_ = sky_contrast_levels_ <= 0 || sky_seen;
  if (sky_contrast_levels_ > 0 && !sky_seen) {
    // No daylight sky above a darker ground (a flat scene, or a view the
    // obstacles fill): the sky's polarity would be wrong, so one image.
    for (std::size_t i = 0; i < histogram_.size(); ++i) histogram_[i] += ground_histogram_[i];
    first_band(decide_band(histogram_, polarity_, min_contrast_levels_));
    return d;
  }
  first_band(decide_band(histogram_, sky_polarity_, sky_min_contrast_levels_));
  d.split_row_px = split;
  d.ground = decide_band(ground_histogram_, ground_polarity_, min_contrast_levels_);
  if (row_median) {
    if (!rows_first) row_bounds();  // the same band histogram again, with the rows
    d.ground.fill = BinarizeDecision::Fill::kRows;
    d.ground.dark = false;
    d.rows = &rows;
  }
  for (std::size_t i = 0; i < histogram_.size(); ++i) histogram_[i] += ground_histogram_[i];
  return d;
}

namespace {
// band: rows y_begin.. of the frame.
void write_band(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows, int y_begin,
                std::uint8_t* dst, std::size_t dst_stride) noexcept {
  if (gray.height_px <= 0) return;
  if (band.fill == BinarizeDecision::Fill::kRows) {
    for (int y = 0; y < gray.height_px; ++y) {
      const std::uint8_t lo = rows->lo[static_cast<std::size_t>(y_begin + y)];
      const std::uint8_t hi = rows->hi[static_cast<std::size_t>(y_begin + y)];
      const std::uint8_t* p = gray.row(y);
      std::uint8_t* out = dst + static_cast<std::size_t>(y) * dst_stride;
      for (int x = 0; x < gray.width_px; ++x) out[x] = (p[x] < lo || p[x] > hi) ? 0xFF : 0x00;
    }
    return;
  }
  if (band.fill != BinarizeDecision::Fill::kThreshold) {
    const std::uint8_t v = band.fill == BinarizeDecision::Fill::kFull ? 0xFF : 0x00;
    for (int y = 0; y < gray.height_px; ++y) {
      std::memset(dst + static_cast<std::size_t>(y) * dst_stride, v, static_cast<std::size_t>(gray.width_px));
    }
    return;
  }
  detail::threshold_rows(gray, static_cast<std::uint8_t>(std::clamp(band.threshold, 0, 255)), band.dark, dst,
                         dst_stride);
}
}  // namespace

int Binarizer::process(const core::GrayView& gray, core::ImageBuffer& mask) noexcept {
  const BinarizeDecision d = decide(gray);
  mask.reshape(gray.width_px, gray.height_px);  // no allocation when reserved
  const auto stride = static_cast<std::size_t>(gray.width_px);
  const int split = std::min(d.split_row_px, gray.height_px);
  write_band(core::GrayView{gray.data, gray.width_px, split, gray.stride_bytes}, d.sky(), d.rows, 0, mask.data(),
             stride);
  if (split < gray.height_px) {
    write_band(core::GrayView{gray.row(split), gray.width_px, gray.height_px - split, gray.stride_bytes}, d.ground,
               d.rows, split, mask.data() + static_cast<std::size_t>(split) * stride, stride);
  }
  return d.threshold;
}

}  // namespace tgboa::vision
