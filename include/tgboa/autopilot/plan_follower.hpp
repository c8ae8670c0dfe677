#pragma once
// Plans turned into autopilot setpoints: what the simulated vehicle's
// ControlLoop does with a plan (pipeline/control_loop.hpp: when a trajectory
// starts, holds, escapes, the stale link), done with a real autopilot's
// position controller instead of the 1 kHz backstepping controller.
//
// A trajectory plan is anchored where the vehicle was when its frame was
// captured: end = p_capture + Rz(yaw_capture) v, v the plan's vector in the
// level body frame (FLU). Velocity setpoints then point from the current
// position to that end at the reference speed, slowing to
// approach_gain x remaining distance, so a vector the goal planner shortened
// at the goal stops there; position setpoints are the end itself. The yaw
// setpoint keeps the heading the plan was made with (the camera looks where
// the regions were seen). A hold is a position setpoint latched where the
// hold began.
//
// A plain class: no threads, clocks or I/O; noexcept, allocation-free.
// Threading: one owner thread (the MAVLink vehicle's).
#include <cstdint>

#include "tgboa/autopilot/mavlink_params.hpp"
#include "tgboa/autopilot/pose_history.hpp"
#include "tgboa/mavlink/messages.hpp"
#include "tgboa/pipeline/plan_message.hpp"
#include "tgboa/pipeline/telemetry.hpp"

namespace tgboa::autopilot {

class PlanFollower {
 public:
  PlanFollower(const MavlinkParams& params, double cruise_speed_m_s, double arrive_radius_m = 0.25) noexcept
      : params_(params), cruise_speed_m_s_(cruise_speed_m_s), arrive_radius_m_(arrive_radius_m) {}

  enum class Change : std::uint8_t { kNone, kReplan, kHold, kEscape, kResumed };

  // A plan from the pipeline. at_capture: the pose when its frame was
  // captured; now: the latest pose. Returns what changed (for events).
  Change apply(const pipeline::PlanMessage& m, const Pose& at_capture, const Pose& now) noexcept;
  // The camera went silent: hold where the vehicle is now.
  void mark_stale(const Pose& now) noexcept;
  void mark_failsafe(const Pose& now) noexcept;

  // The setpoint to send now. engaged: the autopilot follows setpoints
  // (OFFBOARD/GUIDED) and its state is fresh; otherwise a hold at `now`
  // (the pilot's switch then finds the vehicle where it is).
  [[nodiscard]] mavlink::SetPositionTargetLocalNed setpoint(const Pose& now, bool engaged) const noexcept;
  // No pose known yet: zero velocity, yaw ignored. It stops the vehicle
  // wherever it is, where a position hold would send it to a made-up place.
  [[nodiscard]] mavlink::SetPositionTargetLocalNed stop_setpoint() const noexcept;
  // Whether setpoint(now, engaged) is a hold rather than the plan's motion.
  [[nodiscard]] bool holding(bool engaged) const noexcept { return !engaged || !motion_; }

  [[nodiscard]] pipeline::FlightMode mode() const noexcept { return mode_; }
  [[nodiscard]] int region() const noexcept { return region_; }
  [[nodiscard]] std::uint64_t replans() const noexcept { return replans_; }
  [[nodiscard]] std::uint64_t escapes() const noexcept { return escapes_; }
  [[nodiscard]] const Eigen::Vector3d& target_world_m() const noexcept { return end_world_m_; }

 private:
  void hold_at(const Pose& p) noexcept;
  [[nodiscard]] bool arrived(const Pose& now) const noexcept;
  [[nodiscard]] static mavlink::SetPositionTargetLocalNed position_setpoint(const Eigen::Vector3d& p_world_m,
                                                                          double yaw_rad) noexcept;

  MavlinkParams params_;
  double cruise_speed_m_s_;
  double arrive_radius_m_;
  pipeline::FlightMode mode_ = pipeline::FlightMode::kWaiting;
  int region_ = 0;
  bool motion_ = false;  // a trajectory is being flown (else: hold at hold_world_m_)
  Eigen::Vector3d end_world_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d hold_world_m_ = Eigen::Vector3d::Zero();
  bool has_hold_ = false;
  double yaw_rad_ = 0.0;
  std::uint64_t replans_ = 0;
  std::uint64_t escapes_ = 0;
};

}  // namespace tgboa::autopilot
