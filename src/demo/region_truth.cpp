#include "tgboa/demo/region_truth.hpp"

#include <algorithm>

#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::demo {

namespace {
bool free_bit(const std::array<std::uint64_t, vision::kMaxRegions / 64>& bits, int region) noexcept {
  return ((bits[static_cast<std::size_t>(region / 64)] >> (region % 64)) & 1u) != 0;
}

// Whether row[i, i + N) all equal label: a fixed-length OR reduction,
// which the compiler vectorises (at -O2 too: no epilogue to weigh).
template <int N>
bool uniform(const std::uint16_t* row, int i, std::uint16_t label) noexcept {
  std::uint16_t diff = 0;
  for (int k = 0; k < N; ++k) diff = static_cast<std::uint16_t>(diff | (row[i + k] ^ label));
  return diff == 0;
}

// One past the last pixel of row[x, end) equal to row[x]: 32 labels at a
// time, then 8, then one by one, since an obstacle's run is mostly one
// label for hundreds of pixels.
int same_label_end(const std::uint16_t* row, int x, int end) noexcept {
  const std::uint16_t label = row[x];
  int i = x + 1;
  while (i + 32 <= end && uniform<32>(row, i, label)) i += 32;
  while (i + 8 <= end && uniform<8>(row, i, label)) i += 8;
  while (i < end && row[i] == label) ++i;
  return i;
}
}  // namespace

RegionTruth::RegionTruth(const vision::VisionParams& vision, int width_px, int height_px, std::size_t obstacle_count)
    : width_px_(width_px),
      height_px_(height_px),
      grid_(width_px, height_px, vision.grid_rows, vision.grid_cols),
      labeller_(width_px, height_px),
      correlator_(vision),
      margin_px_(std::max(0, vision.safety_margin_px)),
      ring_(kRingFrames, core::FullPolicy::kDropNewest),
      slot_of_(obstacle_count, -1),
      in_view_(obstacle_count, 0),
      seen_(obstacle_count, 0) {
  correlator_.reserve(width_px, height_px);
}

void RegionTruth::occupy(const vision::ComponentSet& components, const cv::Mat& labels, Truth& t) noexcept {
  // A run of one label at row y, columns [x0, x1), dilated by the margin,
  // covers rows y-m..y+m and columns x0-m..x1-1+m (clipped): the cells of
  // that box are the ones its dilated pixels reach.
  for (const vision::Run& run : components.runs) {
    if (!correlator_.kept(run.label - 1)) continue;
    const auto* row = labels.ptr<std::uint16_t>(run.y);
    const int cell_row_first = grid_.row_of_y(std::max(0, run.y - margin_px_));
    const int cell_row_last = grid_.row_of_y(std::min(height_px_ - 1, run.y + margin_px_));
    for (int x = run.x_begin; x < run.x_end;) {
      const int end = same_label_end(row, x, run.x_end);
      const std::uint16_t label = row[x];
      const int x0 = x;
      x = end;
      if (label == 0) continue;  // the mask and the labels disagree: nothing to name
      const std::size_t obstacle = label - 1u;
      if (obstacle >= slot_of_.size()) {
        t.truncated = true;
        continue;
      }
      std::int32_t& slot = slot_of_[obstacle];
      if (slot < 0) {
        if (t.obstacle_count == kMaxObstaclesPerFrame) {
          t.truncated = true;
          continue;
        }
        slot = static_cast<std::int32_t>(t.obstacle_count++);
        t.obstacles[static_cast<std::size_t>(slot)].obstacle = static_cast<std::uint32_t>(obstacle);
        t.obstacles[static_cast<std::size_t>(slot)].regions = {};
        last_cells_[static_cast<std::size_t>(slot)] = {-1, -1, -1, -1};
      }
      RegionBits& bits = t.obstacles[static_cast<std::size_t>(slot)].regions;
      const int cell_col_first = grid_.col_of_x(std::max(0, x0 - margin_px_));
      const int cell_col_last = grid_.col_of_x(std::min(width_px_ - 1, end - 1 + margin_px_));
      // The next row of an obstacle mostly reaches the same cells: marked already.
      const std::array<int, 4> cells{cell_row_first, cell_row_last, cell_col_first, cell_col_last};
      if (cells == last_cells_[static_cast<std::size_t>(slot)]) continue;
      last_cells_[static_cast<std::size_t>(slot)] = cells;
      for (int r = cell_row_first; r <= cell_row_last; ++r) {
        for (int c = cell_col_first; c <= cell_col_last; ++c) {
          const int region = grid_.cell_region(r, c);
          bits[static_cast<std::size_t>(region / 64)] |= std::uint64_t{1} << (region % 64);
        }
      }
    }
  }
  for (std::uint32_t i = 0; i < t.obstacle_count; ++i) slot_of_[t.obstacles[i].obstacle] = -1;
}

void RegionTruth::add_frame(std::int64_t pts_ns, const cv::Mat& truth_mask, const cv::Mat& truth_labels) noexcept {
  if (truth_mask.cols != width_px_ || truth_mask.rows != height_px_ || truth_mask.type() != CV_8UC1) return;
  const vision::ComponentSet components = labeller_.process(vision::gray_view_of(truth_mask));
  correlator_.process(components, grid_, occupancy_);
  Truth& t = building_;
  t.pts_ns = pts_ns;
  t.region_count = occupancy_.region_count;
  t.free_bits = {};
  for (int i = 0; i < t.region_count; ++i) {
    if (occupancy_.is_free(i)) t.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
  }
  t.obstacle_count = 0;
  t.truncated = false;
  if (truth_labels.cols == width_px_ && truth_labels.rows == height_px_ && truth_labels.type() == CV_16UC1) {
    occupy(components, truth_labels, t);
  } else if (!slot_of_.empty()) {
    t.truncated = true;  // obstacles to track, but no labels to tell them apart
  }
  (void)ring_.push(t, [] { return false; });  // kDropNewest: never waits; a drop leaves the frame unscored
}

void RegionTruth::on_frame(const pipeline::FrameRecord& record) {
  for (;;) {
    if (!has_pending_) {
      if (!ring_.try_pop(pending_)) {
        ++score_.unscored_frames;
        return;
      }
      has_pending_ = true;
    }
    // The truth of a frame the pipeline never decided (rejected or dropped
    // on the way): it will not come, go on to the next.
    if (pending_.pts_ns < record.pts_ns) {
      has_pending_ = false;
      continue;
    }
    if (pending_.pts_ns > record.pts_ns || pending_.region_count != record.region_count) {
      ++score_.unscored_frames;
      if (pending_.pts_ns == record.pts_ns) has_pending_ = false;
      return;
    }
    break;
  }
  has_pending_ = false;
  ++score_.frames;
  RegionBits blocked_by_both{};
  for (int i = 0; i < record.region_count; ++i) {
    const bool decided_free = free_bit(record.free_bits, i);
    const bool truly_free = free_bit(pending_.free_bits, i);
    if (!decided_free && !truly_free) {
      ++score_.true_blocked;
      blocked_by_both[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
    }
    if (!decided_free && truly_free) ++score_.false_blocked;
    if (decided_free && !truly_free) ++score_.missed;
    if (decided_free && truly_free) ++score_.true_free;
  }
  if (pending_.truncated) ++truncated_frames_;
  for (std::uint32_t k = 0; k < pending_.obstacle_count; ++k) {
    const ObstacleRegions& o = pending_.obstacles[k];
    in_view_[o.obstacle] = 1;
    for (std::size_t w = 0; w < blocked_by_both.size(); ++w) {
      if ((o.regions[w] & blocked_by_both[w]) != 0) seen_[o.obstacle] = 1;
    }
  }
}

RegionScore RegionTruth::score() const noexcept { return score_; }

bool RegionTruth::in_view(std::size_t obstacle) const noexcept {
  return obstacle < in_view_.size() && in_view_[obstacle] != 0;
}

bool RegionTruth::seen(std::size_t obstacle) const noexcept {
  return obstacle < seen_.size() && seen_[obstacle] != 0;
}

ObstacleSight RegionTruth::sight(std::size_t obstacle) const noexcept {
  if (seen(obstacle)) return ObstacleSight::kBlocked;
  if (obstacle >= seen_.size() || truncated_frames_ > 0) return ObstacleSight::kUnknown;
  return in_view(obstacle) ? ObstacleSight::kNotBlocked : ObstacleSight::kNeverInView;
}

}  // namespace tgboa::demo
