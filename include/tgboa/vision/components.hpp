#pragma once
// Connected components (8-connectivity) with their statistics, in one pass
// over the mask (paper section 2.2: "size, position and centroid").
//
// The labeller is run based: each row is cut into runs of object pixels, runs
// that touch a run of the previous row (8-connected: overlapping or diagonal)
// are merged with union-find, and each run carries its own area, extent and
// coordinate sums, so the statistics are finished by a pass over runs, not
// over pixels. That is why it is several times cheaper than OpenCV's
// connectedComponentsWithStats, whose stats pass revisits every pixel.
//
// Components are numbered 1..N in raster order of their first pixel. The
// statistics equal connectedComponentsWithStats' (CC_STAT_* and centroids)
// up to that numbering.
//
// Runs are found with SIMD (Highway, the best target the CPU supports, picked
// at run time): a vector of pixels is compared at once, the comparison
// becomes one bit per pixel, and run boundaries are the bits that change,
// found with bit scans, so 64 background or 64 object pixels in a row cost
// one test. The same code labels a mask (non-zero = object) or the gray frame
// itself against a Binarizer's decision (process(gray, decision)),
// which skips writing and re-reading the mask; both give the same runs,
// labels and statistics as labelling Binarizer::process()'s mask.

#include <cstdint>
#include <span>
#include <vector>

#include "tgboa/core/gray_view.hpp"
#include "tgboa/vision/otsu.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::vision {

struct Run {
  std::int32_t y = 0;
  std::int32_t x_begin = 0;  // first pixel
  std::int32_t x_end = 0;    // one past the last pixel
  std::int32_t label = 0;    // 1..N after process()
};

struct ObjectStats {
  std::int64_t area_px = 0;
  std::int32_t left_px = 0;
  std::int32_t top_px = 0;
  std::int32_t width_px = 0;
  std::int32_t height_px = 0;
  double centroid_u_px = 0.0;  // mean column
  double centroid_v_px = 0.0;  // mean row
};

// The labeller's result, valid until the next process() call.
struct ComponentSet {
  std::span<const Run> runs;                  // in raster order
  std::span<const std::int32_t> row_offsets;  // runs of row y: [row_offsets[y], row_offsets[y+1])
  std::span<const ObjectStats> objects;       // objects[i] is label i+1
  int width_px = 0;
  int height_px = 0;
};

// Not thread-safe: one instance per stage thread (the pipeline keeps one per
// frame slot, used by the label stage's thread only). Any thread may
// construct one; only the thread that calls process() may read its result.
class ComponentLabeller {
 public:
  // Buffers are sized for up to this many runs per frame unless reserve()
  // says otherwise; a frame with more (pure noise) grows them once.
  static constexpr std::size_t kDefaultRunCapacity = std::size_t{1} << 16;

  ComponentLabeller() = default;
  // Reserves the buffers (allocates): for frames up to max_width_px x
  // max_height_px, and at most run_capacity runs (the worst case, every other
  // pixel, is W * H / 2 runs; 0 means reserve for that worst case).
  ComponentLabeller(int max_width_px, int max_height_px, std::size_t run_capacity = 0) {
    reserve(max_width_px, max_height_px, run_capacity);
  }
  void reserve(int max_width_px, int max_height_px, std::size_t run_capacity = 0);

  // Labels mask (non-zero = object). Does not allocate while the frame's
  // runs fit the reserved capacity; a frame with more grows the buffers
  // (counted in growths()) and they stay grown.
  ComponentSet process(const core::GrayView& mask) noexcept;

  // Labels the gray frame as thresholded by decision (Binarizer::decide() on
  // the same frame), band by band, without a mask: the result equals
  // process() of the mask Binarizer::process() would write. kEmpty gives no
  // runs, kFull one run per row. Allocates as process(mask) does.
  ComponentSet process(const core::GrayView& gray, const BinarizeDecision& decision) noexcept;
  // The same with the decision's polarity replaced by this one (bright or dark).
  ComponentSet process(const core::GrayView& gray, const BinarizeDecision& decision, Polarity polarity) noexcept;

  // How often process() had to grow its buffers.
  [[nodiscard]] std::uint64_t growths() const noexcept { return growths_; }

  // The last result again.
  [[nodiscard]] ComponentSet result() const noexcept;

 private:
  void begin_frame(int width_px, int height_px) noexcept;
  // Appends the runs extract(image, y, sink) finds from row y_begin on
  // (a simd_rows kernel), growing the buffers whenever it stops early.
  template <class Extract>
  void collect_with(const core::GrayView& image, int y_begin, Extract&& extract) noexcept;
  // Runs of image rows y_begin.. where p > t (dark: p <= t), appended to
  // those collected so far, grown as needed.
  void collect_runs(const core::GrayView& image, std::uint8_t t, bool dark, int y_begin) noexcept;
  // Rows [y_begin, y_end) of gray as one band of a decision; gray's first
  // column is the frame's column x_begin.
  void collect_band(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows, int y_begin,
                    int y_end, int x_begin = 0) noexcept;
  // Columns [x_begin, x_end) of row y as a piece of one band (a tilted
  // horizon splits a row in two), appended to row y's runs so far.
  void collect_piece(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows, int y,
                     int x_begin, int x_end) noexcept;
  // Row y of gray by band's rule, with the pixels continuation_ covers
  // (a frame whose objects continue across its horizon), appended as row y's runs.
  void collect_continued_row(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows,
                             int y) noexcept;
  // Merges the collected runs and computes their statistics.
  ComponentSet finish() noexcept;
  std::int32_t find_root(std::int32_t i) noexcept;
  void unite(std::int32_t a, std::int32_t b) noexcept;

  std::vector<Run> runs_;
  std::vector<std::int32_t> parent_;
  std::vector<std::int32_t> row_offsets_;
  std::vector<ObjectStats> objects_;
  struct Accumulator {
    std::int64_t area = 0;
    std::int64_t sum_x = 0;
    std::int64_t sum_y = 0;
    std::int32_t left = 0, right = 0, top = 0, bottom = 0;
  };
  std::vector<Accumulator> accumulators_;
  HorizonContinuation continuation_;
  std::vector<std::uint8_t> continued_row_;  // one row's mask, for collect_continued_row()
  void grow_runs(std::size_t at_least);
  std::int32_t runs_count_ = 0;
  std::uint64_t growths_ = 0;
  int width_px_ = 0;
  int height_px_ = 0;
};

}  // namespace tgboa::vision
