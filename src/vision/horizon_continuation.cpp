#include "tgboa/vision/horizon_continuation.hpp"

#include <algorithm>

#include "simd_rows.hpp"

namespace tgboa::vision {

void HorizonContinuation::reserve(int max_width_px) {
  const auto w = static_cast<std::size_t>(std::max(max_width_px, 0));
  top.reserve(w);
  bottom.reserve(w);
  sums.reserve(w);
}

namespace {
// One direction: seeds are the columns whose pixels in the reference rows
// [ref_begin, ref_begin + rows_used) are all objects by `band`, in runs of
// at least min_width; each is compared with its sum over those rows and
// walked row by row from first_row by step (+1 down, -1 up) with
// detail::continue_row(). reach[x] ends as the row beyond the column's last
// continued one, away from the horizon (split for a column that does not
// continue); returns the last row any column continued into (first_row -
// step: none).
int walk(const core::GrayView& gray, const BinarizeDecision::Band& band, const RowBounds* rows, int ref_begin,
         int rows_used, int first_row, int step, int levels, int min_width, int split, std::vector<std::int16_t>& sums,
         std::vector<std::int16_t>& reach) {
  const auto width = static_cast<std::size_t>(gray.width_px);
  constexpr std::int16_t kNone = -1;  // matches no row: a column that never continues
  // A column that continues into row y had reach first_row before it
  // (down: the row it tests next; up: the one below it).
  const auto start = static_cast<std::int16_t>(step > 0 ? first_row : first_row + 1);
  for (std::size_t x = 0; x < width; ++x) {
    int sum = 0;
    bool seeded = true;
    for (int y = ref_begin; y < ref_begin + rows_used && seeded; ++y) {
      const std::uint8_t p = gray.row(y)[x];
      seeded = band_object(band, rows, y, p);
      sum += p;
    }
    if (!seeded) {
      reach[x] = kNone;
      continue;
    }
    sums[x] = static_cast<std::int16_t>(sum);
    reach[x] = start;
  }
  // A run of seeds narrower than min_width is not continued: image edges
  // and ground texture leave such slivers at the horizon, and continued far
  // they would become strips the margin blocks regions with.
  for (std::size_t x = 0; x < width;) {
    if (reach[x] == kNone) {
      ++x;
      continue;
    }
    std::size_t end = x;
    while (end < width && reach[end] != kNone) ++end;
    if (end - x < static_cast<std::size_t>(min_width)) {
      std::fill(reach.begin() + static_cast<std::ptrdiff_t>(x), reach.begin() + static_cast<std::ptrdiff_t>(end),
                kNone);
    }
    x = end;
  }
  int last = first_row - step;
  for (int y = first_row; y >= 0 && y < gray.height_px; y += step) {
    // Down: a column at reach y continues into y and reaches y + 1; up: one
    // at reach y + 1 continues into y and reaches y.
    const auto match = static_cast<std::int16_t>(step > 0 ? y : y + 1);
    const auto next = static_cast<std::int16_t>(step > 0 ? y + 1 : y);
    if (!detail::continue_row(gray.row(y), width, sums.data(), rows_used, levels, match, next, reach.data())) break;
    last = y;
  }
  for (auto& r : reach) {
    if (r == kNone) r = static_cast<std::int16_t>(split);
  }
  return last;
}
}  // namespace

void continue_across_horizon(const core::GrayView& gray, const BinarizeDecision& decision, HorizonContinuation& out) {
  const int split = decision.split_row_px;
  out.split_row_px = split;
  out.first_row_px = split;
  out.end_row_px = split;
  if (decision.continuation_levels <= 0 || decision.tilted() || split <= 0 || split >= gray.height_px ||
      gray.width_px <= 0 || gray.height_px > HorizonContinuation::kMaxHeightPx) {
    return;
  }
  const auto width = static_cast<std::size_t>(gray.width_px);
  out.top.resize(width);  // reserved for the widest frame
  out.bottom.resize(width);
  out.sums.resize(width);
  const int levels = decision.continuation_levels;
  // Down from the sky's objects at the horizon, each near its own mean over
  // the sky rows next to it; up from the ground's likewise.
  const int sky_rows = std::min(HorizonContinuation::kReferenceRows, split);
  const int min_width = decision.continuation_min_width_px;
  out.end_row_px = walk(gray, decision.sky(), decision.rows, split - sky_rows, sky_rows, split, +1, levels, min_width,
                        split, out.sums, out.bottom) +
                   1;
  const int ground_rows = std::min(HorizonContinuation::kReferenceRows, gray.height_px - split);
  out.first_row_px = walk(gray, decision.ground, decision.rows, split, ground_rows, split - 1, -1, levels,
                          min_width, split, out.sums, out.top);
}

}  // namespace tgboa::vision
