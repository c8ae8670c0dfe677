#include "tgboa/vision/otsu.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstring>

#include "simd_rows.hpp"
#include "tgboa/vision/horizon_continuation.hpp"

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
// The decision's first band: the whole frame, or the sky band.
void set_first_band(BinarizeDecision& d, const BinarizeDecision::Band& b) noexcept {
  d.threshold = b.threshold;
  d.fill = b.fill;
  d.dark = b.dark;
}

std::uint64_t total_of(const Histogram& h) noexcept {
  std::uint64_t total = 0;
  for (const auto c : h) total += c;
  return total;
}

// The lowest level with at least `need` (at least 1) of the pixels counted
// in h at or below it; 0 for none.
int rank_level(const Histogram& h, std::uint64_t need) noexcept {
  need = std::max<std::uint64_t>(need, 1);
  std::uint64_t seen = 0;
  for (int i = 0; i < 256; ++i) {
    seen += h[static_cast<std::size_t>(i)];
    if (seen >= need) return i;
  }
  return 0;
}

// The rank of a band's bright end: the lowest level of n pixels with at
// most floor(share n) of them above it is the one with n - floor(share n)
// at or below it.
std::uint64_t bright_rank(std::uint64_t n, double share) noexcept {
  return n - static_cast<std::uint64_t>(share * static_cast<double>(n));
}

// The ground's bright share for a sky's: an obstacle standing on the ground,
// no taller than a few times the camera's height above it, shows in the
// ground band a good part of what it covers of the sky band; a third keeps
// the ground's bright end inside it.
double ground_bright_share(double sky_share) noexcept { return sky_share / 3.0; }
}  // namespace

namespace {
// Counts in four interleaved tables: a band repeats its levels, and
// with one table the increments of equal neighbours would serialise on
// store-to-load forwarding.
class Counts {
 public:
  void add(const std::uint8_t* p, int n) noexcept {
    int x = 0;
    for (; x + 4 <= n; x += 4) {
      std::uint32_t w;
      std::memcpy(&w, p + x, 4);
      ++t_[0][w & 0xFF];
      ++t_[1][(w >> 8) & 0xFF];
      ++t_[2][(w >> 16) & 0xFF];
      ++t_[3][w >> 24];
    }
    for (; x < n; ++x) ++t_[0][p[x]];
  }
  // h becomes the counts.
  void sum_into(Histogram& h) const noexcept {
    for (std::size_t i = 0; i < h.size(); ++i) h[i] = t_[0][i] + t_[1][i] + t_[2][i] + t_[3][i];
  }

 private:
  alignas(64) std::array<std::array<std::uint32_t, 256>, 4> t_{};
};

// The ground columns of a row whose sky is `sky` (a prefix, a suffix, all or
// none of the row): the rest of it.
HorizonLine::Span ground_of(HorizonLine::Span sky, int width_px) noexcept {
  if (sky.begin == sky.end) return {0, width_px};
  return sky.begin == 0 ? HorizonLine::Span{sky.end, width_px} : HorizonLine::Span{0, sky.begin};
}
}  // namespace

HorizonLine::Span HorizonLine::sky_span(int y, int width_px) const noexcept {
  if (width_px <= 0) return {0, 0};
  const double row_up = up0 + up_per_y * (y + 0.5);
  if (up_per_x == 0.0) return row_up > 0.0 ? Span{0, width_px} : Span{0, 0};
  // up changes sign where x + 0.5 = -row_up / up_per_x. The estimate is
  // settled on sky() itself, so a span never disagrees with the predicate
  // by a rounding.
  const double cross = std::clamp(-row_up / up_per_x - 0.5, -1.0, static_cast<double>(width_px) + 1.0);
  if (up_per_x > 0.0) {  // the sky is to the right
    int b = std::clamp(static_cast<int>(std::ceil(cross)), 0, width_px);
    while (b > 0 && sky(b - 1, y)) --b;
    while (b < width_px && !sky(b, y)) ++b;
    return {b, width_px};
  }
  int e = std::clamp(static_cast<int>(std::floor(cross)) + 1, 0, width_px);
  while (e < width_px && sky(e, y)) ++e;
  while (e > 0 && !sky(e - 1, y)) --e;
  return {0, e};
}

namespace {
// Row v shows the sky when its centre v + 0.5 lies above horizon_v_px.
int row_below(double horizon_v_px, int height_px) noexcept {
  const double row = std::ceil(horizon_v_px - 0.5);
  return static_cast<int>(std::clamp(row, 0.0, static_cast<double>(std::max(height_px, 0))));
}
}  // namespace

int Binarizer::split_row_px(int height_px) const noexcept {
  if (horizon_ == Horizon::kNone) return BinarizeDecision::kNoSplit;
  return row_below(std::isnan(camera_.cy_px) ? height_px / 2.0 : camera_.cy_px, height_px);
}

HorizonLine Binarizer::horizon_line(int width_px, int height_px, const CameraAttitude& attitude) const noexcept {
  const double cx = std::isnan(camera_.cx_px) ? width_px / 2.0 : camera_.cx_px;
  const double cy = std::isnan(camera_.cy_px) ? height_px / 2.0 : camera_.cy_px;
  HorizonLine line;
  if (std::isnan(camera_.fx_px) || std::isnan(camera_.fy_px)) {
    line.up0 = cy;
    line.up_per_y = -1.0;
    return line;
  }
  // The pixel's ray in the body frame (FLU) is (1, -(u - cx) / fx,
  // -(v - cy) / fy), u = x + 0.5, v = y + 0.5 (plan::CameraModel); its world
  // z is the third row of Rz(yaw) Ry(pitch) Rx(roll) applied to it, which no
  // yaw changes: (-sin pitch, sin roll cos pitch, cos roll cos pitch).
  const double sr = std::sin(attitude.roll_rad);
  const double cr = std::cos(attitude.roll_rad);
  const double sp = std::sin(attitude.pitch_rad);
  const double cp = std::cos(attitude.pitch_rad);
  line.up_per_x = -sr * cp / camera_.fx_px;
  line.up_per_y = -cr * cp / camera_.fy_px;
  line.up0 = -sp - line.up_per_x * cx - line.up_per_y * cy;
  return line;
}

template <class GroundColumns>
void Binarizer::row_median_bounds(const core::GrayView& band, int y_begin, RowBounds& rows,
                                  GroundColumns&& ground) const noexcept {
  for (int y = 0; y < band.height_px;) {
    const HorizonLine::Span columns = ground(y_begin + y);
    const int width = columns.end - columns.begin;
    // Four rows whose ground is the same columns (every row below a level
    // horizon) are searched together.
    if (width > 0 && y + 4 <= band.height_px) {
      bool same = true;
      for (int k = 1; k < 4 && same; ++k) {
        const HorizonLine::Span c = ground(y_begin + y + k);
        same = c.begin == columns.begin && c.end == columns.end;
      }
      if (same) {
        const std::uint8_t* p[4];
        for (int k = 0; k < 4; ++k) p[k] = band.row(y + k) + columns.begin;
        detail::MedianMad m[4];
        detail::median_and_mad4(p, static_cast<std::size_t>(width), m);
        for (int k = 0; k < 4; ++k) {
          set_bounds(m[k].median_level, m[k].mad_levels, static_cast<std::size_t>(y_begin + y + k), rows);
        }
        y += 4;
        continue;
      }
    }
    const auto row = static_cast<std::size_t>(y_begin + y);
    if (width <= 0) {  // no ground in this row: its bounds are never read
      rows.lo[row] = 0;
      rows.hi[row] = 255;
    } else {
      const detail::MedianMad m =
          detail::median_and_mad(band.row(y) + columns.begin, static_cast<std::size_t>(width));
      set_bounds(m.median_level, m.mad_levels, row, rows);
    }
    ++y;
  }
}

void Binarizer::set_bounds(int median, int mad, std::size_t line, RowBounds& rows) const noexcept {
  const bool below = ground_polarity_ != Polarity::kBright;  // darker than the line is an object
  const bool above = ground_polarity_ != Polarity::kDark;    // brighter than the line is an object
  const int d = std::max(row_median_floor_levels_,
                         static_cast<int>(std::lround(row_median_k_ * 1.4826 * static_cast<double>(mad))));
  rows.lo[line] = static_cast<std::uint8_t>(below ? std::max(median - d, 0) : 0);
  rows.hi[line] = static_cast<std::uint8_t>(above ? std::min(median + d, 255) : 255);
}

namespace {
// Ground lines: columns' offsets (RowBounds::line_of_column) of lines
// parallel to the horizon, at most 45 degrees from the rows (a steeper
// horizon keeps 45-degree lines: still a partition of the ground, followed
// less closely). Returns the number of lines in a frame height_px tall.
int ground_lines(const HorizonLine& line, int width_px, int height_px, std::vector<std::int32_t>& line_of_column) {
  // The horizon's slope in the image, dy/dx (up is constant along it).
  const double slope =
      line.up_per_y != 0.0 ? std::clamp(-line.up_per_x / line.up_per_y, -1.0, 1.0) : (line.up_per_x > 0 ? 1.0 : -1.0);
  line_of_column.resize(static_cast<std::size_t>(width_px));
  std::int32_t lowest = 0;
  std::int32_t highest = 0;
  for (int x = 0; x < width_px; ++x) {
    const auto shift = static_cast<std::int32_t>(std::lround(slope * (x + 0.5 - width_px / 2.0)));
    line_of_column[static_cast<std::size_t>(x)] = -shift;
    lowest = std::min(lowest, -shift);
    highest = std::max(highest, -shift);
  }
  for (auto& c : line_of_column) c -= lowest;  // the first line is 0
  return height_px + (highest - lowest);
}
}  // namespace

void Binarizer::reserve(int max_width_px, int max_height_px) {
  own_rows_.reserve(max_width_px, max_height_px);
  continuation_.reserve(max_width_px);
  if (horizon_ == Horizon::kAttitude && ground_threshold_ == GroundThreshold::kRowMedian) {
    line_counts_.reserve((static_cast<std::size_t>(max_width_px) + static_cast<std::size_t>(max_height_px) + 1) * 256);
  }
}

void Binarizer::line_median_bounds(const core::GrayView& gray, const HorizonLine& line, RowBounds& rows,
                                   Histogram& band_histogram) {
  const int w = gray.width_px;
  const int lines = ground_lines(line, w, gray.height_px, rows.line_of_column);
  const auto line_count = static_cast<std::size_t>(lines);
  if (rows.lo.size() < line_count) {
    rows.lo.resize(line_count);
    rows.hi.resize(line_count);
  }
  // One 16-bit table per line (a line has at most one pixel per column; the
  // caller keeps frames wider than 65535 px off this path); zero between calls.
  if (line_counts_.size() < line_count * 256) line_counts_.resize(line_count * 256);
  const std::int32_t* offset = rows.line_of_column.data();
  for (int y = 0; y < gray.height_px; ++y) {
    const HorizonLine::Span g = ground_of(line.sky_span(y, w), w);
    const std::uint8_t* p = gray.row(y);
    // Pixel x of this row is on line y + offset[x].
    std::uint16_t* row_lines = line_counts_.data() + static_cast<std::size_t>(y) * 256;
    for (int x = g.begin; x < g.end; ++x) {
      ++row_lines[static_cast<std::size_t>(offset[x]) * 256 + p[x]];
    }
  }
  band_histogram.fill(0);
  std::array<std::uint32_t, 256> h{};
  for (std::size_t l = 0; l < line_count; ++l) {
    std::uint16_t* counts = line_counts_.data() + l * 256;
    std::uint32_t n = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      h[i] = counts[i];
      n += counts[i];
      counts[i] = 0;
    }
    if (n == 0) {  // no ground on this line: its bounds are never read
      rows.lo[l] = 0;
      rows.hi[l] = 255;
      continue;
    }
    for (std::size_t i = 0; i < h.size(); ++i) band_histogram[i] += h[i];
    // The median and the MAD as detail::median_and_mad defines them, walked
    // up this line's counts.
    const std::uint32_t half = (n + 1) / 2;
    int median = 0;
    for (std::uint32_t seen = h[0]; seen < half; seen += h[static_cast<std::size_t>(++median)]) {
    }
    int mad = 0;
    for (std::uint32_t within = h[static_cast<std::size_t>(median)]; within < half;) {
      ++mad;
      if (median - mad >= 0) within += h[static_cast<std::size_t>(median - mad)];
      if (median + mad <= 255) within += h[static_cast<std::size_t>(median + mad)];
    }
    set_bounds(median, mad, l, rows);
  }
}

BinarizeDecision Binarizer::decide(const core::GrayView& gray) noexcept { return decide(gray, own_rows_); }

BinarizeDecision Binarizer::decide(const core::GrayView& gray, RowBounds& rows) noexcept {
  return decide(gray, rows, nullptr);
}

template <class Rank>
Binarizer::BandLevels Binarizer::band_levels(std::uint64_t n, double share, Rank&& rank) const noexcept {
  BandLevels levels{.median = rank((n + 1) / 2)};
  if (sky_bright_share_ > 0.0) levels.bright = rank(bright_rank(n, share));
  return levels;
}

Binarizer::BandLevels Binarizer::ground_levels(const Histogram& ground) const noexcept {
  return band_levels(total_of(ground), ground_bright_share(sky_bright_share_),
                     [&ground](std::uint64_t need) { return rank_level(ground, need); });
}

bool Binarizer::sky_seen(bool both_bands, BandLevels ground) noexcept {
  bool seen = both_bands;
  if (sky_contrast_levels_ > 0 && seen) {
    const BandLevels sky = band_levels(total_of(histogram_), sky_bright_share_,
                                       [this](std::uint64_t need) { return rank_level(histogram_, need); });
    int contrast = sky.median - ground.median;
    if (sky_bright_share_ > 0.0) contrast = std::max(contrast, sky.bright - ground.bright);
    sky_contrast_average_ = std::isnan(sky_contrast_average_)
                                ? contrast
                                : sky_contrast_average_ + (contrast - sky_contrast_average_) / sky_contrast_frames_;
    seen = sky_contrast_average_ >= sky_contrast_levels_;
  }
  expect_split_ = sky_contrast_levels_ <= 0 || seen;
  return seen;
}

BinarizeDecision Binarizer::decide(const core::GrayView& gray, RowBounds& rows,
                                   const CameraAttitude* attitude) noexcept {
  low_contrast_ = false;
  if (horizon_ == Horizon::kAttitude && attitude != nullptr && !std::isnan(camera_.fx_px) &&
      !std::isnan(camera_.fy_px)) {
    // Not rolled and upright: the horizon is the row fy tan(pitch) above cy,
    // and the frame is split there as a level camera's is at cy (exactly
    // that row when the pitch is 0 too).
    if (attitude->roll_rad == 0.0 && std::cos(attitude->pitch_rad) > 0.0) {
      const double cy = std::isnan(camera_.cy_px) ? gray.height_px / 2.0 : camera_.cy_px;
      return decide_split(gray, rows, row_below(cy - camera_.fy_px * std::tan(attitude->pitch_rad), gray.height_px));
    }
    return decide_tilted(gray, rows, horizon_line(gray.width_px, gray.height_px, *attitude));
  }
  return decide_split(gray, rows, split_row_px(gray.height_px));
}

BinarizeDecision Binarizer::decide_split(const core::GrayView& gray, RowBounds& rows, int split) noexcept {
  if (split == BinarizeDecision::kNoSplit) {
    compute_histogram(gray, histogram_);
    BinarizeDecision d;
    set_first_band(d, decide_band(histogram_, polarity_, min_contrast_levels_));
    return d;
  }
  // Each band's histogram on its own rows; an empty band decides "no
  // objects" and is never looked at (its rows do not exist).
  const core::GrayView sky{gray.data, gray.width_px, split, gray.stride_bytes};
  const core::GrayView ground{gray.row(split), gray.width_px, gray.height_px - split, gray.stride_bytes};
  const bool both_bands = sky.height_px > 0 && ground.height_px > 0;
  compute_histogram(sky, histogram_);
  // A ground thresholded row by row needs no histogram: the sky test needs
  // only its median (and bright end), and the one-image path (the test
  // failed) counts it then. When the last frame was split, the rows and
  // those levels are made first; otherwise the histogram, for the test, and
  // the rows after it.
  const bool row_median = ground_threshold_ == GroundThreshold::kRowMedian && ground.height_px > 0;
  const auto row_bounds = [&] {
    const auto height = static_cast<std::size_t>(gray.height_px);
    if (rows.lo.size() < height) {
      rows.lo.resize(height);
      rows.hi.resize(height);
    }
    rows.line_of_column.clear();  // the lines are the rows
    row_median_bounds(ground, split, rows, [w = gray.width_px](int) { return HorizonLine::Span{0, w}; });
  };
  const bool rows_first = row_median && expect_split_;
  const bool sky_test = sky_contrast_levels_ > 0 && both_bands;
  bool ground_counted = false;
  BandLevels ground_at;
  if (rows_first) {
    row_bounds();
    if (sky_test) {
      const auto n = static_cast<std::uint64_t>(ground.width_px) * static_cast<std::uint64_t>(ground.height_px);
      ground_at = band_levels(n, ground_bright_share(sky_bright_share_),
                              [&ground](std::uint64_t need) { return detail::rank_level(ground, need); });
    }
  } else {
    compute_histogram(ground, ground_histogram_);
    ground_counted = true;
    ground_at = ground_levels(ground_histogram_);
  }
  BinarizeDecision d = decide_bands(both_bands, row_median, ground_at, rows, [&] {
    if (!ground_counted) compute_histogram(ground, ground_histogram_);
  });
  if (d.split_row_px == BinarizeDecision::kNoSplit) return d;
  d.split_row_px = split;
  d.continuation_levels = continuation_levels_;
  d.continuation_min_width_px = continuation_min_width_px_;
  if (row_median && !rows_first) row_bounds();
  return d;
}

template <class CountGround>
BinarizeDecision Binarizer::decide_bands(bool both_bands, bool row_median, BandLevels ground, RowBounds& rows,
                                         CountGround&& count_ground) noexcept {
  BinarizeDecision d;
  if (!sky_seen(both_bands, ground) && sky_contrast_levels_ > 0) {
    // No daylight sky above a darker ground (a flat scene, or a view the
    // obstacles fill): the sky's polarity would be wrong, so one image.
    count_ground();
    for (std::size_t i = 0; i < histogram_.size(); ++i) histogram_[i] += ground_histogram_[i];
    set_first_band(d, decide_band(histogram_, polarity_, min_contrast_levels_));
    return d;
  }
  set_first_band(d, decide_band(histogram_, sky_polarity_, sky_min_contrast_levels_));
  d.split_row_px = 0;  // split: the caller says where
  if (row_median) {
    // Each line is its own threshold: the band has no Otsu split, no
    // contrast floor, and its pixels are not in histogram().
    d.ground.fill = BinarizeDecision::Fill::kRows;
    d.rows = &rows;
    return d;
  }
  d.ground = decide_band(ground_histogram_, ground_polarity_, min_contrast_levels_);
  for (std::size_t i = 0; i < histogram_.size(); ++i) histogram_[i] += ground_histogram_[i];
  return d;
}

BinarizeDecision Binarizer::decide_tilted(const core::GrayView& gray, RowBounds& rows,
                                          const HorizonLine& line) noexcept {
  const int w = gray.width_px;
  Counts sky_counts;
  std::uint64_t sky_px = 0;
  std::uint64_t ground_px = 0;
  for (int y = 0; y < gray.height_px; ++y) {
    const HorizonLine::Span span = line.sky_span(y, w);
    sky_counts.add(gray.row(y) + span.begin, span.end - span.begin);
    sky_px += static_cast<std::uint64_t>(span.end - span.begin);
    ground_px += static_cast<std::uint64_t>(w - (span.end - span.begin));
  }
  sky_counts.sum_into(histogram_);
  // The ground's histogram, for the sky test: the line medians count it
  // anyway, made whatever the test says (this path has no previous frame to
  // guess from).
  const bool row_median = ground_threshold_ == GroundThreshold::kRowMedian && ground_px > 0;
  if (row_median) {
    const auto height = static_cast<std::size_t>(gray.height_px);
    if (rows.lo.size() < height) {
      rows.lo.resize(height);
      rows.hi.resize(height);
    }
  }
  if (row_median && w <= 65535) {
    line_median_bounds(gray, line, rows, ground_histogram_);
  } else {
    Counts ground_counts;
    for (int y = 0; y < gray.height_px; ++y) {
      const HorizonLine::Span g = ground_of(line.sky_span(y, w), w);
      ground_counts.add(gray.row(y) + g.begin, g.end - g.begin);
    }
    ground_counts.sum_into(ground_histogram_);
    if (row_median) {  // too wide for a line's 16-bit counts: row by row
      rows.line_of_column.clear();
      row_median_bounds(gray, 0, rows, [&line, w](int y) { return ground_of(line.sky_span(y, w), w); });
    }
  }
  BinarizeDecision d =
      decide_bands(sky_px > 0 && ground_px > 0, row_median, ground_levels(ground_histogram_), rows, [] {});
  if (d.split_row_px == BinarizeDecision::kNoSplit) return d;
  d.split_row_px = BinarizeDecision::kTilted;
  d.horizon = line;
  return d;
}

namespace {
// band: rows y_begin.. and columns x_begin.. of the frame.
void write_band(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows, int y_begin,
                int x_begin, std::uint8_t* dst, std::size_t dst_stride) noexcept {
  if (gray.height_px <= 0) return;
  if (band.fill == BinarizeDecision::Fill::kRows) {
    for (int y = 0; y < gray.height_px; ++y) {
      const std::uint8_t* p = gray.row(y);
      std::uint8_t* out = dst + static_cast<std::size_t>(y) * dst_stride;
      for (int x = 0; x < gray.width_px; ++x) {
        const auto line = static_cast<std::size_t>(rows->line(x_begin + x, y_begin + y));
        out[x] = (p[x] < rows->lo[line] || p[x] > rows->hi[line]) ? 0xFF : 0x00;
      }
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
  return process(gray, mask, nullptr);
}

int Binarizer::process(const core::GrayView& gray, core::ImageBuffer& mask, const CameraAttitude* attitude) noexcept {
  const BinarizeDecision d = decide(gray, own_rows_, attitude);
  mask.reshape(gray.width_px, gray.height_px);  // no allocation when reserved
  const auto stride = static_cast<std::size_t>(gray.width_px);
  if (d.tilted()) {
    // Row by row, each of its (at most two) pieces with its own band's rule.
    for (int y = 0; y < gray.height_px; ++y) {
      const HorizonLine::Span sky = d.horizon.sky_span(y, gray.width_px);
      const HorizonLine::Span ground = ground_of(sky, gray.width_px);
      std::uint8_t* out = mask.data() + static_cast<std::size_t>(y) * stride;
      const auto piece = [&](HorizonLine::Span span, const BinarizeDecision::Band& band) {
        if (span.end <= span.begin) return;
        write_band(core::GrayView{gray.row(y) + span.begin, span.end - span.begin, 1, gray.stride_bytes}, band, d.rows,
                   y, span.begin, out + span.begin, stride);
      };
      piece(sky, d.sky());
      piece(ground, d.ground);
    }
    return d.threshold;
  }
  const int split = std::min(d.split_row_px, gray.height_px);
  write_band(core::GrayView{gray.data, gray.width_px, split, gray.stride_bytes}, d.sky(), d.rows, 0, 0, mask.data(),
             stride);
  if (split < gray.height_px) {
    write_band(core::GrayView{gray.row(split), gray.width_px, gray.height_px - split, gray.stride_bytes}, d.ground,
               d.rows, split, 0, mask.data() + static_cast<std::size_t>(split) * stride, stride);
  }
  continue_across_horizon(gray, d, continuation_);
  for (int y = continuation_.first_row_px; y < continuation_.end_row_px; ++y) {
    std::uint8_t* out = mask.data() + static_cast<std::size_t>(y) * stride;
    for (int x = 0; x < gray.width_px; ++x) {
      if (continuation_.covers(x, y)) out[x] = 0xFF;
    }
  }
  return d.threshold;
}

}  // namespace tgboa::vision
