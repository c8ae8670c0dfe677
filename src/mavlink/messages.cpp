#include "tgboa/mavlink/messages.hpp"

#include <bit>

namespace tgboa::mavlink {
namespace {

// Little-endian by byte shifts, so the wire layout does not depend on the
// host's byte order or alignment. Every put/get takes the payload offset
// from the wire layout of common.xml (base fields largest type first,
// extensions after, in XML order).
void put_u8(std::uint8_t* p, std::size_t at, std::uint8_t v) noexcept { p[at] = v; }
void put_u16(std::uint8_t* p, std::size_t at, std::uint16_t v) noexcept {
  p[at] = static_cast<std::uint8_t>(v);
  p[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put_u32(std::uint8_t* p, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) p[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_u64(std::uint8_t* p, std::size_t at, std::uint64_t v) noexcept {
  for (std::size_t i = 0; i < 8; ++i) p[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void put_f32(std::uint8_t* p, std::size_t at, float v) noexcept { put_u32(p, at, std::bit_cast<std::uint32_t>(v)); }
void put_i8(std::uint8_t* p, std::size_t at, std::int8_t v) noexcept { p[at] = std::bit_cast<std::uint8_t>(v); }
void put_i32(std::uint8_t* p, std::size_t at, std::int32_t v) noexcept { put_u32(p, at, std::bit_cast<std::uint32_t>(v)); }

std::uint8_t get_u8(const std::uint8_t* p, std::size_t at) noexcept { return p[at]; }
std::uint16_t get_u16(const std::uint8_t* p, std::size_t at) noexcept {
  return static_cast<std::uint16_t>(p[at] | (p[at + 1] << 8));
}
std::uint32_t get_u32(const std::uint8_t* p, std::size_t at) noexcept {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[at + i]) << (8 * i);
  return v;
}
std::uint64_t get_u64(const std::uint8_t* p, std::size_t at) noexcept {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[at + i]) << (8 * i);
  return v;
}
float get_f32(const std::uint8_t* p, std::size_t at) noexcept { return std::bit_cast<float>(get_u32(p, at)); }
std::int8_t get_i8(const std::uint8_t* p, std::size_t at) noexcept { return std::bit_cast<std::int8_t>(p[at]); }
std::int32_t get_i32(const std::uint8_t* p, std::size_t at) noexcept { return std::bit_cast<std::int32_t>(get_u32(p, at)); }

// Sorted by id for find_message's linear scan (8 entries: a scan is as fast
// as anything cleverer).
constexpr MessageInfo kMessages[] = {
    {Heartbeat::kId, Heartbeat::kCrcExtra, 9, Heartbeat::kMaxLength, "HEARTBEAT"},
    {Attitude::kId, Attitude::kCrcExtra, 28, Attitude::kMaxLength, "ATTITUDE"},
    {LocalPositionNed::kId, LocalPositionNed::kCrcExtra, 28, LocalPositionNed::kMaxLength, "LOCAL_POSITION_NED"},
    {CommandLong::kId, CommandLong::kCrcExtra, 33, CommandLong::kMaxLength, "COMMAND_LONG"},
    {CommandAck::kId, CommandAck::kCrcExtra, 3, CommandAck::kMaxLength, "COMMAND_ACK"},
    {SetPositionTargetLocalNed::kId, SetPositionTargetLocalNed::kCrcExtra, 53, SetPositionTargetLocalNed::kMaxLength,
     "SET_POSITION_TARGET_LOCAL_NED"},
    {ObstacleDistance::kId, ObstacleDistance::kCrcExtra, 158, ObstacleDistance::kMaxLength, "OBSTACLE_DISTANCE"},
    {Odometry::kId, Odometry::kCrcExtra, 230, Odometry::kMaxLength, "ODOMETRY"},
};

}  // namespace

const MessageInfo* find_message(std::uint32_t id) noexcept {
  for (const MessageInfo& m : kMessages) {
    if (m.id == id) return &m;
  }
  return nullptr;
}

// HEARTBEAT: custom_mode u32 @0, type @4, autopilot @5, base_mode @6,
// system_status @7, mavlink_version @8.
std::size_t Heartbeat::encode(std::uint8_t* p) const noexcept {
  put_u32(p, 0, custom_mode);
  put_u8(p, 4, type);
  put_u8(p, 5, autopilot);
  put_u8(p, 6, base_mode);
  put_u8(p, 7, system_status);
  put_u8(p, 8, mavlink_version);
  return kMaxLength;
}
Heartbeat Heartbeat::decode(const std::uint8_t* p) noexcept {
  Heartbeat m;
  m.custom_mode = get_u32(p, 0);
  m.type = get_u8(p, 4);
  m.autopilot = get_u8(p, 5);
  m.base_mode = get_u8(p, 6);
  m.system_status = get_u8(p, 7);
  m.mavlink_version = get_u8(p, 8);
  return m;
}

// ATTITUDE: time_boot_ms @0, then six floats from @4, in XML order.
std::size_t Attitude::encode(std::uint8_t* p) const noexcept {
  put_u32(p, 0, time_boot_ms);
  put_f32(p, 4, roll);
  put_f32(p, 8, pitch);
  put_f32(p, 12, yaw);
  put_f32(p, 16, rollspeed);
  put_f32(p, 20, pitchspeed);
  put_f32(p, 24, yawspeed);
  return kMaxLength;
}
Attitude Attitude::decode(const std::uint8_t* p) noexcept {
  Attitude m;
  m.time_boot_ms = get_u32(p, 0);
  m.roll = get_f32(p, 4);
  m.pitch = get_f32(p, 8);
  m.yaw = get_f32(p, 12);
  m.rollspeed = get_f32(p, 16);
  m.pitchspeed = get_f32(p, 20);
  m.yawspeed = get_f32(p, 24);
  return m;
}

// LOCAL_POSITION_NED: time_boot_ms @0, x y z vx vy vz from @4.
std::size_t LocalPositionNed::encode(std::uint8_t* p) const noexcept {
  put_u32(p, 0, time_boot_ms);
  put_f32(p, 4, x);
  put_f32(p, 8, y);
  put_f32(p, 12, z);
  put_f32(p, 16, vx);
  put_f32(p, 20, vy);
  put_f32(p, 24, vz);
  return kMaxLength;
}
LocalPositionNed LocalPositionNed::decode(const std::uint8_t* p) noexcept {
  LocalPositionNed m;
  m.time_boot_ms = get_u32(p, 0);
  m.x = get_f32(p, 4);
  m.y = get_f32(p, 8);
  m.z = get_f32(p, 12);
  m.vx = get_f32(p, 16);
  m.vy = get_f32(p, 20);
  m.vz = get_f32(p, 24);
  return m;
}

// SET_POSITION_TARGET_LOCAL_NED: time_boot_ms @0, eleven floats @4..47,
// type_mask @48, target_system @50, target_component @51, coordinate_frame @52.
std::size_t SetPositionTargetLocalNed::encode(std::uint8_t* p) const noexcept {
  put_u32(p, 0, time_boot_ms);
  put_f32(p, 4, x);
  put_f32(p, 8, y);
  put_f32(p, 12, z);
  put_f32(p, 16, vx);
  put_f32(p, 20, vy);
  put_f32(p, 24, vz);
  put_f32(p, 28, afx);
  put_f32(p, 32, afy);
  put_f32(p, 36, afz);
  put_f32(p, 40, yaw);
  put_f32(p, 44, yaw_rate);
  put_u16(p, 48, type_mask);
  put_u8(p, 50, target_system);
  put_u8(p, 51, target_component);
  put_u8(p, 52, coordinate_frame);
  return kMaxLength;
}
SetPositionTargetLocalNed SetPositionTargetLocalNed::decode(const std::uint8_t* p) noexcept {
  SetPositionTargetLocalNed m;
  m.time_boot_ms = get_u32(p, 0);
  m.x = get_f32(p, 4);
  m.y = get_f32(p, 8);
  m.z = get_f32(p, 12);
  m.vx = get_f32(p, 16);
  m.vy = get_f32(p, 20);
  m.vz = get_f32(p, 24);
  m.afx = get_f32(p, 28);
  m.afy = get_f32(p, 32);
  m.afz = get_f32(p, 36);
  m.yaw = get_f32(p, 40);
  m.yaw_rate = get_f32(p, 44);
  m.type_mask = get_u16(p, 48);
  m.target_system = get_u8(p, 50);
  m.target_component = get_u8(p, 51);
  m.coordinate_frame = get_u8(p, 52);
  return m;
}

// OBSTACLE_DISTANCE: time_usec @0, distances[72] @8, min_distance @152,
// max_distance @154, sensor_type @156, increment @157; extensions
// increment_f @158, angle_offset @162, frame @166.
std::size_t ObstacleDistance::encode(std::uint8_t* p) const noexcept {
  put_u64(p, 0, time_usec);
  for (std::size_t i = 0; i < kCells; ++i) put_u16(p, 8 + 2 * i, distances[i]);
  put_u16(p, 152, min_distance);
  put_u16(p, 154, max_distance);
  put_u8(p, 156, sensor_type);
  put_u8(p, 157, increment);
  put_f32(p, 158, increment_f);
  put_f32(p, 162, angle_offset);
  put_u8(p, 166, frame);
  return kMaxLength;
}
ObstacleDistance ObstacleDistance::decode(const std::uint8_t* p) noexcept {
  ObstacleDistance m;
  m.time_usec = get_u64(p, 0);
  for (std::size_t i = 0; i < kCells; ++i) m.distances[i] = get_u16(p, 8 + 2 * i);
  m.min_distance = get_u16(p, 152);
  m.max_distance = get_u16(p, 154);
  m.sensor_type = get_u8(p, 156);
  m.increment = get_u8(p, 157);
  m.increment_f = get_f32(p, 158);
  m.angle_offset = get_f32(p, 162);
  m.frame = get_u8(p, 166);
  return m;
}

// ODOMETRY: time_usec @0, x y z @8, q[4] @20, vx vy vz @36, rollspeed
// pitchspeed yawspeed @48, pose_covariance[21] @60, velocity_covariance[21]
// @144, frame_id @228, child_frame_id @229; extensions reset_counter @230,
// estimator_type @231, quality @232.
std::size_t Odometry::encode(std::uint8_t* p) const noexcept {
  put_u64(p, 0, time_usec);
  put_f32(p, 8, x);
  put_f32(p, 12, y);
  put_f32(p, 16, z);
  for (std::size_t i = 0; i < q.size(); ++i) put_f32(p, 20 + 4 * i, q[i]);
  put_f32(p, 36, vx);
  put_f32(p, 40, vy);
  put_f32(p, 44, vz);
  put_f32(p, 48, rollspeed);
  put_f32(p, 52, pitchspeed);
  put_f32(p, 56, yawspeed);
  for (std::size_t i = 0; i < pose_covariance.size(); ++i) put_f32(p, 60 + 4 * i, pose_covariance[i]);
  for (std::size_t i = 0; i < velocity_covariance.size(); ++i) put_f32(p, 144 + 4 * i, velocity_covariance[i]);
  put_u8(p, 228, frame_id);
  put_u8(p, 229, child_frame_id);
  put_u8(p, 230, reset_counter);
  put_u8(p, 231, estimator_type);
  put_i8(p, 232, quality);
  return kMaxLength;
}
Odometry Odometry::decode(const std::uint8_t* p) noexcept {
  Odometry m;
  m.time_usec = get_u64(p, 0);
  m.x = get_f32(p, 8);
  m.y = get_f32(p, 12);
  m.z = get_f32(p, 16);
  for (std::size_t i = 0; i < m.q.size(); ++i) m.q[i] = get_f32(p, 20 + 4 * i);
  m.vx = get_f32(p, 36);
  m.vy = get_f32(p, 40);
  m.vz = get_f32(p, 44);
  m.rollspeed = get_f32(p, 48);
  m.pitchspeed = get_f32(p, 52);
  m.yawspeed = get_f32(p, 56);
  for (std::size_t i = 0; i < m.pose_covariance.size(); ++i) m.pose_covariance[i] = get_f32(p, 60 + 4 * i);
  for (std::size_t i = 0; i < m.velocity_covariance.size(); ++i) m.velocity_covariance[i] = get_f32(p, 144 + 4 * i);
  m.frame_id = get_u8(p, 228);
  m.child_frame_id = get_u8(p, 229);
  m.reset_counter = get_u8(p, 230);
  m.estimator_type = get_u8(p, 231);
  m.quality = get_i8(p, 232);
  return m;
}

// COMMAND_LONG: param1..param7 @0..27, command @28, target_system @30,
// target_component @31, confirmation @32.
std::size_t CommandLong::encode(std::uint8_t* p) const noexcept {
  put_f32(p, 0, param1);
  put_f32(p, 4, param2);
  put_f32(p, 8, param3);
  put_f32(p, 12, param4);
  put_f32(p, 16, param5);
  put_f32(p, 20, param6);
  put_f32(p, 24, param7);
  put_u16(p, 28, command);
  put_u8(p, 30, target_system);
  put_u8(p, 31, target_component);
  put_u8(p, 32, confirmation);
  return kMaxLength;
}
CommandLong CommandLong::decode(const std::uint8_t* p) noexcept {
  CommandLong m;
  m.param1 = get_f32(p, 0);
  m.param2 = get_f32(p, 4);
  m.param3 = get_f32(p, 8);
  m.param4 = get_f32(p, 12);
  m.param5 = get_f32(p, 16);
  m.param6 = get_f32(p, 20);
  m.param7 = get_f32(p, 24);
  m.command = get_u16(p, 28);
  m.target_system = get_u8(p, 30);
  m.target_component = get_u8(p, 31);
  m.confirmation = get_u8(p, 32);
  return m;
}

// COMMAND_ACK: command @0, result @2; extensions progress @3,
// result_param2 i32 @4 (extensions keep XML order: not realigned), target_system
// @8, target_component @9.
std::size_t CommandAck::encode(std::uint8_t* p) const noexcept {
  put_u16(p, 0, command);
  put_u8(p, 2, result);
  put_u8(p, 3, progress);
  put_i32(p, 4, result_param2);
  put_u8(p, 8, target_system);
  put_u8(p, 9, target_component);
  return kMaxLength;
}
CommandAck CommandAck::decode(const std::uint8_t* p) noexcept {
  CommandAck m;
  m.command = get_u16(p, 0);
  m.result = get_u8(p, 2);
  m.progress = get_u8(p, 3);
  m.result_param2 = get_i32(p, 4);
  m.target_system = get_u8(p, 8);
  m.target_component = get_u8(p, 9);
  return m;
}

}  // namespace tgboa::mavlink
