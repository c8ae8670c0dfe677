#pragma once
// How right the pipeline's blocked regions were, frame by frame, against the
// world camera's truth: the truth mask of each rendered frame goes through
// the same region rule as the pipeline (the labeller, then the correlator
// with the profile's minimum area, margin and tolerance), so the truth's
// blocked set is what a perfect segmentation of that frame would block.
// Counted per region: a region blocked in both is a true positive, blocked
// by the pipeline only a false blockage (it hides a way through), blocked by
// the truth only a miss (what crashes a drone).
//
// Threading: add_frame() on the rendering thread (the frame source), before
// the frame is handed to the pipeline; on_frame() on the plan thread (a
// pipeline::FrameObserver); score() once the run has ended. The two meet in
// a bounded SPSC ring; a truth that finds it full is dropped and counted,
// and its frame is left unscored. Frames are matched by their PTS, which the
// lock-step transport gives exactly (frame k at k frame periods).

#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/core.hpp>

#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/pipeline/frame_observer.hpp"
#include "tgboa/vision/components.hpp"
#include "tgboa/vision/correlator.hpp"
#include "tgboa/vision/region_grid.hpp"
#include "tgboa/vision/vision_params.hpp"

namespace tgboa::demo {

// Region counts summed over the scored frames.
struct RegionScore {
  std::uint64_t frames = 0;           // frames compared with their truth
  std::uint64_t unscored_frames = 0;  // decided frames whose truth was not there (dropped, or another transport)
  std::uint64_t true_blocked = 0;     // blocked by the pipeline and by the truth
  std::uint64_t false_blocked = 0;    // blocked by the pipeline, free in the truth
  std::uint64_t missed = 0;           // free by the pipeline, blocked in the truth
  std::uint64_t true_free = 0;

  // Of the regions the pipeline blocked, the share the truth blocks too; NaN
  // when it blocked none.
  [[nodiscard]] double precision() const noexcept { return ratio(true_blocked, true_blocked + false_blocked); }
  // Of the regions the truth blocks, the share the pipeline blocked; NaN when
  // the truth blocked none.
  [[nodiscard]] double recall() const noexcept { return ratio(true_blocked, true_blocked + missed); }
  void add(const RegionScore& o) noexcept {
    frames += o.frames;
    unscored_frames += o.unscored_frames;
    true_blocked += o.true_blocked;
    false_blocked += o.false_blocked;
    missed += o.missed;
    true_free += o.true_free;
  }

 private:
  static double ratio(std::uint64_t a, std::uint64_t b) noexcept {
    return b == 0 ? std::numeric_limits<double>::quiet_NaN() : static_cast<double>(a) / static_cast<double>(b);
  }
};

class RegionTruth final : public pipeline::FrameObserver {
 public:
  // Frames of width_px x height_px, regions and rule of `vision`. Allocates
  // all its buffers here.
  RegionTruth(const vision::VisionParams& vision, int width_px, int height_px);

  // Rendering thread: the truth of the frame with this PTS (255 = obstacle).
  // A mask of another size is not scored. No allocation.
  void add_frame(std::int64_t pts_ns, const cv::Mat& truth_mask) noexcept;

  // Plan thread.
  void on_frame(const pipeline::FrameRecord& record) override;

  // After the run (its threads joined).
  [[nodiscard]] RegionScore score() const noexcept;

 private:
  struct Truth {
    std::int64_t pts_ns = 0;
    int region_count = 0;
    std::array<std::uint64_t, vision::kMaxRegions / 64> free_bits{};
  };
  static constexpr std::size_t kRingFrames = 64;

  int width_px_, height_px_;
  vision::RegionGrid grid_;
  vision::ComponentLabeller labeller_;
  vision::RegionCorrelator correlator_;
  vision::Occupancy occupancy_;
  core::SpscRing<Truth> ring_;
  // Plan thread: the oldest truth not yet matched.
  Truth pending_{};
  bool has_pending_ = false;
  RegionScore score_;
};

}  // namespace tgboa::demo
