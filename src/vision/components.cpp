#include "tgboa/vision/components.hpp"

#include <algorithm>

#include "simd_rows.hpp"
#include "tgboa/vision/horizon_continuation.hpp"

namespace tgboa::vision {

void ComponentLabeller::reserve(int max_width_px, int max_height_px, std::size_t run_capacity) {
  // Worst case: alternating pixels, ceil(W/2) runs per row, one object each.
  const std::size_t worst =
      static_cast<std::size_t>((max_width_px + 1) / 2) * static_cast<std::size_t>(std::max(max_height_px, 1));
  const std::size_t runs = run_capacity == 0 ? worst : std::min(worst, run_capacity);
  // Room for at least one full row of runs, which process() relies on.
  grow_runs(std::max(runs, static_cast<std::size_t>((max_width_px + 1) / 2)));
  row_offsets_.reserve(static_cast<std::size_t>(max_height_px) + 1);
  continuation_.reserve(max_width_px);
  continued_row_.reserve(static_cast<std::size_t>(std::max(max_width_px, 0)));
}

void ComponentLabeller::grow_runs(std::size_t at_least) {
  if (runs_.size() >= at_least) return;
  runs_.resize(at_least);
  parent_.resize(at_least);
  accumulators_.resize(at_least);
  objects_.reserve(at_least);
}

std::int32_t ComponentLabeller::find_root(std::int32_t i) noexcept {
  std::int32_t root = i;
  while (parent_[static_cast<std::size_t>(root)] != root) root = parent_[static_cast<std::size_t>(root)];
  // Path compression keeps later finds near O(1).
  while (parent_[static_cast<std::size_t>(i)] != root) {
    const std::int32_t next = parent_[static_cast<std::size_t>(i)];
    parent_[static_cast<std::size_t>(i)] = root;
    i = next;
  }
  return root;
}

void ComponentLabeller::unite(std::int32_t a, std::int32_t b) noexcept {
  a = find_root(a);
  b = find_root(b);
  // The smaller index becomes the root: the root is then the component's
  // first run in raster order, which yields the raster-order numbering.
  if (a < b) {
    parent_[static_cast<std::size_t>(b)] = a;
  } else if (b < a) {
    parent_[static_cast<std::size_t>(a)] = b;
  }
}

void ComponentLabeller::begin_frame(int width_px, int height_px) noexcept {
  width_px_ = width_px;
  height_px_ = height_px;
  if (row_offsets_.capacity() < static_cast<std::size_t>(height_px) + 1) ++growths_;
  row_offsets_.resize(static_cast<std::size_t>(height_px) + 1);
  runs_count_ = 0;
}

template <class Extract>
void ComponentLabeller::collect_with(const core::GrayView& image, int y_begin, Extract&& extract) noexcept {
  const auto row_max = static_cast<std::size_t>((image.width_px + 1) / 2);
  detail::RunSink sink{runs_.data(), runs_.size(), runs_count_, row_offsets_.data()};
  int y = y_begin;
  // The kernel stops before a row that might not fit; grow (rarely: noise)
  // and resume there.
  while ((y = extract(image, y, sink)) < image.height_px) {
    ++growths_;
    grow_runs(std::max(2 * runs_.size(), static_cast<std::size_t>(sink.count) + row_max));
    sink.runs = runs_.data();
    sink.capacity = runs_.size();
  }
  runs_count_ = sink.count;
}

void ComponentLabeller::collect_runs(const core::GrayView& image, std::uint8_t t, bool dark, int y_begin) noexcept {
  collect_with(image, y_begin, [t, dark](const core::GrayView& im, int y, detail::RunSink& sink) {
    return detail::extract_runs(im, t, dark, y, sink);
  });
}

ComponentSet ComponentLabeller::process(const core::GrayView& mask) noexcept {
  begin_frame(mask.width_px, mask.height_px);
  collect_runs(mask, 0, false, 0);  // non-zero is p > 0
  return finish();
}

ComponentSet ComponentLabeller::process(const core::GrayView& gray, const BinarizeDecision& decision,
                                        Polarity polarity) noexcept {
  BinarizeDecision d = decision;
  d.dark = polarity == Polarity::kDark;
  return process(gray, d);
}

namespace {
// extract_runs_outside() for ground lines that are not rows (RowBounds): each
// pixel against its own line's bounds, so one scalar compare a pixel. image
// is columns x_begin.. of the frame.
int extract_runs_along_lines(const core::GrayView& image, const RowBounds& rows, int x_begin, int y_begin,
                             detail::RunSink& sink) noexcept {
  const auto row_max = static_cast<std::size_t>((image.width_px + 1) / 2);
  const std::int32_t* offset = rows.line_of_column.data() + x_begin;
  int y = y_begin;
  for (; y < image.height_px; ++y) {
    if (static_cast<std::size_t>(sink.count) + row_max > sink.capacity) break;
    sink.row_offsets[y] = sink.count;
    const std::uint8_t* p = image.row(y);
    bool inside = false;
    std::int32_t begin = 0;
    for (std::int32_t x = 0; x < image.width_px; ++x) {
      const auto line = static_cast<std::size_t>(y + offset[x]);
      const bool object = p[x] < rows.lo[line] || p[x] > rows.hi[line];
      if (object != inside) {
        if (object) {
          begin = x;
        } else {
          sink.runs[sink.count++] = Run{y, begin, x, 0};
        }
        inside = object;
      }
    }
    if (inside) sink.runs[sink.count++] = Run{y, begin, image.width_px, 0};
  }
  return y;
}
}  // namespace

void ComponentLabeller::collect_band(const core::GrayView& gray, const BinarizeDecision::Band& band,
                                     const RowBounds* rows, int y_begin, int y_end, int x_begin) noexcept {
  switch (band.fill) {
    case BinarizeDecision::Fill::kRows:
      if (!rows->line_of_column.empty()) {
        collect_with(core::GrayView{gray.data, gray.width_px, y_end, gray.stride_bytes}, y_begin,
                     [rows, x_begin](const core::GrayView& im, int y, detail::RunSink& sink) {
                       return extract_runs_along_lines(im, *rows, x_begin, y, sink);
                     });
        break;
      }
      collect_with(core::GrayView{gray.data, gray.width_px, y_end, gray.stride_bytes}, y_begin,
                   [rows](const core::GrayView& im, int y, detail::RunSink& sink) {
                     return detail::extract_runs_outside(im, rows->lo.data(), rows->hi.data(), y, sink);
                   });
      break;
    case BinarizeDecision::Fill::kThreshold:
      collect_runs(core::GrayView{gray.data, gray.width_px, y_end, gray.stride_bytes},
                   static_cast<std::uint8_t>(std::clamp(band.threshold, 0, 255)), band.dark, y_begin);
      break;
    case BinarizeDecision::Fill::kEmpty:
      for (int y = y_begin; y < y_end; ++y) row_offsets_[static_cast<std::size_t>(y)] = runs_count_;
      break;
    case BinarizeDecision::Fill::kFull: {
      if (gray.width_px <= 0) {
        for (int y = y_begin; y < y_end; ++y) row_offsets_[static_cast<std::size_t>(y)] = runs_count_;
        break;
      }
      const auto needed = static_cast<std::size_t>(runs_count_) + static_cast<std::size_t>(y_end - y_begin);
      if (runs_.size() < needed) {
        ++growths_;
        grow_runs(needed);
      }
      for (int y = y_begin; y < y_end; ++y) {
        row_offsets_[static_cast<std::size_t>(y)] = runs_count_;
        runs_[static_cast<std::size_t>(runs_count_++)] = Run{y, 0, gray.width_px, 0};
      }
      break;
    }
  }
}

void ComponentLabeller::collect_piece(const core::GrayView& gray, const BinarizeDecision::Band& band,
                                      const RowBounds* rows, int y, int x_begin, int x_end) noexcept {
  if (x_end <= x_begin) return;
  const std::int32_t row_start = x_begin == 0 ? runs_count_ : row_offsets_[static_cast<std::size_t>(y)];
  const std::int32_t first = runs_count_;
  // The piece as a frame of y + 1 rows whose columns start at x_begin: the
  // band's kernel then reads row y only and writes its runs as row y's.
  collect_band(core::GrayView{gray.data + x_begin, x_end - x_begin, y + 1, gray.stride_bytes}, band, rows, y, y + 1,
               x_begin);
  row_offsets_[static_cast<std::size_t>(y)] = row_start;
  for (std::int32_t i = first; i < runs_count_; ++i) {
    runs_[static_cast<std::size_t>(i)].x_begin += x_begin;
    runs_[static_cast<std::size_t>(i)].x_end += x_begin;
  }
  // A run that reaches the piece's left edge continues the row's run that
  // ends there: one run, as a whole row's kernel would have made it.
  if (first > row_start && runs_count_ > first && runs_[static_cast<std::size_t>(first) - 1].x_end == x_begin &&
      runs_[static_cast<std::size_t>(first)].x_begin == x_begin) {
    runs_[static_cast<std::size_t>(first) - 1].x_end = runs_[static_cast<std::size_t>(first)].x_end;
    std::copy(runs_.begin() + first + 1, runs_.begin() + runs_count_, runs_.begin() + first);
    --runs_count_;
  }
}

ComponentSet ComponentLabeller::process(const core::GrayView& gray, const BinarizeDecision& decision) noexcept {
  begin_frame(gray.width_px, gray.height_px);
  const int height = std::max(gray.height_px, 0);
  if (decision.tilted()) {
    for (int y = 0; y < height; ++y) {
      const HorizonLine::Span sky = decision.horizon.sky_span(y, gray.width_px);
      if (sky.begin == sky.end) {
        collect_piece(gray, decision.ground, decision.rows, y, 0, gray.width_px);
      } else if (sky.begin == 0) {
        collect_piece(gray, decision.sky(), decision.rows, y, 0, sky.end);
        collect_piece(gray, decision.ground, decision.rows, y, sky.end, gray.width_px);
      } else {
        collect_piece(gray, decision.ground, decision.rows, y, 0, sky.begin);
        collect_piece(gray, decision.sky(), decision.rows, y, sky.begin, gray.width_px);
      }
    }
    return finish();
  }
  const int split = std::clamp(decision.split_row_px, 0, height);
  continue_across_horizon(gray, decision, continuation_);
  if (!continuation_.any()) {
    collect_band(gray, decision.sky(), decision.rows, 0, split);
    collect_band(gray, decision.ground, decision.rows, split, height);
    return finish();
  }
  // The rows objects continue into one by one, the others band by band.
  collect_band(gray, decision.sky(), decision.rows, 0, continuation_.first_row_px);
  for (int y = continuation_.first_row_px; y < split; ++y) {
    collect_continued_row(gray, decision.sky(), decision.rows, y);
  }
  for (int y = split; y < continuation_.end_row_px; ++y) {
    collect_continued_row(gray, decision.ground, decision.rows, y);
  }
  collect_band(gray, decision.ground, decision.rows, continuation_.end_row_px, height);
  return finish();
}

void ComponentLabeller::collect_continued_row(const core::GrayView& gray, const BinarizeDecision::Band& band,
                                              const RowBounds* rows, int y) noexcept {
  const auto width = static_cast<std::size_t>(gray.width_px);
  continued_row_.resize(width);  // reserved for the widest frame
  // The band's rule, as Binarizer::process() writes it (band_object()).
  detail::RowRule rule;
  using Kind = detail::RowRule::Kind;
  switch (band.fill) {
    case BinarizeDecision::Fill::kThreshold:
      rule.kind = band.dark ? Kind::kAtMost : Kind::kAbove;
      rule.t = static_cast<std::uint8_t>(std::clamp(band.threshold, 0, 255));
      break;
    case BinarizeDecision::Fill::kRows:
      rule.kind = Kind::kOutside;
      rule.lo = rows->lo[static_cast<std::size_t>(y)];
      rule.hi = rows->hi[static_cast<std::size_t>(y)];
      break;
    case BinarizeDecision::Fill::kFull:
      rule.kind = Kind::kAll;
      break;
    case BinarizeDecision::Fill::kEmpty:
      break;
  }
  const bool sky = y < continuation_.split_row_px;
  detail::continued_mask_row(gray.row(y), width, rule, sky ? continuation_.top.data() : continuation_.bottom.data(),
                             sky, static_cast<std::int16_t>(y), continued_row_.data());
  // A view whose every row is this one (stride 0): the kernel reads its row y.
  collect_runs(core::GrayView{continued_row_.data(), gray.width_px, y + 1, 0}, 0, false, y);
}

ComponentSet ComponentLabeller::finish() noexcept {
  const std::int32_t run_count = runs_count_;
  row_offsets_[static_cast<std::size_t>(height_px_)] = run_count;
  for (std::int32_t c = 0; c < run_count; ++c) parent_[static_cast<std::size_t>(c)] = c;
  for (int y = 1; y < height_px_; ++y) {
    const std::int32_t prev_begin = row_offsets_[static_cast<std::size_t>(y) - 1];
    const std::int32_t prev_end = row_offsets_[static_cast<std::size_t>(y)];
    const std::int32_t row_end = row_offsets_[static_cast<std::size_t>(y) + 1];
    // Merge with the previous row's runs: two monotone cursors.
    std::int32_t p = prev_begin;
    for (std::int32_t c = prev_end; c < row_end; ++c) {
      const Run& cur = runs_[static_cast<std::size_t>(c)];
      // Skip previous runs that end left of cur's diagonal reach.
      while (p < prev_end && runs_[static_cast<std::size_t>(p)].x_end < cur.x_begin) ++p;
      std::int32_t q = p;
      while (q < prev_end && runs_[static_cast<std::size_t>(q)].x_begin <= cur.x_end) {
        unite(c, q);
        ++q;
      }
      // The last touched previous run may also touch the next current run.
      if (q > p) p = q - 1;
    }
  }

  // Final numbering and statistics: one pass over runs.
  objects_.clear();
  std::int32_t label_count = 0;
  for (std::int32_t i = 0; i < run_count; ++i) {
    Run& run = runs_[static_cast<std::size_t>(i)];
    const std::int32_t root = find_root(i);
    const std::int64_t len = run.x_end - run.x_begin;
    if (root == i) {
      // A root is its component's first run (unite keeps the smaller index),
      // so it is labelled before any run that points to it.
      ++label_count;
      Accumulator& a = accumulators_[static_cast<std::size_t>(label_count - 1)];
      a = Accumulator{0, 0, 0, run.x_begin, run.x_end - 1, run.y, run.y};
      run.label = label_count;
    } else {
      run.label = runs_[static_cast<std::size_t>(root)].label;
    }
    Accumulator& a = accumulators_[static_cast<std::size_t>(run.label - 1)];
    a.area += len;
    // Sum of x over the run: arithmetic series, always an integer.
    a.sum_x += len * (run.x_begin + run.x_end - 1) / 2;
    a.sum_y += len * run.y;
    a.left = std::min(a.left, run.x_begin);
    a.right = std::max(a.right, run.x_end - 1);
    a.bottom = std::max(a.bottom, run.y);
  }
  objects_.resize(static_cast<std::size_t>(label_count));
  for (std::int32_t l = 0; l < label_count; ++l) {
    const Accumulator& a = accumulators_[static_cast<std::size_t>(l)];
    ObjectStats& o = objects_[static_cast<std::size_t>(l)];
    o.area_px = a.area;
    o.left_px = a.left;
    o.top_px = a.top;
    o.width_px = a.right - a.left + 1;
    o.height_px = a.bottom - a.top + 1;
    o.centroid_u_px = static_cast<double>(a.sum_x) / static_cast<double>(a.area);
    o.centroid_v_px = static_cast<double>(a.sum_y) / static_cast<double>(a.area);
  }
  return result();
}

ComponentSet ComponentLabeller::result() const noexcept {
  return ComponentSet{std::span<const Run>(runs_.data(), static_cast<std::size_t>(runs_count_)),
                      std::span<const std::int32_t>(row_offsets_.data(), row_offsets_.size()),
                      std::span<const ObjectStats>(objects_.data(), objects_.size()), width_px_, height_px_};
}

}  // namespace tgboa::vision
