#pragma once
// When the flown trajectory changes (Figure 12): the region being flown is
// kept while it stays free, whatever the selector would prefer now; once it
// has been blocked for `confirm_frames` consecutive frames the selector's
// current choice is adopted (a new trajectory from the current position),
// or "hold" when nothing is free. Leaving "hold" also needs confirm_frames
// frames with a free choice. One noisy frame therefore never flips the plan.
// With follow_selector (ReplanMode::kBetter, flying to a goal) a free flown
// region is also left once the selector has preferred another one for
// confirm_frames frames, and only once the flown region has been kept for
// better_dwell_ns of stream time: a trajectory that climbs over or turns past
// an obstacle is not abandoned the moment the obstacle leaves the narrow view
// (the selector's own hysteresis keeps near-ties put).
// Deterministic; owned by the plan thread.

#include <cstdint>

#include "tgboa/vision/correlator.hpp"

namespace tgboa::pipeline {

class ReplanPolicy {
 public:
  explicit ReplanPolicy(int confirm_frames, bool follow_selector = false, std::int64_t better_dwell_ns = 0) noexcept
      : confirm_frames_(confirm_frames < 1 ? 1 : confirm_frames),
        follow_selector_(follow_selector),
        better_dwell_ns_(better_dwell_ns) {}

  struct Decision {
    int flown_index = -1;  // region index to fly, -1 to hold
    bool switched = false; // differs from the previous frame's decision (first frame included)
  };

  // selected_index: this frame's selector choice (-1 none free); pts_ns the
  // frame's stream time (for the dwell).
  Decision update(const vision::Occupancy& occupancy, int selected_index, std::int64_t pts_ns = 0) noexcept;

  // The region flown now (-1 hold or nothing yet), for the selector's hysteresis.
  [[nodiscard]] int current_index() const noexcept { return started_ ? current_ : -1; }

 private:
  int confirm_frames_;
  bool follow_selector_;
  std::int64_t better_dwell_ns_;
  std::int64_t adopted_pts_ns_ = 0;
  bool started_ = false;
  int current_ = -1;
  int pending_frames_ = 0;
};

}  // namespace tgboa::pipeline
