#include "tgboa/pipeline/replan_policy.hpp"

namespace tgboa::pipeline {

ReplanPolicy::Decision ReplanPolicy::update(const vision::Occupancy& occupancy, int selected_index,
                                            std::int64_t pts_ns) noexcept {
  if (!started_) {
    started_ = true;
    current_ = selected_index;
    adopted_pts_ns_ = pts_ns;
    pending_frames_ = 0;
    return {current_, true};
  }
  const bool current_ok = current_ >= 0 ? occupancy.is_free(current_) : false;
  const bool prefers_other = follow_selector_ && selected_index >= 0 && selected_index != current_ &&
                             pts_ns - adopted_pts_ns_ >= better_dwell_ns_;
  const bool want_change = current_ >= 0 ? (!current_ok || prefers_other) : selected_index >= 0;
  if (!want_change) {
    pending_frames_ = 0;
    return {current_, false};
  }
  if (++pending_frames_ < confirm_frames_) return {current_, false};
  pending_frames_ = 0;
  const bool switched = selected_index != current_;
  if (switched) adopted_pts_ns_ = pts_ns;
  current_ = selected_index;
  return {current_, switched};
}

}  // namespace tgboa::pipeline
