#include "tgboa/vision/correlator.hpp"

#include <algorithm>

namespace tgboa::vision {

void RegionCorrelator::reserve(int max_width_px, int max_height_px) {
  const std::size_t max_objects =
      static_cast<std::size_t>((max_width_px + 1) / 2) * static_cast<std::size_t>(std::max(max_height_px, 1));
  kept_.reserve(max_objects);
  const std::size_t window = 2 * static_cast<std::size_t>(params_.safety_margin_px) + 1;
  scratch_.reserve(window * static_cast<std::size_t>((max_width_px + 1) / 2));
}

void RegionCorrelator::add_interval(const RegionGrid& grid, int cell_row, std::int32_t begin, std::int32_t end,
                                    Occupancy& out) const noexcept {
  int col = grid.col_of_x(begin);
  while (begin < end) {
    const std::int32_t cell_end = std::min<std::int32_t>(end, grid.col_begin_px(col + 1));
    out.overlap_px[static_cast<std::size_t>(grid.cell_region(cell_row, col))] += cell_end - begin;
    begin = cell_end;
    ++col;
  }
}

void RegionCorrelator::process(const ComponentSet& components, const RegionGrid& grid, Occupancy& out) noexcept {
  const int regions = grid.region_count();
  out.region_count = regions;
  std::fill(out.overlap_px.begin(), out.overlap_px.begin() + regions, 0);

  kept_.resize(components.objects.size());
  int kept_count = 0;
  for (std::size_t i = 0; i < components.objects.size(); ++i) {
    const bool keep = components.objects[i].area_px >= params_.min_object_area_px;
    kept_[i] = keep ? 1 : 0;
    kept_count += keep ? 1 : 0;
  }
  out.kept_objects = kept_count;

  const int m = params_.safety_margin_px;
  if (m == 0) {
    for (const Run& run : components.runs) {
      if (kept_[static_cast<std::size_t>(run.label - 1)] == 0) continue;
      add_interval(grid, grid.row_of_y(run.y), run.x_begin, run.x_end, out);
    }
  } else if (kept_count > 0) {
    const int h = components.height_px;
    const int w = components.width_px;
    for (int y = 0; y < h; ++y) {
      const int y_lo = std::max(0, y - m);
      const int y_hi = std::min(h - 1, y + m);
      const std::int32_t first = components.row_offsets[static_cast<std::size_t>(y_lo)];
      const std::int32_t last = components.row_offsets[static_cast<std::size_t>(y_hi) + 1];
      if (first == last) continue;
      scratch_.clear();
      for (std::int32_t i = first; i < last; ++i) {
        const Run& run = components.runs[static_cast<std::size_t>(i)];
        if (kept_[static_cast<std::size_t>(run.label - 1)] == 0) continue;
        scratch_.push_back(Interval{std::max(0, run.x_begin - m), std::min(w, run.x_end + m)});
      }
      if (scratch_.empty()) continue;
      std::sort(scratch_.begin(), scratch_.end(), [](const Interval& a, const Interval& b) { return a.begin < b.begin; });
      const int cell_row = grid.row_of_y(y);
      Interval cur = scratch_.front();
      for (std::size_t k = 1; k < scratch_.size(); ++k) {
        if (scratch_[k].begin <= cur.end) {
          cur.end = std::max(cur.end, scratch_[k].end);
        } else {
          add_interval(grid, cell_row, cur.begin, cur.end, out);
          cur = scratch_[k];
        }
      }
      add_interval(grid, cell_row, cur.begin, cur.end, out);
    }
  }

  int free_count = 0;
  for (int i = 0; i < regions; ++i) {
    const bool is_free = out.overlap_px[static_cast<std::size_t>(i)] <= params_.overlap_tolerance_px;
    out.free[static_cast<std::size_t>(i)] = is_free;
    free_count += is_free ? 1 : 0;
  }
  out.free_count = free_count;
}

}  // namespace tgboa::vision
