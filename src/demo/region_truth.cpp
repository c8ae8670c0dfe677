#include "tgboa/demo/region_truth.hpp"

#include <algorithm>

#include "tgboa/vision/gray_view_of.hpp"

namespace tgboa::demo {

namespace {
bool free_bit(const std::array<std::uint64_t, vision::kMaxRegions / 64>& bits, int region) noexcept {
  return ((bits[static_cast<std::size_t>(region / 64)] >> (region % 64)) & 1u) != 0;
}
}  // namespace

RegionTruth::RegionTruth(const vision::VisionParams& vision, int width_px, int height_px)
    : width_px_(width_px),
      height_px_(height_px),
      grid_(width_px, height_px, vision.grid_rows, vision.grid_cols),
      labeller_(width_px, height_px),
      correlator_(vision),
      ring_(kRingFrames, core::FullPolicy::kDropNewest) {
  correlator_.reserve(width_px, height_px);
}

void RegionTruth::add_frame(std::int64_t pts_ns, const cv::Mat& truth_mask) noexcept {
  if (truth_mask.cols != width_px_ || truth_mask.rows != height_px_ || truth_mask.type() != CV_8UC1) return;
  const vision::ComponentSet components = labeller_.process(vision::gray_view_of(truth_mask));
  correlator_.process(components, grid_, occupancy_);
  Truth t;
  t.pts_ns = pts_ns;
  t.region_count = occupancy_.region_count;
  for (int i = 0; i < t.region_count; ++i) {
    if (occupancy_.is_free(i)) t.free_bits[static_cast<std::size_t>(i / 64)] |= std::uint64_t{1} << (i % 64);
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
  for (int i = 0; i < record.region_count; ++i) {
    const bool decided_free = free_bit(record.free_bits, i);
    const bool truly_free = free_bit(pending_.free_bits, i);
    if (!decided_free && !truly_free) ++score_.true_blocked;
    if (!decided_free && truly_free) ++score_.false_blocked;
    if (decided_free && !truly_free) ++score_.missed;
    if (decided_free && truly_free) ++score_.true_free;
  }
}

RegionScore RegionTruth::score() const noexcept { return score_; }

}  // namespace tgboa::demo
