#pragma once
// Settings of the simulated autopilot of `tgboa sitl` (docs/sitl.md): how a
// MAVLink setpoint becomes the backstepping controller's reference, the PX4
// timeouts it imitates, and the telemetry rates. The defaults are PX4's
// where PX4 has a parameter for it (named in the description).
//
// A plain value; read once at start-up, validated there (core::ConfigError
// naming the key, "sitl." prefixed), then passed around const.

#include <cstdint>
#include <string>

#include "tgboa/core/params.hpp"

namespace tgboa::sitl {

struct AutopilotParams {
  int sysid = 1;
  int compid = 1;
  double max_acceleration_m_s2 = 2.0;
  double leash_m = 1.5;
  double position_speed_m_s = 2.0;
  double position_gain_per_s = 1.0;
  double max_yaw_rate_rad_s = 1.0;
  double yaw_gain_per_s = 2.0;
  double offboard_entry_window_s = 0.5;
  double offboard_loss_s = 1.0;
  double auto_offboard_after_s = 0.5;
  bool auto_offboard = false;
  double heartbeat_rate_hz = 1.0;
  double position_rate_hz = 50.0;
  double attitude_rate_hz = 50.0;
  double odometry_rate_hz = 30.0;
  std::string key_file;
  int link_id = 0;
  bool accept_unsigned_heartbeat = false;

  template <class V>
  void visit(V& v) {
    v.integer("sysid", sysid, {1, 255}, "", "MAVLink system id of the simulated autopilot (PX4 SITL: 1)");
    v.integer("compid", compid, {1, 255}, "", "MAVLink component id (MAV_COMP_ID_AUTOPILOT1: 1)");
    v.real("max_acceleration_m_s2", max_acceleration_m_s2, {0.1, 50.0}, "m/s^2",
           "The reference velocity moves towards the setpoint at most this fast (PX4 MPC_ACC_HOR)");
    v.real("leash_m", leash_m, {0.05, 100.0}, "m",
           "The reference position is kept within this distance of the vehicle, so a vehicle that lags never "
           "has a growing error to catch up");
    v.real("position_speed_m_s", position_speed_m_s, {0.05, 20.0}, "m/s",
           "Position setpoints are approached at most this fast (capped by control.max_*_speed_m_s)");
    v.real("position_gain_per_s", position_gain_per_s, {0.05, 20.0}, "1/s",
           "Near a position setpoint the approach speed is this times the distance (no overshoot, no chatter)");
    v.real("max_yaw_rate_rad_s", max_yaw_rate_rad_s, {0.05, 10.0}, "rad/s",
           "The reference yaw turns towards the setpoint's yaw at most this fast (PX4 MPC_YAWRAUTO_MAX)");
    v.real("yaw_gain_per_s", yaw_gain_per_s, {0.05, 50.0}, "1/s",
           "Near the setpoint's yaw the reference turns at this times the remaining angle");
    v.real("offboard_entry_window_s", offboard_entry_window_s, {0.01, 60.0}, "s",
           "OFFBOARD is refused unless a setpoint arrived within this long");
    v.real("offboard_loss_s", offboard_loss_s, {0.01, 60.0}, "s",
           "No setpoint for this long in OFFBOARD: back to POSCTL, holding (PX4 COM_OF_LOSS_T)");
    v.real("auto_offboard_after_s", auto_offboard_after_s, {0.0, 60.0}, "s",
           "With auto_offboard: enter OFFBOARD once setpoints have streamed this long");
    v.flag("auto_offboard", auto_offboard,
           "Enter OFFBOARD without a command once setpoints stream (tests; `tgboa sitl --auto-offboard`)");
    v.real("heartbeat_rate_hz", heartbeat_rate_hz, {0.1, 1000.0}, "Hz", "HEARTBEAT rate (PX4: 1 Hz)");
    v.real("position_rate_hz", position_rate_hz, {0.1, 1000.0}, "Hz", "LOCAL_POSITION_NED rate");
    v.real("attitude_rate_hz", attitude_rate_hz, {0.1, 1000.0}, "Hz", "ATTITUDE rate");
    v.real("odometry_rate_hz", odometry_rate_hz, {0.1, 1000.0}, "Hz", "ODOMETRY rate");
    v.text("key_file", key_file,
           "MAVLink 2 signing secret of the simulated autopilot (`tgboa sitl --mavlink-key`): it signs what it "
           "sends and ignores, and counts, every frame not signed with this key or not newer than the last of "
           "its stream. Empty: unsigned");
    v.integer("link_id", link_id, {0, 255}, "", "Link id the simulated autopilot puts in its signatures");
    v.flag("accept_unsigned_heartbeat", accept_unsigned_heartbeat,
           "With a key: still accept unsigned HEARTBEATs from the companion (never its setpoints or commands)");
  }

  // Throws core::ConfigError ("sitl.<key>") for a value out of its range.
  void validate() const;
};

}  // namespace tgboa::sitl
