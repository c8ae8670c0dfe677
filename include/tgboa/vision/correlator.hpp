#pragma once
// Region correlation (paper eq. 1): the overlap A of each region is the number
// of object pixels inside it, counting only objects that pass the minimum
// area and after dilating them by the safety margin. A region is free iff
// A <= overlap_tolerance_px (0 by default: the paper's A = 0).
//
// Works on the labeller's runs, not on pixels: without a margin each run is
// split at the cell borders it crosses. With a margin m the mask is dilated
// by a (2m+1) x (2m+1) square, clipped to the image, and counted exactly:
// each row's kept runs are widened by m and merged (the horizontal dilation,
// one pass, runs are sorted by x), and row y's coverage is the union of those
// lists over rows y-m..y+m (the vertical dilation). That union is the van
// Herk / Gil-Werman sliding-window trick on interval lists: rows are cut into
// blocks of 2m+1, each window is the union of a suffix of one block (unions
// computed backwards once per block) and a prefix of the next (grown as the
// window slides), so a row costs three merges of short lists, whatever m.
// A merged list holds at most (W + 1) / (m + 2) intervals (each is at least
// m + 1 px long, or the whole row), so the cost is O(runs + H x W / m) and
// the buffers O(W + m), and the counts equal a pixel-wise dilation's.

#include <array>
#include <cstdint>
#include <vector>

#include "tgboa/vision/components.hpp"
#include "tgboa/vision/region_grid.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::vision {

// Per-frame region result; fixed size so it can travel between stages by value.
struct Occupancy {
  int region_count = 0;
  int free_count = 0;
  int kept_objects = 0;  // objects at or above the minimum area
  std::array<std::int64_t, kMaxRegions> overlap_px{};
  std::array<bool, kMaxRegions> free{};

  [[nodiscard]] bool is_free(int index) const noexcept { return free[static_cast<std::size_t>(index)]; }
};

// Not thread-safe: one instance per stage thread.
class RegionCorrelator {
 public:
  explicit RegionCorrelator(const VisionParams& params) : params_(params) {}
  // Reserves the buffers for frames up to this size (allocates).
  void reserve(int max_width_px, int max_height_px);

  // Fills out for one frame. grid must match the frame's size. No allocation
  // once reserve() covered the frame size.
  void process(const ComponentSet& components, const RegionGrid& grid, Occupancy& out) noexcept;

  // Whether object i (label i+1) of the last frame passed the area filter.
  [[nodiscard]] bool kept(int object_index) const noexcept { return kept_[static_cast<std::size_t>(object_index)] != 0; }

 private:
  struct Interval {
    std::int32_t begin, end;
  };
  struct Span {  // [begin, end) of suffix_unions_
    std::uint32_t begin = 0, end = 0;
  };
  void add_interval(const RegionGrid& grid, int cell_row, std::int32_t begin, std::int32_t end,
                    Occupancy& out) const noexcept;
  // Sizes the margin buffers for rows up to this wide (allocates only if
  // they are smaller).
  void reserve_margin_buffers(int width_px);
  // Kept runs of image row y widened by the margin and merged, into row
  // slot `slot` of row_lists_; empty for rows outside the image.
  void dilate_row(const ComponentSet& components, int y, std::size_t slot) noexcept;
  void process_with_margin(const ComponentSet& components, const RegionGrid& grid, Occupancy& out) noexcept;

  VisionParams params_;
  std::vector<std::uint8_t> kept_;
  // Margin buffers (see the file comment), sized by reserve_margin_buffers:
  // each merged list holds at most list_capacity_ intervals. row_lists_ has
  // one slot of that size per row of a block of 2m+1 rows (the dilated runs),
  // suffix_unions_ the block's suffix unions (flat, one span per row), and
  // prefix_union_ the next block's prefix union (double-buffered).
  std::size_t list_capacity_ = 0;
  std::vector<Interval> row_lists_;
  std::vector<std::uint32_t> row_sizes_;
  std::vector<Interval> suffix_unions_;
  std::vector<Span> suffix_spans_;
  std::vector<Interval> prefix_union_;
  std::vector<Interval> prefix_next_;
};

}  // namespace tgboa::vision
