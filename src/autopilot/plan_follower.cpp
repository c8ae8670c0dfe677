#include "tgboa/autopilot/plan_follower.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace tgboa::autopilot {

using pipeline::FlightMode;
using mavlink::SetPositionTargetLocalNed;

void PlanFollower::hold_at(const Pose& p) noexcept {
  motion_ = false;
  hold_world_m_ = p.p_world_m;
  has_hold_ = true;
  yaw_rad_ = p.yaw_rad();
}

bool PlanFollower::arrived(const Pose& now) const noexcept {
  return (end_world_m_ - now.p_world_m).norm() <= arrive_radius_m_;
}

PlanFollower::Change PlanFollower::apply(const pipeline::PlanMessage& m, const Pose& at_capture,
                                         const Pose& now) noexcept {
  const bool resumed = mode_ == FlightMode::kStale || mode_ == FlightMode::kFailsafe;
  const bool hold_plan = m.flown_region == 0 || m.plan.kind == plan::ReferencePlan::Kind::kHold;
  auto start = [&] {
    const Eigen::Vector3d v_level = m.plan.vector_m;
    end_world_m_ = at_capture.p_world_m + Eigen::AngleAxisd(at_capture.yaw_rad(), Eigen::Vector3d::UnitZ()) * v_level;
    yaw_rad_ = at_capture.yaw_rad();
    motion_ = true;
  };
  if (m.escape && m.plan.kind == plan::ReferencePlan::Kind::kTrajectory) {
    start();
    mode_ = FlightMode::kEscaping;
    region_ = 0;
    ++escapes_;
    return Change::kEscape;
  }
  // While escaping, "nothing free" does not interrupt the climb; a free region ends it.
  if (mode_ == FlightMode::kEscaping && !resumed && hold_plan && !arrived(now)) return Change::kNone;
  if (hold_plan) {
    if (mode_ != FlightMode::kHolding) {
      hold_at(now);
      mode_ = FlightMode::kHolding;
      region_ = 0;
      return resumed ? Change::kResumed : Change::kHold;
    }
    return Change::kNone;
  }
  // A new trajectory when the flown region changes, when flying resumes, or
  // when the last one was flown to its end (as ControlLoop::apply).
  if (m.flown_region != region_ || mode_ != FlightMode::kFlying || arrived(now) || m.restart) {
    start();
    region_ = m.flown_region;
    mode_ = FlightMode::kFlying;
    ++replans_;
    return resumed ? Change::kResumed : Change::kReplan;
  }
  return Change::kNone;
}

void PlanFollower::mark_stale(const Pose& now) noexcept {
  if (mode_ == FlightMode::kStale || mode_ == FlightMode::kFailsafe) return;
  hold_at(now);
  mode_ = FlightMode::kStale;
}

void PlanFollower::mark_failsafe(const Pose& now) noexcept {
  if (mode_ == FlightMode::kFailsafe) return;
  if (mode_ != FlightMode::kStale) hold_at(now);
  mode_ = FlightMode::kFailsafe;
  region_ = 0;
}

SetPositionTargetLocalNed PlanFollower::position_setpoint(const Eigen::Vector3d& p_world_m, double yaw_rad) noexcept {
  SetPositionTargetLocalNed sp;
  const Eigen::Vector3d p_ned = flu_to_ned(p_world_m);
  sp.x = static_cast<float>(p_ned.x());
  sp.y = static_cast<float>(p_ned.y());
  sp.z = static_cast<float>(p_ned.z());
  sp.yaw = static_cast<float>(wrap_pi(-yaw_rad));
  sp.type_mask = SetPositionTargetLocalNed::kPositionYaw;
  sp.coordinate_frame = mavlink::mav::kFrameLocalNed;
  return sp;
}

SetPositionTargetLocalNed PlanFollower::stop_setpoint() const noexcept {
  SetPositionTargetLocalNed sp;
  sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw | SetPositionTargetLocalNed::kIgnoreYaw;
  sp.coordinate_frame = mavlink::mav::kFrameLocalNed;
  sp.target_system = static_cast<std::uint8_t>(params_.target_system);
  sp.target_component = static_cast<std::uint8_t>(params_.target_component);
  return sp;
}

SetPositionTargetLocalNed PlanFollower::setpoint(const Pose& now, bool engaged) const noexcept {
  SetPositionTargetLocalNed sp;
  if (!engaged) {
    sp = position_setpoint(now.p_world_m, now.yaw_rad());
  } else if (!motion_) {
    sp = has_hold_ ? position_setpoint(hold_world_m_, yaw_rad_) : position_setpoint(now.p_world_m, now.yaw_rad());
  } else if (params_.setpoint == SetpointKind::kPosition) {
    sp = position_setpoint(end_world_m_, yaw_rad_);
  } else {
    const Eigen::Vector3d to_end = end_world_m_ - now.p_world_m;
    const double remaining_m = to_end.norm();
    const double speed = std::min(cruise_speed_m_s_, params_.approach_gain_1_s * remaining_m);
    const Eigen::Vector3d v_world = remaining_m > 1e-6 ? Eigen::Vector3d(to_end * (speed / remaining_m))
                                                       : Eigen::Vector3d::Zero();
    const Eigen::Vector3d v_ned = flu_to_ned(v_world);
    sp.vx = static_cast<float>(v_ned.x());
    sp.vy = static_cast<float>(v_ned.y());
    sp.vz = static_cast<float>(v_ned.z());
    sp.yaw = static_cast<float>(wrap_pi(-yaw_rad_));
    sp.type_mask = SetPositionTargetLocalNed::kVelocityYaw;
    sp.coordinate_frame = mavlink::mav::kFrameLocalNed;
  }
  sp.target_system = static_cast<std::uint8_t>(params_.target_system);
  sp.target_component = static_cast<std::uint8_t>(params_.target_component);
  return sp;
}

}  // namespace tgboa::autopilot
