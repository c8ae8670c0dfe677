#pragma once
// Settings of the MAVLink vehicle link (`tgboa live --mavlink URL`): what
// tgboa sends the autopilot and how it judges the link. Profile section
// `mavlink:`; docs/mavlink.md explains each against PX4's and ArduPilot's
// parameters.
#include <array>
#include <string>

#include "tgboa/core/config_error.hpp"
#include "tgboa/core/params.hpp"

namespace tgboa::autopilot {

// What SET_POSITION_TARGET_LOCAL_NED carries while a plan is flown.
enum class SetpointKind {
  kVelocity,  // velocity + yaw (type_mask 2503, the 3527 family): the plan's direction at the reference speed
  kPosition,  // position + yaw (type_mask 2552, the 3576 family): the plan's end point
};
inline constexpr std::array<core::Choice<SetpointKind>, 2> kSetpointKindChoices{{
    {"velocity", SetpointKind::kVelocity},
    {"position", SetpointKind::kPosition},
}};

struct MavlinkParams {
  int system_id = 1;       // tgboa's own system id: the autopilot's, as a companion computer
  int component_id = 191;  // MAV_COMP_ID_ONBOARD_COMPUTER
  int target_system = 1;
  int target_component = 1;
  double setpoint_rate_hz = 30.0;
  SetpointKind setpoint = SetpointKind::kVelocity;
  double obstacle_rate_hz = 10.0;
  double obstacle_increment_deg = 5.0;
  double obstacle_min_distance_m = 0.2;
  double heartbeat_rate_hz = 1.0;
  double link_timeout_s = 0.5;
  double approach_gain_1_s = 1.0;
  double pose_history_s = 2.0;
  bool engage = false;
  std::string key_file;
  int link_id = 0;
  bool accept_unsigned_heartbeat = false;

  template <class V>
  void visit(V& v) {
    v.integer("system_id", system_id, {1, 255}, "", "tgboa's MAVLink system id (a companion shares the autopilot's)");
    v.integer("component_id", component_id, {1, 255}, "", "tgboa's component id (191: MAV_COMP_ID_ONBOARD_COMPUTER)");
    v.integer("target_system", target_system, {0, 255}, "", "The autopilot's system id (setpoints and commands)");
    v.integer("target_component", target_component, {0, 255}, "", "The autopilot's component id");
    v.real("setpoint_rate_hz", setpoint_rate_hz, {2.0, 200.0}, "Hz",
           "SET_POSITION_TARGET_LOCAL_NED stream rate (PX4 leaves offboard below 2 Hz); a new plan is also sent at once");
    v.choice("setpoint", setpoint, kSetpointKindChoices,
             "velocity: the plan's direction at the reference speed; position: the plan's end point");
    v.real("obstacle_rate_hz", obstacle_rate_hz, {0.0, 100.0}, "Hz", "OBSTACLE_DISTANCE rate (0: not sent)");
    v.real("obstacle_increment_deg", obstacle_increment_deg, {5.0, 45.0}, "deg",
           "OBSTACLE_DISTANCE cell width; 5 degrees is a multiple of PX4's bin width and accepted by ArduPilot");
    v.real("obstacle_min_distance_m", obstacle_min_distance_m, {0.0, 600.0}, "m", "OBSTACLE_DISTANCE min_distance");
    v.real("heartbeat_rate_hz", heartbeat_rate_hz, {0.2, 10.0}, "Hz", "HEARTBEAT rate (the autopilot's GCS/offboard liveness)");
    v.real("link_timeout_s", link_timeout_s, {0.05, 30.0}, "s",
           "No vehicle state for this long: vehicle_link lost, no new motion, hold setpoints keep streaming");
    v.real("approach_gain_1_s", approach_gain_1_s, {0.05, 20.0}, "1/s",
           "Velocity setpoints slow to gain x remaining distance near a plan's end (the goal)");
    v.real("pose_history_s", pose_history_s, {0.1, 10.0}, "s",
           "How far back the vehicle pose is kept to place a plan at its frame's capture time");
    v.flag("engage", engage,
           "Arm and switch the autopilot to OFFBOARD (PX4) / GUIDED (ArduPilot) by itself; off: the pilot does");
    v.text("key_file", key_file,
           "MAVLink 2 signing secret (32 bytes, hex or raw, a file readable only by its owner; `tgboa keygen "
           "mavlink FILE`). Empty: unsigned, as before. Set: every frame sent is signed, and only frames signed "
           "with this key and newer than the last from their (sysid, compid, link) are believed");
    v.integer("link_id", link_id, {0, 255}, "", "Link id tgboa puts in its signatures (one per physical link)");
    v.flag("accept_unsigned_heartbeat", accept_unsigned_heartbeat,
           "With a key: still accept unsigned HEARTBEATs (the specification leaves unsigned acceptance to the "
           "system); they only show the autopilot is there, never its mode or arming");
  }
  void validate() const {
    if (obstacle_rate_hz > 0.0 && 360.0 / obstacle_increment_deg > 72.0 + 1e-9) {
      throw core::ConfigError("mavlink.obstacle_increment_deg", "must cover 360 degrees in at most 72 cells (>= 5)");
    }
  }
};

}  // namespace tgboa::autopilot
