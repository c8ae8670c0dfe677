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
// Which obstacles the pipeline saw: with the truth labels (which obstacle
// each truth pixel shows), every frame also knows which obstacles occupy
// each region, by the same rule: the obstacle's truth pixels in components
// that pass the minimum area, dilated by the safety margin, reach into the
// region. An obstacle is in view once it occupies a region of a scored
// frame, and seen once, in a scored frame, the pipeline blocked a region it
// occupies that the truth blocks too (with the default tolerance of 0 px an
// occupied region always is).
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
#include <vector>

#include "tgboa/core/spsc_ring.hpp"
#include "tgboa/demo/flight_judge.hpp"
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
  // At most this many obstacles are told apart in one frame; a frame showing
  // more tracks the first (in raster order of their pixels) and counts as
  // truncated.
  static constexpr std::size_t kMaxObstaclesPerFrame = 128;

  // Frames of width_px x height_px, regions and rule of `vision`; obstacles
  // 0 .. obstacle_count - 1 are tracked for seen(). Allocates all its
  // buffers here.
  RegionTruth(const vision::VisionParams& vision, int width_px, int height_px, std::size_t obstacle_count = 0);

  // Rendering thread: the truth of the frame with this PTS (mask: 255 =
  // obstacle, CV_8U; labels, optional: obstacle index + 1, 0 = none, CV_16U,
  // the world camera's truth_labels()). A mask of another size is not
  // scored; without labels (or with labels of another size or type) the
  // frame is scored but tells no obstacle apart. No allocation.
  void add_frame(std::int64_t pts_ns, const cv::Mat& truth_mask, const cv::Mat& truth_labels = cv::Mat()) noexcept;

  // Plan thread.
  void on_frame(const pipeline::FrameRecord& record) override;

  // After the run (its threads joined).
  [[nodiscard]] RegionScore score() const noexcept;
  // Obstacle index (into World::obstacles) in view / seen in a scored frame;
  // false for an index outside 0 .. obstacle_count - 1.
  [[nodiscard]] bool in_view(std::size_t obstacle) const noexcept;
  [[nodiscard]] bool seen(std::size_t obstacle) const noexcept;
  // What the pipeline made of one obstacle (flight_judge.hpp): kUnknown
  // when it was not seen and a truncated frame may have hidden it.
  [[nodiscard]] ObstacleSight sight(std::size_t obstacle) const noexcept;
  // Scored frames that showed more than kMaxObstaclesPerFrame obstacles, or a
  // label beyond obstacle_count.
  [[nodiscard]] std::uint64_t truncated_frames() const noexcept { return truncated_frames_; }

 private:
  using RegionBits = std::array<std::uint64_t, vision::kMaxRegions / 64>;
  struct ObstacleRegions {
    std::uint32_t obstacle = 0;
    RegionBits regions{};  // the regions it occupies
  };
  struct Truth {
    std::int64_t pts_ns = 0;
    int region_count = 0;
    RegionBits free_bits{};
    std::uint32_t obstacle_count = 0;  // entries of obstacles used
    bool truncated = false;
    std::array<ObstacleRegions, kMaxObstaclesPerFrame> obstacles{};
  };
  static constexpr std::size_t kRingFrames = 64;

  // Rendering thread: which obstacles occupy which regions, into t.
  void occupy(const vision::ComponentSet& components, const cv::Mat& labels, Truth& t) noexcept;

  int width_px_, height_px_;
  vision::RegionGrid grid_;
  vision::ComponentLabeller labeller_;
  vision::RegionCorrelator correlator_;
  vision::Occupancy occupancy_;
  int margin_px_;
  core::SpscRing<Truth> ring_;
  // Rendering thread: the frame being built, and each obstacle's entry in
  // it (-1: none yet), reset per frame for the entries used.
  Truth building_{};
  std::vector<std::int32_t> slot_of_;
  std::array<std::array<int, 4>, kMaxObstaclesPerFrame> last_cells_{};  // per entry: the cell box last marked
  // Plan thread: the oldest truth not yet matched, and what was seen.
  Truth pending_{};
  bool has_pending_ = false;
  RegionScore score_;
  std::vector<std::uint8_t> in_view_;
  std::vector<std::uint8_t> seen_;
  std::uint64_t truncated_frames_ = 0;
};

}  // namespace tgboa::demo
