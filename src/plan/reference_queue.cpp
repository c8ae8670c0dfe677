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
  if (params_.mode == ReferenceMode::kCruise) {
    start_cruise(r_world_level * plan.vector_m, t_now_s, start);
    return;
  }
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

// Accelerate (or turn) from the start velocity onto the line at cruise
// speed, fly it at constant speed, come to rest at its end. Each piece is a
// quintic, so position, velocity and acceleration are continuous; the
// constant-speed piece is the min-jerk with equal end velocities, a straight
// line. A vector too short for both blends is one min-jerk move to rest.
void ReferenceQueue::start_cruise(const Eigen::Vector3d& vector_world_m, double t_now_s, const Start& start) noexcept {
  const double length_m = vector_world_m.norm();
  if (!(length_m > 1e-6)) return;
  const Eigen::Vector3d dir = vector_world_m / length_m;
  const double speed = params_.cruise_speed_m_s;
  const double blend_s = params_.cruise_blend_s;
  const Eigen::Vector3d cruise_v = speed * dir;
  const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
  const Eigen::Vector3d end_m = start.position_m + vector_world_m;
  const double along_start_m_s = std::max(0.0, start.velocity_m_s.dot(dir));
  const double accel_m = 0.5 * (along_start_m_s + speed) * blend_s;
  const double decel_m = 0.5 * speed * blend_s;
  const int index = next_waypoint_index_++;
  auto add = [&](ReferenceSegment s) {
    s.yaw_rad = params_.yaw_rad;
    s.target_m = end_m;
    s.waypoint_index = index;
    push(s);
  };
  if (accel_m + decel_m >= length_m) {
    const double move_s = std::max(blend_s, 2.0 * length_m / speed);
    add(ReferenceSegment::min_jerk(start.position_m, start.velocity_m_s, start.acceleration_m_s2, end_m, zero, zero,
                                   t_now_s, move_s));
    return;
  }
  const Eigen::Vector3d cruise_from_m = start.position_m + accel_m * dir;
  const Eigen::Vector3d cruise_to_m = end_m - decel_m * dir;
  const double cruise_s = (length_m - accel_m - decel_m) / speed;
  add(ReferenceSegment::min_jerk(start.position_m, start.velocity_m_s, start.acceleration_m_s2, cruise_from_m,
                                 cruise_v, zero, t_now_s, blend_s));
  add(ReferenceSegment::min_jerk(cruise_from_m, cruise_v, zero, cruise_to_m, cruise_v, zero, t_now_s + blend_s,
                                 cruise_s));
  add(ReferenceSegment::min_jerk(cruise_to_m, cruise_v, zero, end_m, zero, zero, t_now_s + blend_s + cruise_s,
                                 blend_s));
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
