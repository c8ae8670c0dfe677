#include "tgboa/vision/correlator.hpp"

#include <algorithm>

namespace tgboa::vision {

namespace {

// Most intervals a merged list of dilated runs can hold in a row this wide:
// each is at least m + 1 px long (or the whole row) and they are separated by
// at least one pixel.
std::size_t max_union_size(int width_px, int margin_px) {
  if (width_px <= margin_px + 1) return 1;
  return static_cast<std::size_t>(width_px + 1) / static_cast<std::size_t>(margin_px + 2);
}

// Calls sink(begin, end) for the maximal intervals of the union of two lists
// that are sorted and disjoint, in increasing order.
template <class Interval, class Sink>
void for_each_union(const Interval* a, std::size_t na, const Interval* b, std::size_t nb, Sink&& sink) noexcept {
  std::size_t i = 0, j = 0;
  if (na + nb == 0) return;
  Interval cur = (nb == 0 || (na > 0 && a[0].begin <= b[0].begin)) ? a[i++] : b[j++];
  while (i < na || j < nb) {
    const Interval next = (j == nb || (i < na && a[i].begin <= b[j].begin)) ? a[i++] : b[j++];
    if (next.begin <= cur.end) {
      cur.end = std::max(cur.end, next.end);
    } else {
      sink(cur.begin, cur.end);
      cur = next;
    }
  }
  sink(cur.begin, cur.end);
}

}  // namespace

void RegionCorrelator::reserve(int max_width_px, int max_height_px) {
  const std::size_t max_objects =
      static_cast<std::size_t>((max_width_px + 1) / 2) * static_cast<std::size_t>(std::max(max_height_px, 1));
  kept_.reserve(max_objects);
  if (params_.safety_margin_px > 0) reserve_margin_buffers(max_width_px);
}

void RegionCorrelator::reserve_margin_buffers(int width_px) {
  const int m = params_.safety_margin_px;
  const std::size_t window = 2 * static_cast<std::size_t>(m) + 1;
  const std::size_t list = std::max(list_capacity_, max_union_size(width_px, m));
  if (list == list_capacity_ && row_sizes_.size() == window) return;
  list_capacity_ = list;
  row_lists_.resize(window * list);
  row_sizes_.resize(window);
  suffix_unions_.resize(window * list);
  suffix_spans_.resize(window);
  prefix_union_.resize(list);
  prefix_next_.resize(list);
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

  if (params_.safety_margin_px == 0) {
    for (const Run& run : components.runs) {
      if (kept_[static_cast<std::size_t>(run.label - 1)] == 0) continue;
      add_interval(grid, grid.row_of_y(run.y), run.x_begin, run.x_end, out);
    }
  } else if (kept_count > 0) {
    process_with_margin(components, grid, out);
  }

  int free_count = 0;
  for (int i = 0; i < regions; ++i) {
    const bool is_free = out.overlap_px[static_cast<std::size_t>(i)] <= params_.overlap_tolerance_px;
    out.free[static_cast<std::size_t>(i)] = is_free;
    free_count += is_free ? 1 : 0;
  }
  out.free_count = free_count;
}

void RegionCorrelator::dilate_row(const ComponentSet& components, int y, std::size_t slot) noexcept {
  std::uint32_t& size = row_sizes_[slot];
  size = 0;
  if (y < 0 || y >= components.height_px) return;
  Interval* const list = row_lists_.data() + slot * list_capacity_;
  const int m = params_.safety_margin_px;
  const std::int32_t w = components.width_px;
  const std::int32_t first = components.row_offsets[static_cast<std::size_t>(y)];
  const std::int32_t last = components.row_offsets[static_cast<std::size_t>(y) + 1];
  // Runs of a row are sorted by x and disjoint, so the widened ones are
  // sorted by begin (and by end): one merging pass.
  std::uint32_t n = 0;
  for (std::int32_t i = first; i < last; ++i) {
    const Run& run = components.runs[static_cast<std::size_t>(i)];
    if (kept_[static_cast<std::size_t>(run.label - 1)] == 0) continue;
    const Interval widened{std::max<std::int32_t>(0, run.x_begin - m), std::min<std::int32_t>(w, run.x_end + m)};
    if (n > 0 && widened.begin <= list[n - 1].end) {
      list[n - 1].end = std::max(list[n - 1].end, widened.end);
    } else {
      list[n++] = widened;
    }
  }
  size = n;
}

void RegionCorrelator::process_with_margin(const ComponentSet& components, const RegionGrid& grid,
                                           Occupancy& out) noexcept {
  reserve_margin_buffers(components.width_px);  // no-op once reserve() covered the width
  const int m = params_.safety_margin_px;
  const int h = components.height_px;
  const int block = 2 * m + 1;
  const auto list_of = [this](std::size_t slot) { return row_lists_.data() + slot * list_capacity_; };
  // Virtual row t stands for image row t - m, so row y's window is
  // t in [y, y + 2m]. Blocks of 2m+1 start at y = 0, 2m+1, ...: the window of
  // y in the block [b, b + 2m] is the block's suffix from y (S(y), unions
  // built backwards here) with the next block's prefix up to y + 2m (P,
  // grown one row per y). Row slot k holds virtual row b + k; the prefix
  // pass refills slots 0..2m-1 with the next block's rows, so every row's
  // runs are dilated once.
  for (int b = 0; b < h; b += block) {
    for (int k = b == 0 ? 0 : block - 1; k < block; ++k) dilate_row(components, b + k - m, static_cast<std::size_t>(k));
    Interval* const suffix = suffix_unions_.data();
    std::uint32_t used = 0;
    Span next{};
    for (int k = block - 1; k >= 0; --k) {
      const auto slot = static_cast<std::size_t>(k);
      Span& span = suffix_spans_[slot];
      if (row_sizes_[slot] == 0) {
        span = next;
        continue;
      }
      // S(k) = row k u S(k + 1), appended after S(k + 1).
      span.begin = used;
      for_each_union(list_of(slot), row_sizes_[slot], suffix + next.begin, next.end - next.begin,
                     [&](std::int32_t lo, std::int32_t hi) { suffix[used++] = Interval{lo, hi}; });
      span.end = used;
      next = span;
    }
    std::size_t prefix_size = 0;
    const int block_end = std::min(b + block, h);
    for (int y = b; y < block_end; ++y) {
      if (y > b) {
        const auto slot = static_cast<std::size_t>(y - b - 1);
        dilate_row(components, y + m, slot);  // virtual row y + 2m: the next block's row slot
        if (row_sizes_[slot] != 0) {
          std::size_t n = 0;
          Interval* const merged = prefix_next_.data();
          for_each_union(prefix_union_.data(), prefix_size, list_of(slot), row_sizes_[slot],
                         [&](std::int32_t lo, std::int32_t hi) { merged[n++] = Interval{lo, hi}; });
          prefix_union_.swap(prefix_next_);
          prefix_size = n;
        }
      }
      const Span s = suffix_spans_[static_cast<std::size_t>(y - b)];
      if (s.begin == s.end && prefix_size == 0) continue;
      const int cell_row = grid.row_of_y(y);
      for_each_union(suffix + s.begin, s.end - s.begin, prefix_union_.data(), prefix_size,
                     [&](std::int32_t lo, std::int32_t hi) { add_interval(grid, cell_row, lo, hi, out); });
    }
  }
}

}  // namespace tgboa::vision
