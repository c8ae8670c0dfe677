#pragma once
// The per-pixel kernels of tgboa_vision, compiled once per Highway target
// (simd_rows.cpp, foreach_target.h) and chosen at run time for the CPU
// (HWY_DYNAMIC_DISPATCH). Private to src/vision: the public entry points are
// Binarizer and ComponentLabeller. Every target gives bit-identical results;
// tests/vision/fused_label_test.cpp runs each one compiled in on the machine.
//
// Thread safety: pure functions over the caller's buffers; any thread.

#include <cstddef>
#include <cstdint>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/otsu.hpp"

namespace tgboa::vision::detail {

// Where extract_runs() appends: runs[count..capacity), and the first run of
// each row into row_offsets[y].
struct RunSink {
  Run* runs = nullptr;
  std::size_t capacity = 0;
  std::int32_t count = 0;
  std::int32_t* row_offsets = nullptr;
};

// Appends the runs of object pixels of rows y_begin.. of image, object being
// p > t (dark: p <= t), in raster order, and returns the row it stopped at:
// image.height_px, or earlier when fewer than ceil(W / 2) slots (one row's
// worst case) are left, so that the caller grows the buffer and resumes.
[[nodiscard]] int extract_runs(const core::GrayView& image, std::uint8_t t, bool dark, int y_begin,
                               RunSink& sink) noexcept;

// As extract_runs, object being p < lo[y] or p > hi[y] in row y (lo and hi
// indexed by the image's row).
[[nodiscard]] int extract_runs_outside(const core::GrayView& image, const std::uint8_t* lo, const std::uint8_t* hi,
                                       int y_begin, RunSink& sink) noexcept;

// dst row y = 0xFF where gray > t (dark: <= t), else 0.
void threshold_rows(const core::GrayView& gray, std::uint8_t t, bool dark, std::uint8_t* dst,
                    std::size_t dst_stride) noexcept;

void histogram(const core::GrayView& gray, Histogram& out) noexcept;

// Of p[0..n), n > 0: the median, the lowest level with at least (n + 1) / 2
// of the pixels at or below it, and the median absolute deviation, the
// smallest d with at least as many within [median - d, median + d]. Found
// bit by bit, each bit one vector count of the pixels above a level, instead
// of a histogram: sixteen passes over a row in L1 cost less than one scalar
// increment a pixel, the clearing of 256 bins and the walks up them.
struct MedianMad {
  int median_level = 0;
  int mad_levels = 0;
};
[[nodiscard]] MedianMad median_and_mad(const std::uint8_t* p, std::size_t n) noexcept;
// The same for four rows of n pixels each (rows[0..3]) into out[0..3]: the
// four searches share their passes, which hides each count's latency.
void median_and_mad4(const std::uint8_t* const* rows, std::size_t n, MedianMad* out) noexcept;

// One step of a continuation walk (horizon_continuation.cpp) over a row of
// n pixels: each column x whose reach[x] == match continues into this row
// when |rows_used p[x] - sums[x]| <= rows_used levels, and its reach becomes
// next. Returns whether any column did.
[[nodiscard]] bool continue_row(const std::uint8_t* p, std::size_t n, const std::int16_t* sums, int rows_used,
                                int levels, std::int16_t match, std::int16_t next, std::int16_t* reach) noexcept;

// One row's object rule, as a band of a decision gives it.
struct RowRule {
  enum class Kind { kAbove, kAtMost, kOutside, kNone, kAll } kind = Kind::kNone;
  std::uint8_t t = 0;   // kAbove: p > t; kAtMost: p <= t
  std::uint8_t lo = 0;  // kOutside: p < lo or p > hi
  std::uint8_t hi = 255;

  // The rule for one pixel (the kernels' scalar tails).
  [[nodiscard]] bool object(std::uint8_t p) const noexcept {
    switch (kind) {
      case Kind::kAbove: return p > t;
      case Kind::kAtMost: return p <= t;
      case Kind::kOutside: return p < lo || p > hi;
      case Kind::kAll: return true;
      case Kind::kNone: break;
    }
    return false;
  }
};

// out[x] = 0xFF where p[x] is an object by rule or column x continues into
// this row y (tops: ends[x] <= y, the sky rows a column continues up into;
// otherwise y < ends[x], the ground rows it continues down into), else 0.
void continued_mask_row(const std::uint8_t* p, std::size_t n, const RowRule& rule, const std::int16_t* ends,
                        bool tops, std::int16_t y, std::uint8_t* out) noexcept;

// The lowest level with at least `need` (clamped to [1, n]) of gray's n
// pixels at or below it: (n + 1) / 2 is the median as above; 0 when gray
// has no pixels.
[[nodiscard]] int rank_level(const core::GrayView& gray, std::size_t need) noexcept;

// dst row y = the 3x3 box mean of src around each pixel, rounded to nearest,
// edges replicated (cv::blur with BORDER_REPLICATE). dst must not overlap src.
void box3_rows(const core::GrayView& src, std::uint8_t* dst, std::size_t dst_stride) noexcept;

}  // namespace tgboa::vision::detail
