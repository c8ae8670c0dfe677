#include "tgboa/plan/reference_queue.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <limits>

namespace tgboa::plan {

void ReferenceQueue::hold_at(const Eigen::Vector3d& p_m) noexcept {
  head_ = 0;
  count_ = 0;
  last_ = ReferenceSegment::hold(p_m, 0.0, 0.0);
  last_.yaw_rad = params_.yaw_rad;
  last_.waypoint_index = -1;
}

bool ReferenceQueue::push(const ReferenceSegment& segment) noexcept {
  if (count_ >= kCapacity) return false;
  segments_[static_cast<std::size_t>((head_ + count_) % kCapacity)] = segment;
  ++count_;
  return true;
}

void ReferenceQueue::start_plan(const ReferencePlan& plan, double t_now_s, const Start& start) noexcept {
  hold_at(start.position_m);
  last_.start_s = t_now_s;
  if (plan.kind == ReferencePlan::Kind::kHold || plan.waypoint_count < 1) return;

  const Eigen::Matrix3d r_world_level = Eigen::AngleAxisd(start.yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const int n = std::min(plan.waypoint_count, kMaxWaypoints);
  const double hold_s = plan.hold_s;
  const double move_s = std::min(params_.move_s, hold_s);
  Eigen::Vector3d from_p = start.position_m;
  Eigen::Vector3d from_v = start.velocity_m_s;
  Eigen::Vector3d from_a = start.acceleration_m_s2;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d target = start.position_m + r_world_level * plan.waypoints_m[static_cast<std::size_t>(i)];
    const double t0 = t_now_s + i * hold_s;
    const int index = next_waypoint_index_++;
    if (params_.mode == ReferenceMode::kSteps) {
      ReferenceSegment s = ReferenceSegment::hold(target, t0, hold_s);
      s.yaw_rad = params_.yaw_rad;
      s.waypoint_index = index;
      push(s);
      continue;
    }
    ReferenceSegment move = ReferenceSegment::min_jerk(from_p, from_v, from_a, target, Eigen::Vector3d::Zero(),
                                                       Eigen::Vector3d::Zero(), t0, move_s);
    move.yaw_rad = params_.yaw_rad;
    move.waypoint_index = index;
    push(move);
    if (hold_s > move_s) {
      ReferenceSegment rest = ReferenceSegment::hold(target, t0 + move_s, hold_s - move_s);
      rest.yaw_rad = params_.yaw_rad;
      rest.waypoint_index = index;
      push(rest);
    }
    from_p = target;
    from_v.setZero();
    from_a.setZero();
  }
}

control::TrackingReference ReferenceQueue::sample(double t_s) noexcept {
  while (count_ > 0 && t_s >= segments_[static_cast<std::size_t>(head_)].end_s()) {
    last_ = segments_[static_cast<std::size_t>(head_)];
    head_ = (head_ + 1) % kCapacity;
    --count_;
  }
  if (count_ > 0) return segments_[static_cast<std::size_t>(head_)].sample(t_s);
  // Dry: hold the end of the last segment, at rest.
  control::TrackingReference r = last_.sample(std::numeric_limits<double>::infinity());
  r.velocity_m_s.setZero();
  r.acceleration_m_s2.setZero();
  return r;
}

}  // namespace tgboa::plan
