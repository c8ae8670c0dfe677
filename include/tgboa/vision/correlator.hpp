#pragma once
// Region correlation (paper eq. 1): the overlap A of each region is the number
// of object pixels inside it, counting only objects that pass the minimum
// area and after dilating them by the safety margin. A region is free iff
// A <= overlap_tolerance_px (0 by default: the paper's A = 0).
//
// Works on the labeller's runs, not on pixels: without a margin each run is
// split at the cell borders it crosses; with a margin m the runs of rows
// y-m..y+m are widened by m, merged, and split the same way, which is exactly
// the pixel count of the mask dilated by a (2m+1) x (2m+1) square.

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
  void add_interval(const RegionGrid& grid, int cell_row, std::int32_t begin, std::int32_t end,
                    Occupancy& out) const noexcept;

  VisionParams params_;
  std::vector<std::uint8_t> kept_;
  std::vector<Interval> scratch_;
};

}  // namespace tgboa::vision
