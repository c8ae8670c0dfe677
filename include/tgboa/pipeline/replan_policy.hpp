#pragma once
// When the flown trajectory changes (Figure 12): the region being flown is
// kept while it stays free, whatever the selector would prefer now; once it
// has been blocked for `confirm_frames` consecutive frames the selector's
// current choice is adopted (a new trajectory from the current position),
// or "hold" when nothing is free. Leaving "hold" also needs confirm_frames
// frames with a free choice. One noisy frame therefore never flips the plan.
// Deterministic; owned by the plan thread.

#include "tgboa/vision/correlator.hpp"

namespace tgboa::pipeline {

class ReplanPolicy {
 public:
  explicit ReplanPolicy(int confirm_frames) noexcept : confirm_frames_(confirm_frames < 1 ? 1 : confirm_frames) {}

  struct Decision {
    int flown_index = -1;  // region index to fly, -1 to hold
    bool switched = false; // differs from the previous frame's decision (first frame included)
  };

  // selected_index: this frame's selector choice (-1 none free).
  Decision update(const vision::Occupancy& occupancy, int selected_index) noexcept;

  // The region flown now (-1 hold or nothing yet), for the selector's hysteresis.
  [[nodiscard]] int current_index() const noexcept { return started_ ? current_ : -1; }

 private:
  int confirm_frames_;
  bool started_ = false;
  int current_ = -1;
  int pending_frames_ = 0;
};

}  // namespace tgboa::pipeline
