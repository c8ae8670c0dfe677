#pragma once
// The reference the controller flies: a fixed-capacity queue of trajectory
// segments, sampled once per control step. When the queue runs dry the
// vehicle holds the end of the last segment; a new plan replaces whatever is
// left and starts from where the vehicle is (Figure 12's f7 -> f1 -> f12).
//
// Threading: a ReferenceQueue belongs to the control thread. Every method is
// to be called from that thread only; none locks, allocates or throws, so
// all may run inside the 1 kHz loop. Plans reach the control thread through
// a latest-value mailbox (ReferencePlan is a fixed-size value type for that);
// the control thread takes the newest one and calls start_plan() with it.
// Nothing here is thread-safe by itself.

#include <Eigen/Core>
#include <array>

#include "tgboa/control/tracking_reference.hpp"
#include "tgboa/plan/plan_params.hpp"
#include "tgboa/plan/reference_params.hpp"
#include "tgboa/plan/reference_plan.hpp"
#include "tgboa/plan/reference_segment.hpp"

namespace tgboa::plan {

class ReferenceQueue {
 public:
  // A plan needs at most two segments per waypoint (smooth: move + hold).
  static constexpr int kCapacity = 2 * kMaxWaypoints + 2;

  // Where a new plan starts: the vehicle's state at the switch (world FLU).
  struct Start {
    Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
    Eigen::Vector3d acceleration_m_s2 = Eigen::Vector3d::Zero();
    double yaw_rad = 0.0;  // the plan's body-frame offsets are rotated by this
  };

  explicit ReferenceQueue(const ReferenceParams& params) noexcept : params_(params) {}

  // Control thread. Empties the queue; the reference holds p_m (hover).
  void hold_at(const Eigen::Vector3d& p_m) noexcept;

  // Control thread. Appends a segment after the last one; false (and nothing
  // changes) when the queue is full.
  bool push(const ReferenceSegment& segment) noexcept;

  // Control thread. Replaces the queue by `plan`, flown from t_now_s on and
  // starting at `start`: steps mode holds start + R_z(yaw) w_i for plan.hold_s
  // each; smooth mode moves there with minimum-jerk segments of
  // min(move_s, hold_s) that begin with the start velocity and acceleration
  // (no jump in the reference) and end at rest, then holds; cruise mode flies
  // the whole vector at cruise_speed_m_s (see start_cruise). A hold plan
  // hovers at start.position_m. Waypoint indices continue from the last plan.
  void start_plan(const ReferencePlan& plan, double t_now_s, const Start& start) noexcept;

  // Control thread. The reference at t_s; segments that ended before t_s are
  // dropped, so t_s must not go backwards.
  [[nodiscard]] control::TrackingReference sample(double t_s) noexcept;

  // Control thread. Time at which the last queued segment ends (the hold
  // point is then flown for ever); equals the last hold's time when empty.
  [[nodiscard]] double end_s() const noexcept { return count_ > 0 ? back().end_s() : last_.end_s(); }
  [[nodiscard]] int size() const noexcept { return count_; }
  [[nodiscard]] bool empty() const noexcept { return count_ == 0; }

 private:
  void start_cruise(const Eigen::Vector3d& vector_world_m, double t_now_s, const Start& start) noexcept;
  [[nodiscard]] const ReferenceSegment& back() const noexcept {
    return segments_[static_cast<std::size_t>((head_ + count_ - 1) % kCapacity)];
  }

  ReferenceParams params_;
  std::array<ReferenceSegment, kCapacity> segments_{};
  int head_ = 0;
  int count_ = 0;
  ReferenceSegment last_;  // the segment most recently finished (or the hover point)
  int next_waypoint_index_ = 0;
};

}  // namespace tgboa::plan
